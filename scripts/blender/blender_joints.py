# World joint positions of Blender armatures, per frame of each action, as JSON (metres, Y up).
# Used by make_test_animations.py (the truth its exports must match) and run on its own to read
# a file back:
#   blender -b --factory-startup --python scripts/blender/blender_joints.py -- IN.glb|IN.fbx OUT.json [--fps F] [--tails]
# Positions are Blender's evaluated pose: the head of every pose bone (matrix_world @ head), and
# with --tails the tail of every bone without children as "<bone>_end" (a BVH End Site).
# Blender is Z up; glTF/BVH are Y up: (x, y, z)_blender -> (x, z, -y).
import json
import os
import sys

import bpy
import numpy

# Blender 3.4's glTF importer uses numpy.bool, which numpy 1.24 (Debian 12) removed: importing a
# glTF that has a mesh fails with "module 'numpy' has no attribute 'bool'" without this.
if "bool" not in numpy.__dict__:
    numpy.bool = bool


def yup(v):
    return [v.x, v.z, -v.y]


def joint_names(arm, tails):
    names = [pb.name for pb in arm.pose.bones]
    if tails:
        names += [pb.name + "_end" for pb in arm.pose.bones if not pb.children]
    return names


def joint_positions(arm, tails):
    """Evaluated world positions of the armature's joints in the current frame."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    ev = arm.evaluated_get(depsgraph)
    mw = ev.matrix_world
    out = [yup(mw @ pb.head) for pb in ev.pose.bones]
    if tails:
        out += [yup(mw @ pb.tail) for pb in ev.pose.bones if not pb.children]
    return out


def dump_action(arm, action, first, last, tails):
    """Frames first..last (inclusive, Blender frame numbers) of one action on one armature."""
    arm.animation_data.action = action
    scene = bpy.context.scene
    frames = []
    for f in range(first, last + 1):
        scene.frame_set(f)
        frames.append([c for p in joint_positions(arm, tails) for c in p])
    return {"name": action.name, "first_frame": first, "frames": len(frames),
            "fps": scene.render.fps / scene.render.fps_base,
            "joints": joint_names(arm, tails), "positions": frames}


def armature_actions(arm):
    """Actions whose curves drive this armature's bones."""
    bones = {b.name for b in arm.data.bones}
    out = []
    for a in bpy.data.actions:
        for fc in a.fcurves:
            p = fc.data_path
            if p.startswith('pose.bones["') and p.split('"')[1] in bones:
                out.append(a)
                break
    return out


def dump_armature(arm, tails):
    if arm.animation_data is None:
        arm.animation_data_create()
    for track in list(arm.animation_data.nla_tracks):  # one action at a time, nothing mixed in
        arm.animation_data.nla_tracks.remove(track)
    clips = []
    for action in armature_actions(arm):
        first, last = (int(round(x)) for x in action.frame_range)
        clips.append(dump_action(arm, action, first, last, tails))
    return clips


def import_file(path):
    ext = os.path.splitext(path)[1].lower()
    if ext in (".glb", ".gltf"):
        bpy.ops.import_scene.gltf(filepath=path)
    elif ext == ".fbx":
        bpy.ops.import_scene.fbx(filepath=path)
    else:
        raise SystemExit("blender_joints: unknown file type " + path)


def main(argv):
    args = argv[argv.index("--") + 1:] if "--" in argv else []
    if len(args) < 2:
        raise SystemExit("usage: blender -b --python blender_joints.py -- IN OUT.json [--fps F] [--tails]")
    src, out = args[0], args[1]
    tails = "--tails" in args
    scene = bpy.context.scene
    if "--fps" in args:
        scene.render.fps = int(args[args.index("--fps") + 1])
        scene.render.fps_base = 1.0
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    import_file(src)
    arms = [ob for ob in bpy.data.objects if ob.type == "ARMATURE"]
    if not arms:
        raise SystemExit("blender_joints: no armature in " + src)
    result = {"file": os.path.basename(src), "blender": bpy.app.version_string,
              "clips": dump_armature(arms[0], tails)}
    with open(out, "w") as f:
        json.dump(result, f)
    print("blender_joints: %d clips -> %s" % (len(result["clips"]), out))


if __name__ == "__main__":
    main(sys.argv)
