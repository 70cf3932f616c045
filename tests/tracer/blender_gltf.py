# Imports a glTF file with Blender's own importer and prints, per frame, where
# Blender puts the armature's bone heads, the meshes parented to bones and
# the skinned mesh's vertices, in glTF's axes, as JSON (blender_gltf_test.cpp).
# blender -b --factory-startup --python blender_gltf.py -- FILE OUT.json FPS FRAME...
import json
import sys

# Blender 3.4's glTF importer still uses numpy.bool, which Debian 12's
# numpy 1.24 no longer has: give it the builtin it was an alias of.
import numpy
if not hasattr(numpy, "bool") or numpy.bool is not bool:
    try:
        numpy.bool = bool
    except Exception:
        pass

import bpy

argv = sys.argv[sys.argv.index("--") + 1:]
path, out_path, fps, frames = argv[0], argv[1], int(argv[2]), [int(f) for f in argv[3:]]

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.context.scene.render.fps = fps
bpy.context.scene.render.fps_base = 1.0
bpy.ops.import_scene.gltf(filepath=path)


def gltf_axes(v):
    # The importer turns glTF's Y-up into Blender's Z-up: (x, y, z) -> (x, -z, y).
    return [v[0], v[2], -v[1]]


armatures = [o for o in bpy.data.objects if o.type == 'ARMATURE']
skinned = [o for o in bpy.data.objects if o.type == 'MESH' and any(m.type == 'ARMATURE' for m in o.modifiers)]
on_bones = [o for o in bpy.data.objects if o.type == 'MESH' and o.parent_type == 'BONE']
result = {
    "armatures": len(armatures),
    "bones": [b.name for a in armatures for b in a.data.bones],
    "skinned_meshes": len(skinned),
    "vertex_groups": [g.name for o in skinned for g in o.vertex_groups],
    "frames": {},
}
for frame in frames:
    bpy.context.scene.frame_set(frame)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    seen = {"bones": {}, "boxes": {}, "skin": []}
    for a in armatures:
        for pb in a.pose.bones:
            seen["bones"][pb.name] = gltf_axes(a.matrix_world @ pb.head)
    for o in on_bones:
        e = o.evaluated_get(depsgraph)
        seen["boxes"].setdefault(o.parent_bone, []).extend(gltf_axes(e.matrix_world @ v.co) for v in e.data.vertices)
    for o in skinned:
        e = o.evaluated_get(depsgraph)
        mesh = e.to_mesh()
        seen["skin"].extend(gltf_axes(e.matrix_world @ v.co) for v in mesh.vertices)
        e.to_mesh_clear()
    result["frames"][str(frame)] = seen
with open(out_path, "w") as f:
    json.dump(result, f)
