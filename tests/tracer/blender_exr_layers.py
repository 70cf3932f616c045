# Loads skelray EXRs the way a Blender user does (an Image node in the
# compositor) and says what Blender made of them; run by blender_exr_test.cpp:
#
#   blender -b --factory-startup --python-exit-code 1 --python blender_exr_layers.py -- \
#       OUT_DIR WIDTH HEIGHT FILE.exr [FILE.exr ...]
#   ... -- OUT_DIR WIDTH HEIGHT FILE.exr --matte LAYER NAME
#
# For file number i it prints one line "PASS i NAME TYPE" per output socket of
# the Image node (TYPE: VALUE, RGBA, VECTOR). For file 0 it also sends every
# output but Combined through the Composite node and writes the result as
# OUT_DIR/0_NAME.exr (float, linear, WIDTH x HEIGHT), so the caller can check
# that Blender reads the same numbers the file holds. Blender's own messages
# ("multilayer read: unknown channel token: ...") go to the same output.
#
# With --matte, Blender's Cryptomatte node picks NAME from the Cryptomatte
# LAYER of FILE instead, and its Matte output is written as OUT_DIR/matte.exr.
import os
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
matte = None
if "--matte" in args:
    at = args.index("--matte")
    matte = args[at + 1:at + 3]
    args = args[:at]
out_dir, width, height, files = args[0], int(args[1]), int(args[2]), args[3:]

scene = bpy.context.scene
scene.use_nodes = True
tree = scene.node_tree
for node in list(tree.nodes):
    tree.nodes.remove(node)
scene.render.resolution_x = width
scene.render.resolution_y = height
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.image_settings.color_mode = "RGBA"
composite = tree.nodes.new("CompositorNodeComposite")

if matte:
    crypto = tree.nodes.new("CompositorNodeCryptomatteV2")
    crypto.source = "IMAGE"
    crypto.image = bpy.data.images.load(files[0])
    crypto.layer_name = matte[0]
    crypto.matte_id = matte[1]
    tree.links.new(crypto.outputs["Matte"], composite.inputs["Image"])
    scene.render.filepath = os.path.join(out_dir, "matte.exr")
    bpy.ops.render.render(write_still=True)
    files = []

for i, path in enumerate(files):
    node = tree.nodes.new("CompositorNodeImage")
    node.image = bpy.data.images.load(path)
    for socket in node.outputs:
        print("PASS %d %s %s" % (i, socket.name, socket.type), flush=True)
    if i != 0:
        continue
    # No Render Layers node: rendering only runs the compositor.
    for socket in node.outputs:
        if socket.name == "Combined":
            continue
        tree.links.new(socket, composite.inputs["Image"])
        scene.render.filepath = os.path.join(out_dir, "0_%s.exr" % socket.name)
        bpy.ops.render.render(write_still=True)
