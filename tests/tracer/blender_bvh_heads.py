# Imports a BVH file with Blender's own importer (io_anim_bvh) and prints
# each pose bone's head in world space at the given file frames, as JSON:
#   blender -b --factory-startup --python blender_bvh_heads.py -- FILE.bvh OUT.json FRAME...
# FRAME counts the file's frames from 0; the importer puts file frame k at
# scene frame frame_start + k (frame_start 1). No axis conversion
# (axis_forward='Y', axis_up='Z' is the identity), scale 1, the file's own
# rotation orders (rotate_mode='NATIVE').
import builtins
import json
import sys

import bpy

# Blender 3.4's importer opens the file with mode 'rU', which its Python
# 3.11 refuses ("invalid mode"); 'r' reads the same text (universal
# newlines are the default). Only the 'U' is dropped, for every open.
_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    if isinstance(mode, str) and "U" in mode:
        mode = mode.replace("U", "")
    return _open(file, mode, *args, **kwargs)


builtins.open = _open_without_u

argv = sys.argv[sys.argv.index("--") + 1:]
path, out = argv[0], argv[1]
frames = [int(f) for f in argv[2:]]
FRAME_START = 1

bpy.ops.wm.read_factory_settings(use_empty=True)
result = bpy.ops.import_anim.bvh(filepath=path, axis_forward="Y", axis_up="Z", global_scale=1.0,
                                 rotate_mode="NATIVE", frame_start=FRAME_START, use_fps_scale=False,
                                 update_scene_fps=False, update_scene_duration=True, use_cyclic=False)
if result != {"FINISHED"}:
    raise SystemExit("import failed: %s" % result)
armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
scene = bpy.context.scene
heads = {}
for f in frames:
    scene.frame_set(FRAME_START + f)
    bpy.context.view_layer.update()
    heads[str(f)] = {pb.name: list(armature.matrix_world @ pb.head) for pb in armature.pose.bones}
with open(out, "w") as fh:
    json.dump({"file": path, "heads": heads}, fh)
print("BVH_HEADS_WRITTEN", out)
