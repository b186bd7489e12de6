#!/usr/bin/env python3
"""Writes the malformed glTF/GLB and FBX corpus next to this script.

Every glTF file is derived from a tiny glTF built here (two nodes, one animation of two keys;
no bytes from any real file); the FBX files are hand-written headers and ASCII FBX. Each defect
must make mograph's loader throw a ParseError or InputError naming the file
(tests/test_gltf_malformed.cpp reads every file here; the fuzz replays run them too).
Run: python3 tests/data/malformed/gltf/make_corpus.py
"""
import base64
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def model(**change):
    """The valid base: root (animated translation + rotation) -> bone; buffer 0 holds the data."""
    times = struct.pack('<2f', 0.0, 1.0)
    trans = struct.pack('<6f', 0, 1, 0, 1, 1, 0)
    rot = struct.pack('<8f', 0, 0, 0, 1, 0, 0.70710677, 0, 0.70710677)
    data = times + trans + rot
    g = {
        "asset": {"version": "2.0", "generator": "make_corpus.py"},
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "root", "children": [1]}, {"name": "bone", "translation": [0, 0.5, 0]}],
        "buffers": [{"byteLength": len(data)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 8},
                        {"buffer": 0, "byteOffset": 8, "byteLength": 24},
                        {"buffer": 0, "byteOffset": 32, "byteLength": 32}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
                      {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"},
                      {"bufferView": 2, "componentType": 5126, "count": 2, "type": "VEC4"}],
        "animations": [{"name": "walk",
                        "samplers": [{"input": 0, "output": 1}, {"input": 0, "output": 2}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}},
                                     {"sampler": 1, "target": {"node": 0, "path": "rotation"}}]}],
    }
    for path, value in change.items():  # "a__b__0" = g["a"]["b"][0]
        keys = [int(k) if k.isdigit() else k for k in path.split("__")]
        obj = g
        for k in keys[:-1]:
            obj = obj[k]
        if value is None:
            del obj[keys[-1]]
        else:
            obj[keys[-1]] = value
    return g, data


def glb(g, data, json_type=b'JSON', bin_type=b'BIN\0', version=2, json_bytes=None, with_bin=True):
    js = json_bytes if json_bytes is not None else json.dumps(g).encode()
    js += b' ' * (-len(js) % 4)
    out = struct.pack('<I4s', len(js), json_type) + js
    if with_bin:
        out += struct.pack('<I4s', len(data), bin_type) + data
    return b'glTF' + struct.pack('<II', version, 12 + len(out)) + out


def gltf_text(g, data):
    g["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    return json.dumps(g).encode()


def write(name, b):
    with open(os.path.join(HERE, name), 'wb') as f:
        f.write(b)


def gltf_cases():
    g, d = model()
    good = glb(g, d)
    write('truncated.glb', good[:len(good) - 20])               # header says more bytes than there are
    write('truncated_header.glb', good[:10])
    write('empty.glb', b'')
    write('wrong_json_chunk.glb', glb(g, d, json_type=b'BIN\0'))  # first chunk is not JSON
    write('json_chunk_not_json.glb', glb(g, d, json_bytes=b'{"asset": {"version": "2.0"}, "nodes": [ }'))
    write('second_chunk_not_bin.glb', glb(g, d, bin_type=b'JSON'))
    write('version_1.glb', glb(g, d, version=1))
    length_past_end = bytearray(good)
    struct.pack_into('<I', length_past_end, 12, len(good))        # JSON chunk longer than the file
    write('json_length_past_end.glb', bytes(length_past_end))
    write('missing_bin_chunk.glb', glb(g, d, with_bin=False))     # buffer 0 has no uri and no BIN chunk
    write('missing_buffer.glb', glb(*model(bufferViews__2__buffer=1)))  # view names buffer 1
    write('missing_accessor.glb', glb(*model(animations__0__samplers__1__output=7)))
    write('accessor_past_view.glb', glb(*model(accessors__1__count=200)))
    write('view_past_buffer.glb', glb(*model(bufferViews__2__byteLength=4000)))
    write('rotation_as_vec3.glb', glb(*model(accessors__2__type="VEC3")))
    write('bad_interpolation.glb', glb(*model(animations__0__samplers__0__interpolation="SMOOTH")))
    write('missing_sampler.glb', glb(*model(animations__0__channels__1__sampler=5)))
    write('missing_target_node.glb', glb(*model(animations__0__channels__0__target__node=9)))
    write('node_cycle.glb', glb(*model(nodes__1__children=[0])))
    write('two_parents.glb', glb(*model(nodes=[{"name": "a", "children": [2]}, {"name": "b", "children": [2]}, {"name": "c"}])))
    write('no_animation.glb', glb(*model(animations=None)))
    write('bad_matrix.glb', glb(*model(nodes__1__matrix=[1, 0, 0])))
    write('nan_time.glb', glb(g, struct.pack('<2f', 0.0, float('nan')) + d[8:]))
    write('times_not_increasing.glb', glb(g, struct.pack('<2f', 1.0, 0.0) + d[8:]))
    g2, d2 = model()
    write('external_buffer.gltf', json.dumps(dict(g2, buffers=[{"byteLength": len(d2), "uri": "walk.bin"}])).encode())
    g3, d3 = model()
    text = gltf_text(g3, d3)
    write('truncated.gltf', text[:len(text) // 2])
    write('bad_base64.gltf', text.replace(b'base64,', b'base64,!!'))
    write('no_asset.gltf', json.dumps({"nodes": [{"name": "x"}]}).encode())


def fbx_cases():
    header = b'Kaydara FBX Binary  \x00\x1a\x00' + struct.pack('<I', 7400)
    write('fbx_header_only.fbx', header)
    # A node record whose end offset points far past the end of the file.
    write('fbx_truncated.fbx', header + struct.pack('<III', 0x7fffffff, 1, 20) + b'\x0fFBXHeaderExtension')
    write('fbx_not_fbx.fbx', b'this is not an FBX file at all\n' * 4)
    # ASCII FBX with one bone and no AnimationStack: a skeleton, but nothing to sample.
    write('fbx_no_animation.fbx', b'''; FBX 7.4.0 project file
FBXHeaderExtension:  {
\tFBXHeaderVersion: 1003
\tFBXVersion: 7400
}
GlobalSettings:  {
\tVersion: 1000
\tProperties70:  {
\t\tP: "UpAxis", "int", "Integer", "",1
\t\tP: "UnitScaleFactor", "double", "Number", "",1
\t}
}
Objects:  {
\tModel: 1000, "Model::Hips", "LimbNode" {
\t\tVersion: 232
\t\tProperties70:  {
\t\t\tP: "Lcl Translation", "Lcl Translation", "", "A",0,100,0
\t\t}
\t}
}
Connections:  {
\tC: "OO",1000,0
}
''')


if __name__ == '__main__':
    gltf_cases()
    fbx_cases()
