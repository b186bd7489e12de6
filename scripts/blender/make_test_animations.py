# Blender side of scripts/make-test-animations: CMU BVH files -> FBX (binary 7.4) and glTF/GLB,
# plus the evaluated pose Blender itself sees (the truth the exports must reproduce).
#   blender -b --factory-startup --python scripts/blender/make_test_animations.py -- MOCAP_DIR OUT_DIR
# Writes into OUT_DIR:
#   07_01.glb, 07_01.fbx      one clip (CMU 07_01 walk), the BVH's joint names
#   07_01_metres.fbx          the same, with the FBX declaring metres (UnitScaleFactor 100)
#   09_06.gltf                one clip (09_06 run) as a text glTF with embedded buffers
#   mixamo_pack.fbx/.glb      five clips on one Mixamo-style rig (mixamorig:Hips ...), skinned body
#   <name>.blender.json       Blender's evaluated joint positions per clip and frame (metres, Y up)
#   manifest.json             what each file holds: clips, their BVH source and frame counts
# BVH import: global_scale 0.01 (the CMU files are in centimetres), so Blender works in metres.
import builtins
import json
import os
import sys

import bmesh
import bpy

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_joints  # noqa: E402

# Blender 3.4's BVH importer opens with mode 'rU', which Python 3.11 rejects.
_open = builtins.open
builtins.open = lambda f, mode="r", *a, **k: _open(f, mode.replace("U", ""), *a, **k)

PACK = [("walk_07_01", "07_01"), ("slow_walk_07_04", "07_04"), ("walk_08_02", "08_02"),
        ("stride_08_05", "08_05"), ("run_09_01", "09_01")]

MIXAMO = {"hip": "Hips", "abdomen": "Spine", "chest": "Spine1", "neck": "Neck", "head": "Head",
          "leftEye": "LeftEye", "rightEye": "RightEye"}
for side, word in (("r", "Right"), ("l", "Left")):
    MIXAMO.update({side + "Collar": word + "Shoulder", side + "Shldr": word + "Arm",
                   side + "ForeArm": word + "ForeArm", side + "Hand": word + "Hand",
                   side + "Buttock": word + "Buttock", side + "Thigh": word + "UpLeg",
                   side + "Shin": word + "Leg", side + "Foot": word + "Foot"})
    for finger, fword in (("Thumb", "Thumb"), ("Index", "Index"), ("Mid", "Middle"),
                          ("Ring", "Ring"), ("Pinky", "Pinky")):
        for k in ("1", "2"):
            MIXAMO[side + finger + k] = word + "Hand" + fword + k


def reset_scene(fps):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = fps
    scene.render.fps_base = 1.0  # exact f/fps key times


def bvh_fps(path):
    with _open(path) as f:
        for line in f:
            if line.strip().lower().startswith("frame time:"):
                return int(round(1.0 / float(line.split(":")[1])))
    raise SystemExit("no Frame Time in " + path)


def bvh_frames(path):
    with _open(path) as f:
        for line in f:
            if line.strip().lower().startswith("frames:"):
                return int(line.split(":")[1])
    raise SystemExit("no Frames in " + path)


def import_bvh(path):
    bpy.ops.import_anim.bvh(filepath=path, global_scale=0.01, frame_start=1, rotate_mode="NATIVE",
                            update_scene_fps=False, update_scene_duration=False)
    arm = bpy.context.view_layer.objects.active
    assert arm is not None and arm.type == "ARMATURE", "BVH import made no armature"
    return arm


def rename_bones(arm, prefix, mapping):
    for bone in arm.data.bones:  # renaming a bone also renames its action's curves
        bone.name = prefix + mapping.get(bone.name, bone.name)


