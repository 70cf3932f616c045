# Imports a Nuke .chan file onto a camera with Blender's own importer
# (io_anim_nuke_chan, rotation order ZXY, Y up kept) and prints, for each
# frame of the file, the camera's world matrix (row by row) and its
# vertical field of view as JSON (blender_chan_test.cpp).
# blender -b --factory-startup --python blender_chan.py -- FILE.chan OUT.json SENSOR_W SENSOR_H
import json
import math
import sys

import addon_utils
import bpy

argv = sys.argv[sys.argv.index("--") + 1:]
path, out_path, sensor_w, sensor_h = argv[0], argv[1], float(argv[2]), float(argv[3])

bpy.ops.wm.read_factory_settings(use_empty=True)
addon_utils.enable("io_anim_nuke_chan", default_set=True)
data = bpy.data.cameras.new("chan")
cam = bpy.data.objects.new("chan", data)
bpy.context.scene.collection.objects.link(cam)
bpy.context.view_layer.objects.active = cam
cam.rotation_mode = 'XYZ'
bpy.ops.import_scene.import_chan(filepath=path, rotation_order='ZXY', z_up=False,
                                 sensor_width=sensor_w, sensor_height=sensor_h)
frames = [int(line.split()[0]) for line in open(path) if line.strip() and not line.startswith("#")]
result = {}
for f in frames:
    bpy.context.scene.frame_set(f)
    m = cam.matrix_world
    result[str(f)] = {
        "matrix": [[m[r][c] for c in range(4)] for r in range(4)],
        "angle_y": math.degrees(cam.data.angle_y),
        "sensor_fit": cam.data.sensor_fit,
    }
with open(out_path, "w") as fh:
    json.dump(result, fh)
