# Builds skelray's scene of a skeleton in Blender and renders it with Cycles,
# for scripts/cycles_compare.sh: the boxes (world corners from
# `skelray info --json`), a ground plane where skelray puts it, a sun and a
# uniform sky, direct light only (camera, shadow and sky rays: no bounces),
# the same camera, size and samples, no adaptive sampling, no denoising.
#
#   blender -b --factory-startup -P scripts/cycles_scene.py -- \
#       INFO.json OUT.exr SPP SEED WIDTH HEIGHT CX,CY,CZ LX,LY,LZ FOV THREADS
#
# Prints "cycles: render S s" (the render call alone: scene sync, BVH and
# sampling, as Blender reports its render time).
import json
import math
import sys
import time

import bpy
from mathutils import Matrix, Vector

argv = sys.argv[sys.argv.index("--") + 1:]
info_path, out_path = argv[0], argv[1]
spp, seed, width, height = int(argv[2]), int(argv[3]), int(argv[4]), int(argv[5])
cam_pos = Vector([float(v) for v in argv[6].split(",")])
look_at = Vector([float(v) for v in argv[7].split(",")])
fov, threads = float(argv[8]), int(argv[9])

with open(info_path) as f:
    info = json.load(f)

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene

# skelray's default look with --color 0.7,0.66,0.6: one diffuse albedo for
# the joints, 0.62 for the ground.
def diffuse(name, rgb):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Specular"].default_value = 0.0
    bsdf.inputs["Roughness"].default_value = 1.0
    return m

# The boxes: corner k of a joint has x from bit 0, y from bit 1, z from bit 2.
verts, faces = [], []
quads = [(0, 2, 6, 4), (1, 5, 7, 3), (0, 4, 5, 1), (2, 3, 7, 6), (0, 1, 3, 2), (4, 6, 7, 5)]
for joint in info["joints"]:
    base = len(verts)
    verts.extend(tuple(c) for c in joint["corners"])
    faces.extend(tuple(base + i for i in q) for q in quads)
mesh = bpy.data.meshes.new("boxes")
mesh.from_pydata(verts, [], faces)
boxes = bpy.data.objects.new("boxes", mesh)
boxes.data.materials.append(diffuse("joints", (0.70, 0.66, 0.60)))
scene.collection.objects.link(boxes)

# The ground: skelray's plane 0.004 scene sizes below the lowest corner, wide.
lo = Vector(info["bounds"]["min"])
hi = Vector(info["bounds"]["max"])
size = (hi - lo).length
ground_y = lo.y - 0.004 * size
r = 1000.0 * size
gmesh = bpy.data.meshes.new("ground")
gmesh.from_pydata([(-r, ground_y, -r), (r, ground_y, -r), (r, ground_y, r), (-r, ground_y, r)], [], [(0, 3, 2, 1)])
ground = bpy.data.objects.new("ground", gmesh)
ground.data.materials.append(diffuse("ground", (0.62, 0.62, 0.62)))
scene.collection.objects.link(ground)

# Blender is z-up, skelray y-up: turn the whole scene (objects and camera)
# by +90° about x under one parent, so y-up data stays as written.
root = bpy.data.objects.new("y_up", None)
root.rotation_euler = (math.pi / 2, 0, 0)
scene.collection.objects.link(root)
for o in (boxes, ground):
    o.parent = root

# The sun (skelray's default direction and irradiance, hard: angle 0) and
# the sky (skelray's uniform sky radiance lights; the background is seen too).
sun_dir = Vector((-0.45, 1.0, 0.55)).normalized()
sun_data = bpy.data.lights.new("sun", type="SUN")
sun_data.energy = 2.75  # W/m² of irradiance, skelray's (2.9, 2.75, 2.55)
sun_data.color = (2.9 / 2.75, 1.0, 2.55 / 2.75)
sun_data.angle = 0.0
sun = bpy.data.objects.new("sun", sun_data)
sun.rotation_mode = "QUATERNION"
sun.rotation_quaternion = sun_dir.to_track_quat("Z", "Y")  # +z toward the sun: light along -z
sun.parent = root
scene.collection.objects.link(sun)
world = bpy.data.worlds.new("sky")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.30, 0.34, 0.40, 1.0)
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 1.0
scene.world = world

cam_data = bpy.data.cameras.new("camera")
cam_data.sensor_fit = "VERTICAL"
cam_data.angle = math.radians(fov)
cam = bpy.data.objects.new("camera", cam_data)
cam.location = cam_pos
# Camera axes in the y-up frame: -z looks at the target, +y is up, x right
# (to_track_quat would take z as up).
fwd = (look_at - cam_pos).normalized()
right = fwd.cross(Vector((0, 1, 0))).normalized()
up = right.cross(fwd)
cam.rotation_mode = "QUATERNION"
cam.rotation_quaternion = Matrix((right, up, -fwd)).transposed().to_quaternion()
cam.parent = root
scene.collection.objects.link(cam)
scene.camera = cam

scene.render.engine = "CYCLES"
c = scene.cycles
c.device = "CPU"
c.samples = spp
c.seed = seed
c.use_adaptive_sampling = False
c.use_denoising = False
# Cycles' default pixel filter, named: Blackman-Harris 1.5 px wide, which
# skelray draws as --filter blackman-harris --filter-width 0.75 (a radius).
c.pixel_filter_type = "BLACKMAN_HARRIS"
c.filter_width = 1.5
c.max_bounces = 0
c.diffuse_bounces = 0
c.glossy_bounces = 0
c.transmission_bounces = 0
c.volume_bounces = 0
c.transparent_max_bounces = 0
c.caustics_reflective = False
c.caustics_refractive = False
scene.render.threads_mode = "FIXED"
scene.render.threads = threads
scene.render.resolution_x = width
scene.render.resolution_y = height
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.filepath = out_path

t0 = time.time()
bpy.ops.render.render(write_still=True)
print("cycles: render %.3f s" % (time.time() - t0))
