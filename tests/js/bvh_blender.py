# Blender's BVH importer on a file, every joint's world position per frame as JSON (for
# tests/js/bvh-threejs.test.mjs). Run: blender -b --python tests/js/bvh_blender.py -- IN.bvh FRAMES OUT.json
# Blender 3.4's importer opens the file with mode 'rU', which Python 3.11 refuses: open() is
# wrapped for the import to drop the 'U'. Axes: forward Y and up Z is Blender's own frame, so the
# conversion is the identity and the numbers stay in the file's Y-up coordinates.
import builtins
import json
import sys

import bpy

path, frames, out = sys.argv[sys.argv.index("--") + 1:]
frames = int(frames)

real_open = builtins.open


def open_without_u(file, mode="r", *args, **kwargs):
    return real_open(file, mode.replace("U", ""), *args, **kwargs)


bpy.ops.wm.read_factory_settings(use_empty=True)
builtins.open = open_without_u
try:
    bpy.ops.import_anim.bvh(filepath=path, axis_forward="Y", axis_up="Z", global_scale=1.0, frame_start=1,
                            use_fps_scale=False, update_scene_fps=False, update_scene_duration=True,
                            use_cyclic=False, rotate_mode="NATIVE")
finally:
    builtins.open = real_open

arm = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
heads = {b.name: [] for b in arm.pose.bones}
tails = {b.name: [] for b in arm.pose.bones}
for f in range(frames):
    bpy.context.scene.frame_set(1 + f)
    for b in arm.pose.bones:
        h = arm.matrix_world @ b.head
        t = arm.matrix_world @ b.tail
        heads[b.name].append([h.x, h.y, h.z])
        tails[b.name].append([t.x, t.y, t.z])
with real_open(out, "w") as fh:
    json.dump({"heads": heads, "tails": tails}, fh)
