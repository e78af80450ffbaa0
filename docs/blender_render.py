# Renders an exported .glb in Blender (Cycles, on the CPU, headless) from vkcrystal's default
# camera, for the README's "Mesh export" picture:
#   vkcrystal export -o crystal.glb
#   blender -b --factory-startup -P docs/blender_render.py -- crystal.glb docs/export_blender.png
# Blender's glTF importer turns glTF's +Y up into its +Z up: glTF (x, y, z) is Blender
# (x, -z, y). vkcrystal's default camera is at glTF (0, 0, 4.6) looking at the origin with a
# vertical field of view of 40 degrees; its light comes from glTF (-0.45, 0.6, 0.65).
import math
import sys

import bpy
import numpy
from mathutils import Vector

# Debian's Blender 3.4 importer still uses numpy.bool, which Debian's numpy 1.24 removed.
if not hasattr(numpy, "bool") or numpy.bool is not bool:
    numpy.bool = bool

glb, out = sys.argv[sys.argv.index("--") + 1:][:2]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=glb)

scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 128
scene.cycles.use_denoising = False
scene.render.resolution_x = 512
scene.render.resolution_y = 512
scene.render.film_transparent = False
scene.view_settings.view_transform = "Standard"

cam_data = bpy.data.cameras.new("camera")
cam_data.sensor_fit = "VERTICAL"
cam_data.angle_y = math.radians(40.0)
cam = bpy.data.objects.new("camera", cam_data)
cam.location = (0.0, -4.6, 0.0)
cam.rotation_euler = (math.radians(90.0), 0.0, 0.0)
scene.collection.objects.link(cam)
scene.camera = cam

sun_data = bpy.data.lights.new("sun", type="SUN")
sun_data.energy = 3.0
sun = bpy.data.objects.new("sun", sun_data)
towards = Vector((-0.45, -0.65, 0.6)).normalized()
# A sun shines along its local -Z: point -Z away from the light direction.
sun.rotation_euler = towards.to_track_quat("Z", "Y").to_euler()
scene.collection.objects.link(sun)

world = bpy.data.worlds.new("sky")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs[0].default_value = (0.08, 0.1, 0.14, 1.0)
world.node_tree.nodes["Background"].inputs[1].default_value = 1.0
scene.world = world

scene.render.filepath = out
bpy.ops.render.render(write_still=True)