def add_body(arm):
    """A box per bone, weighted 1.0 to it: a skinned mesh like a game character's."""
    me = bpy.data.meshes.new("Body")
    body = bpy.data.objects.new("Body", me)
    bpy.context.collection.objects.link(body)
    bm = bmesh.new()
    groups = []
    for bone in arm.data.bones:
        head, tail = bone.head_local, bone.tail_local
        axis = tail - head
        length = axis.length
        if length < 1e-4:
            continue
        w = min(max(0.12 * length, 0.01), 0.05)
        side = axis.orthogonal().normalized() * w
        up = axis.normalized().cross(side)
        verts = [bm.verts.new(p + s1 * side + s2 * up)
                 for p in (head, tail) for s1, s2 in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
        for q in ((0, 1, 2, 3), (7, 6, 5, 4), (0, 4, 5, 1), (1, 5, 6, 2), (2, 6, 7, 3), (3, 7, 4, 0)):
            bm.faces.new([verts[i] for i in q])
        groups.append((bone.name, len(bm.verts) - 8))
    bm.to_mesh(me)
    bm.free()
    for name, first in groups:
        vg = body.vertex_groups.new(name=name)
        vg.add(list(range(first, first + 8)), 1.0, "REPLACE")
    mod = body.modifiers.new("Armature", "ARMATURE")
    mod.object = arm
    body.parent = arm


def export_fbx(path, unit_scale_all=False):
    bpy.ops.export_scene.fbx(filepath=path, object_types={"ARMATURE", "MESH"}, add_leaf_bones=True,
                             bake_anim=True, bake_anim_use_all_actions=True, bake_anim_use_nla_strips=False,
                             bake_anim_force_startend_keying=True, bake_anim_simplify_factor=0.0,
                             apply_scale_options="FBX_SCALE_ALL" if unit_scale_all else "FBX_SCALE_NONE")


def export_gltf(path, fmt):
    bpy.ops.export_scene.gltf(filepath=path, export_format=fmt, export_animations=True,
                              export_frame_range=False, export_force_sampling=True,
                              export_anim_single_armature=True, export_optimize_animation_size=False)


def dump(arm, out_dir, stem):
    clips = blender_joints.dump_armature(arm, tails=True)
    with _open(os.path.join(out_dir, stem + ".blender.json"), "w") as f:
        json.dump({"file": stem, "blender": bpy.app.version_string, "clips": clips}, f)
    return clips


def clip_entry(clips, name, source, path):
    n = next(c for c in clips if c["name"] == name)
    return {"action": name, "source": source, "bvh_frames": bvh_frames(path), "frames": n["frames"]}


def single(mocap, out_dir, trial, outputs):
    """One BVH, one clip, the BVH's own names."""
    src = os.path.join(mocap, "cmu", "bvh", trial + ".bvh")
    reset_scene(bvh_fps(src))
    arm = import_bvh(src)
    arm.animation_data.action.name = trial
    clips = dump(arm, out_dir, trial)
    files = []
    for name, kind in outputs:
        path = os.path.join(out_dir, name)
        if kind == "fbx":
            export_fbx(path)
        elif kind == "fbx-metres":
            export_fbx(path, unit_scale_all=True)
        else:
            export_gltf(path, kind)
        files.append({"file": name, "blender_dump": trial + ".blender.json", "bone_map": None,
                      "clips": [clip_entry(clips, trial, "cmu/bvh/%s.bvh" % trial, src)]})
    return files


def pack(mocap, out_dir):
    """Five CMU trials (one skeleton) as five actions on one Mixamo-named, skinned rig."""
    srcs = [os.path.join(mocap, "cmu", "bvh", t + ".bvh") for _, t in PACK]
    reset_scene(bvh_fps(srcs[0]))
    keep = None
    for (clip, _), src in zip(PACK, srcs):
        arm = import_bvh(src)
        rename_bones(arm, "mixamorig:", MIXAMO)
        action = arm.animation_data.action
        action.name = clip
        action.use_fake_user = True
        if keep is None:
            keep = arm
        else:
            arm.animation_data.action = None
            bpy.data.objects.remove(arm)
    keep.name = "Armature"
    add_body(keep)
    clips = dump(keep, out_dir, "mixamo_pack")
    keep.animation_data.action = bpy.data.actions[PACK[0][0]]
    bpy.context.scene.frame_set(1)
    export_fbx(os.path.join(out_dir, "mixamo_pack.fbx"))
    export_gltf(os.path.join(out_dir, "mixamo_pack.glb"), "GLB")
    bone_map = {"mixamorig:" + MIXAMO.get(k, k): k for k in MIXAMO}
    bone_map.update({v + "_end": k + "_end" for v, k in list(bone_map.items())})
    entries = [clip_entry(clips, clip, "cmu/bvh/%s.bvh" % t, src) for (clip, t), src in zip(PACK, srcs)]
    return [{"file": f, "blender_dump": "mixamo_pack.blender.json", "bone_map": bone_map, "clips": entries}
            for f in ("mixamo_pack.fbx", "mixamo_pack.glb")]


def main(argv):
    args = argv[argv.index("--") + 1:]
    mocap, out_dir = args[0], args[1]
    os.makedirs(out_dir, exist_ok=True)
    files = single(mocap, out_dir, "07_01", [("07_01.glb", "GLB"), ("07_01.fbx", "fbx"),
                                             ("07_01_metres.fbx", "fbx-metres")])
    files += single(mocap, out_dir, "09_06", [("09_06.gltf", "GLTF_EMBEDDED")])
    files += pack(mocap, out_dir)
    manifest = {"blender": bpy.app.version_string, "bvh_import_scale": 0.01, "files": files}
    with _open(os.path.join(out_dir, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    print("make_test_animations: %d files -> %s" % (len(files), out_dir))


main(sys.argv)
