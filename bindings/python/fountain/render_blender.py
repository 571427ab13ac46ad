"""Run by Blender (``blender -b -P render_blender.py -- JOB.json``) for
``fountain-render``: builds the shot from an output folder, renders it with
Cycles on the CPU and saves the assembled scene.

The scene: the geometry meshes in stone whose colour darkens and roughness
drops where the wet map is wet (an image sequence of the wet-map PNGs on the
atlas UVs); the film, pool and spray surfaces in water, one object per frame
shown only on its frame, each with a ``velocity`` attribute that Cycles uses
for motion blur; the manifest's camera, a sky and a sun.
"""

import importlib.util
import json
import math
import os
import sys

import bpy
import numpy as np
from mathutils import Matrix, Vector

_here = os.path.dirname(os.path.abspath(__file__))


def _load(name):
    """A module of the fountain package by path (Blender's Python has no
    fountain package and needs none of its extension)."""
    spec = importlib.util.spec_from_file_location(f"fountain_{name}", os.path.join(_here, f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


shot = _load("shot")
look = _load("look")
STONE_DRY = look.STONE_DRY + (1.0,)
SUN_ELEVATION = math.radians(50)
SUN_ROTATION = math.radians(200)
SUN_STRENGTH = 3.0  # W/m²
SKY_STRENGTH = 0.08  # the Nishita sky is physically bright: this keeps light stone below white
GROUND_HALF_SIZE = 50.0  # m


def make_mesh(name, points, counts, indices, uvs=None, uv_index=None, velocity=None, smooth=False):
    me = bpy.data.meshes.new(name)
    me.vertices.add(len(points))
    me.vertices.foreach_set("co", np.asarray(points, np.float32).ravel())
    me.loops.add(len(indices))
    me.loops.foreach_set("vertex_index", np.asarray(indices, np.int32))
    me.polygons.add(len(counts))
    starts = np.concatenate(([0], np.cumsum(counts)[:-1])).astype(np.int32) if len(counts) else counts
    me.polygons.foreach_set("loop_start", starts)
    me.polygons.foreach_set("loop_total", np.asarray(counts, np.int32))
    me.polygons.foreach_set("use_smooth", np.full(len(counts), smooth))
    if uvs is not None:
        layer = me.uv_layers.new(name="UVMap")
        layer.data.foreach_set("uv", uvs[uv_index].ravel())
    if velocity is not None:
        attr = me.attributes.new("velocity", "FLOAT_VECTOR", "POINT")
        attr.data.foreach_set("vector", np.asarray(velocity, np.float32).ravel())
    me.update(calc_edges=True)
    return me


def ply_mesh(name, path, velocity=True, smooth=True):
    v, faces = shot.read_ply_fields(path, "x", "y", "z")
    faces = faces if faces is not None else np.zeros((0, 3), np.uint32)
    vel = shot.columns(v, "vx", "vy", "vz") if velocity and "vx" in v.dtype.names else None
    return make_mesh(name, shot.columns(v, "x", "y", "z"), np.full(len(faces), 3, np.int32),
                     faces.ravel(), velocity=vel, smooth=smooth)


def link(obj, collection):
    collection.objects.link(obj)
    return obj


def show_only_on(obj, frame, step):
    """Visible from `frame` until the next written frame (constant keys)."""
    for attr in ("hide_render", "hide_viewport"):
        for f, hidden in ((frame - 1, True), (frame, False), (frame + step, True)):
            setattr(obj, attr, hidden)
            obj.keyframe_insert(attr, frame=f)
    for fc in obj.animation_data.action.fcurves:
        for k in fc.keyframe_points:
            k.interpolation = "CONSTANT"


def water_material():
    mat = bpy.data.materials.new("water")
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    bsdf.inputs["Transmission"].default_value = 1.0
    bsdf.inputs["IOR"].default_value = look.WATER_IOR
    bsdf.inputs["Roughness"].default_value = look.WATER_ROUGHNESS
    return mat


def stone_material(name, wet_image=None, last_frame=0):
    mat = bpy.data.materials.new(f"stone_{name}")
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf = nodes["Principled BSDF"]
    if wet_image is None:
        bsdf.inputs["Base Color"].default_value = STONE_DRY
        bsdf.inputs["Roughness"].default_value = look.ROUGHNESS_DRY
        return mat
    tex = nodes.new("ShaderNodeTexImage")
    tex.image = wet_image
    tex.interpolation = "Closest"  # exact texels of the atlas
    tex.extension = "EXTEND"
    # frame F of the scene shows file F: Blender's file number is
    # frame - frame_start + 1 + offset, clamped to frame_duration
    tex.image_user.frame_start = 1
    tex.image_user.frame_offset = 0
    tex.image_user.frame_duration = max(last_frame, 1)
    tex.image_user.use_auto_refresh = True
    mix = nodes.new("ShaderNodeMixRGB")
    mix.inputs["Color1"].default_value = STONE_DRY
    mix.inputs["Color2"].default_value = tuple(c * look.WET_DARKENING for c in STONE_DRY[:3]) + (1.0,)
    links.new(tex.outputs["Color"], mix.inputs["Fac"])
    links.new(mix.outputs["Color"], bsdf.inputs["Base Color"])
    rough = nodes.new("ShaderNodeMapRange")
    rough.inputs["To Min"].default_value = look.ROUGHNESS_DRY
    rough.inputs["To Max"].default_value = look.ROUGHNESS_WET
    links.new(tex.outputs["Color"], rough.inputs["Value"])
    links.new(rough.outputs["Result"], bsdf.inputs["Roughness"])
    return mat


def add_ground(collection, z, half=GROUND_HALF_SIZE):
    """A ground plane under the scene, so the basin stands on something."""
    points = np.array([(-half, -half, z), (half, -half, z), (half, half, z), (-half, half, z)], np.float32)
    me = make_mesh("ground", points, np.array([4], np.int32), np.arange(4, dtype=np.int32))
    mat = bpy.data.materials.new("ground")
    mat.use_nodes = True
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = look.GROUND + (1.0,)
    mat.node_tree.nodes["Principled BSDF"].inputs["Roughness"].default_value = 0.9
    me.materials.append(mat)
    link(bpy.data.objects.new("ground", me), collection)


def add_camera(scene, cam):
    eye, target, up = (Vector(cam[k]) for k in ("eye", "target", "up"))
    z = (eye - target).normalized()  # a Blender camera looks down its -z
    x = up.cross(z).normalized()
    y = z.cross(x)
    data = bpy.data.cameras.new("Camera")
    data.sensor_fit = "VERTICAL"
    data.angle_y = math.radians(cam["fov"])
    data.clip_start, data.clip_end = 0.01, 100.0
    obj = bpy.data.objects.new("Camera", data)
    obj.matrix_world = Matrix(((x[0], y[0], z[0], eye[0]), (x[1], y[1], z[1], eye[1]),
                               (x[2], y[2], z[2], eye[2]), (0, 0, 0, 1)))
    scene.collection.objects.link(obj)
    scene.camera = obj


def add_sky_and_sun(scene):
    world = bpy.data.worlds.new("sky")
    world.use_nodes = True
    nodes = world.node_tree.nodes
    sky = nodes.new("ShaderNodeTexSky")
    sky.sky_type = "NISHITA"
    sky.sun_disc = False  # the sun lamp below lights the scene
    sky.sun_elevation, sky.sun_rotation = SUN_ELEVATION, SUN_ROTATION
    world.node_tree.links.new(sky.outputs["Color"], nodes["Background"].inputs["Color"])
    nodes["Background"].inputs["Strength"].default_value = SKY_STRENGTH
    scene.world = world
    sun = bpy.data.lights.new("sun", "SUN")
    sun.energy = SUN_STRENGTH
    sun.angle = math.radians(1.0)
    obj = bpy.data.objects.new("sun", sun)
    # the lamp shines along its -z: point it from the sky's sun direction
    obj.rotation_euler = (math.pi / 2 - SUN_ELEVATION, 0.0, SUN_ROTATION + math.pi / 2)
    scene.collection.objects.link(obj)


def build(job):
    s = shot.Shot(job["out"])
    frames = job["frames"]
    step = int(s.raw.get("every", 1)) or 1
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = job["samples"]
    scene.cycles.use_denoising = False
    scene.cycles.max_bounces = 8
    scene.cycles.transmission_bounces = 8
    # without a denoiser in Debian's build, keep the water's sun caustics
    # from sparkling at a few dozen samples
    scene.cycles.caustics_refractive = False
    scene.cycles.caustics_reflective = False
    scene.cycles.sample_clamp_indirect = 10.0
    scene.cycles.blur_glossy = 1.0
    scene.render.resolution_x, scene.render.resolution_y = job["size"]
    scene.render.resolution_percentage = 100
    scene.render.fps = max(1, round(s.frame_rate))
    scene.render.fps_base = scene.render.fps / s.frame_rate
    scene.render.use_motion_blur = job["motion_blur"]
    scene.render.motion_blur_shutter = 0.5
    scene.cycles.motion_blur_position = "START"  # within the frame's own objects
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.frame_start, scene.frame_end, scene.frame_step = frames[0], frames[-1], step

    add_camera(scene, s.camera)
    add_sky_and_sun(scene)
    water = water_material()
    last = max(s.frames)

    geometry = bpy.data.collections.new("Geometry")
    scene.collection.children.link(geometry)
    lowest = math.inf
    for name, geo in s.geometry.items():
        points, counts, vidx, uvs, tidx = shot.read_obj(s.geometry_path(name))
        lowest = min(lowest, float(points[:, 2].min())) if len(points) else lowest
        obj = link(bpy.data.objects.new(name, make_mesh(name, points, counts, vidx, uvs, tidx)), geometry)
        module = geo.get("wetmap_module")
        image = None
        if module and s.has("wetmap") and uvs is not None:
            image = bpy.data.images.load(s.path("wetmap", frames[0], module))
            image.source = "SEQUENCE"
            image.colorspace_settings.name = "Non-Color"
        obj.data.materials.append(stone_material(name, image, last))
    add_ground(geometry, lowest if lowest < math.inf else 0.0)

    def sequence(group, key, modules, velocity=True):
        coll = bpy.data.collections.new(group)
        scene.collection.children.link(coll)
        for m in modules:
            for f in frames:
                me = ply_mesh(f"{m}_{f:04d}", s.path(key, f, m), velocity)
                me.materials.append(water)
                show_only_on(link(bpy.data.objects.new(me.name, me), coll), f, step)

    if s.has("film_mesh"):
        sequence("Film", "film_mesh", s.film_modules())
    if s.has("pool_mesh"):
        sequence("Pool", "pool_mesh", s.pool_modules(), velocity=False)
    if s.has("spray_mesh"):
        sequence("Spray", "spray_mesh", ["spray"])
    elif s.has("spray_vdb"):
        vol = bpy.data.volumes.new("spray")
        vol.filepath = s.path("spray_vdb", frames[0])
        vol.is_sequence = True
        vol.frame_start, vol.frame_offset, vol.frame_duration = 1, 0, max(last, 1)
        vol_obj = link(bpy.data.objects.new("spray_volume", vol), scene.collection)
        vol_obj.hide_render = vol_obj.hide_viewport = True
        obj = link(bpy.data.objects.new("spray", bpy.data.meshes.new("spray")), scene.collection)
        mod = obj.modifiers.new("surface", "VOLUME_TO_MESH")
        mod.object, mod.grid_name, mod.threshold = vol_obj, "surface", 0.0
        obj.data.materials.append(water)
    return s, scene


def relative_paths(dest):
    """Point images and volumes at the output folder relative to OUT/render,
    where the .blend will lie."""
    final = os.path.dirname(os.path.abspath(dest))
    for block in list(bpy.data.images) + list(bpy.data.volumes):
        if block.filepath:
            block.filepath = "//" + os.path.relpath(bpy.path.abspath(block.filepath), final)


def main():
    with open(sys.argv[sys.argv.index("--") + 1]) as f:
        job = json.load(f)
    s, scene = build(job)
    if not job["blend_only"]:
        for f in job["frames"]:
            scene.frame_set(f)
            scene.render.filepath = os.path.join(job["dest"], f"frame_{f:04d}.png")
            bpy.ops.render.render(write_still=True)
    relative_paths(job["dest"])
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(job["dest"], "fountain.blend"),
                                relative_remap=False, compress=True)


main()
