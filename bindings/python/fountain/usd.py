"""``fountain-usd OUT``: an engine output folder as a USD stage.

Writes ``OUT/fountain.usda``, the root layer a studio tool opens:

    /Fountain                      Xform, default prim; value clips per frame
      Geometry/<name>              Mesh (geometry/NAME.obj, world space) bound to
                                   Materials/stone_<name>: UsdPreviewSurface whose colour
                                   and roughness follow the wet map (file
                                   time-sampled per frame)
      Film/<module>                Mesh (film/MODULE_NNNN.ply): thickness, velocities
      Spray/surface                UsdVolVolume; fields surface and velocity are
                                   OpenVDBAssets with a time-sampled filePath
      Spray/<module>               Points: positions, velocities, widths (the drop
                                   diameter from its mass), ids
      Pool/<module>                Mesh (pool/MODULE_NNNN.ply) with normals
      Camera                       the manifest's camera
      Materials/                   stone per geometry, water

The root layer holds what is small (prims, materials, camera, the per-frame
file paths). The static meshes go to ``usd/geometry.usdc`` (a sublayer) and
each frame's arrays to ``usd/frames/frame_NNNN.usdc``, one value clip per
frame, so opening a long shot reads only the frames asked for.
"""

import argparse
import os
import shutil
import sys

from . import shot as _shot
from .look import ROUGHNESS_DRY, ROUGHNESS_WET, STONE_DRY, WATER_IOR, WATER_ROUGHNESS, WET_DARKENING
from .shot import Shot, ShotError

# Crate files readable by the USD libraries of older tools (Blender 3.x
# ships USD 22.x): write the oldest crate version our data needs.
os.environ.setdefault("USD_WRITE_NEW_USDC_FILES_AS_VERSION", "0.8.0")

ROOT = "/Fountain"
FILM_FIELDS = ("x", "y", "z", "thickness", "vx", "vy", "vz")
PARTICLE_FIELDS = ("x", "y", "z", "vx", "vy", "vz", "mass", "id")
FRAMES_DIR = "usd/frames"
GEOMETRY_LAYER = "usd/geometry.usdc"
CLIP_MANIFEST = "usd/clip_manifest.usda"


def _pxr():
    try:
        from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade, UsdVol, Vt  # noqa: F401
    except ImportError:
        raise ShotError("the USD stage needs usd-core: pip install usd-core") from None
    import pxr
    return pxr


def needed_files(s):
    """Every file the stage reads or refers to, so a missing one stops the
    command before anything is written."""
    per_module = {"film_mesh": s.film_modules(), "particles": s.spray_modules(), "pool_mesh": s.pool_modules()}
    return s.needed(s.frames, per_module, ["spray_vdb"])


def _prim(group, name):
    """/Fountain/GROUP/NAME, NAME made a valid prim name (module and mesh
    names may hold characters USD does not allow, such as '-')."""
    from pxr import Tf

    return f"{ROOT}/{group}/{Tf.MakeValidIdentifier(name)}"


def _vec3f(pxr, a):
    import numpy as np

    return pxr.Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(a.reshape(-1, 3), dtype=np.float32))


def _extent(pxr, p):
    import numpy as np

    if len(p) == 0:
        return pxr.Vt.Vec3fArray([(0, 0, 0), (0, 0, 0)])
    cols = np.ascontiguousarray(p.T)  # reducing along rows of (3, n) is ~10x faster
    return pxr.Vt.Vec3fArray([tuple(map(float, cols.min(axis=1))), tuple(map(float, cols.max(axis=1)))])


def _set_mesh(pxr, mesh, points, faces, t):
    """Points, triangles and extent of a Mesh at time t."""
    import numpy as np

    faces = faces if faces is not None else np.zeros((0, 3), np.uint32)
    mesh.CreatePointsAttr().Set(_vec3f(pxr, points), t)
    mesh.CreateFaceVertexCountsAttr().Set(pxr.Vt.IntArray.FromNumpy(np.full(len(faces), 3, np.int32)), t)
    mesh.CreateFaceVertexIndicesAttr().Set(pxr.Vt.IntArray.FromNumpy(faces.reshape(-1).astype(np.int32)), t)
    mesh.CreateExtentAttr().Set(_extent(pxr, points), t)


def _write_frame_clip(pxr, s, frame, path):
    """One value clip: the arrays of every per-frame prim at time `frame`."""
    import numpy as np
    from pxr import Sdf, Usd, UsdGeom

    stage = Usd.Stage.CreateNew(path)
    t = Usd.TimeCode(frame)
    if s.has("film_mesh"):
        for m in s.film_modules():
            v, faces = _shot.read_ply_fields(s.path("film_mesh", frame, m), *FILM_FIELDS)
            mesh = UsdGeom.Mesh.Define(stage, _prim("Film", m))
            _set_mesh(pxr, mesh, _shot.columns(v, "x", "y", "z"), faces, t)
            mesh.CreateVelocitiesAttr().Set(_vec3f(pxr, _shot.columns(v, "vx", "vy", "vz")), t)
            UsdGeom.PrimvarsAPI(mesh).CreatePrimvar(
                "thickness", Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex).Set(
                pxr.Vt.FloatArray.FromNumpy(v["thickness"].astype(np.float32)), t)
    if s.has("particles"):
        for m in s.spray_modules():
            v, _ = _shot.read_ply_fields(s.path("particles", frame, m), *PARTICLE_FIELDS)
            pts = UsdGeom.Points.Define(stage, _prim("Spray", m))
            p = _shot.columns(v, "x", "y", "z")
            pts.CreatePointsAttr().Set(_vec3f(pxr, p), t)
            pts.CreateVelocitiesAttr().Set(_vec3f(pxr, _shot.columns(v, "vx", "vy", "vz")), t)
            widths = 2.0 * _shot.drop_radius(v["mass"], s.density(m))
            pts.CreateWidthsAttr().Set(pxr.Vt.FloatArray.FromNumpy(widths.astype(np.float32)), t)
            pts.CreateIdsAttr().Set(pxr.Vt.Int64Array.FromNumpy(v["id"].astype(np.int64)), t)
            pts.CreateExtentAttr().Set(_extent(pxr, p), t)
    if s.has("pool_mesh"):
        for m in s.pool_modules():
            v, faces = _shot.read_ply_fields(s.path("pool_mesh", frame, m), "x", "y", "z")
            mesh = UsdGeom.Mesh.Define(stage, _prim("Pool", m))
            _set_mesh(pxr, mesh, _shot.columns(v, "x", "y", "z"), faces, t)
            if "nx" in v.dtype.names:
                mesh.CreateNormalsAttr().Set(_vec3f(pxr, _shot.columns(v, "nx", "ny", "nz")), t)
    stage.GetRootLayer().Save()


def _write_geometry_layer(pxr, s, path):
    """The scene's static meshes (world space), with the wet-map UVs as st."""
    from pxr import Sdf, Usd, UsdGeom

    stage = Usd.Stage.CreateNew(path)
    for name in s.geometry:
        points, counts, vidx, uvs, tidx = _shot.read_obj(s.geometry_path(name))
        mesh = UsdGeom.Mesh.Define(stage, _prim("Geometry", name))
        mesh.CreatePointsAttr(_vec3f(pxr, points))
        mesh.CreateFaceVertexCountsAttr(pxr.Vt.IntArray.FromNumpy(counts))
        mesh.CreateFaceVertexIndicesAttr(pxr.Vt.IntArray.FromNumpy(vidx))
        mesh.CreateExtentAttr(_extent(pxr, points))
        mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
        if uvs is not None:
            st = UsdGeom.PrimvarsAPI(mesh).CreatePrimvar(
                "st", Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.faceVarying)
            st.Set(pxr.Vt.Vec2fArray.FromNumpy(uvs))
            st.SetIndices(pxr.Vt.IntArray.FromNumpy(tidx))
    stage.GetRootLayer().Save()


def _surface_shader(material):
    from pxr import Sdf, UsdShade

    shader = UsdShade.Shader.Define(material.GetPrim().GetStage(), material.GetPath().AppendChild("surface"))
    shader.CreateIdAttr("UsdPreviewSurface")
    material.CreateSurfaceOutput().ConnectToSource(shader.ConnectableAPI(), "surface")
    return shader, Sdf


def _water_material(stage):
    from pxr import Gf, Sdf, UsdShade

    mat = UsdShade.Material.Define(stage, f"{ROOT}/Materials/water")
    shader, _ = _surface_shader(mat)
    shader.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(0.9, 0.95, 1.0))
    shader.CreateInput("roughness", Sdf.ValueTypeNames.Float).Set(WATER_ROUGHNESS)
    shader.CreateInput("ior", Sdf.ValueTypeNames.Float).Set(WATER_IOR)
    shader.CreateInput("opacity", Sdf.ValueTypeNames.Float).Set(0.2)
    return mat


def _stone_material(stage, s, name, geo):
    """Stone of one geometry; with a wet map, colour and roughness are
    dry + w (wet - dry) through UsdUVTexture's scale and bias."""
    from pxr import Gf, Sdf, UsdShade

    mat = UsdShade.Material.Define(stage, _prim("Materials", f"stone_{name}"))
    shader, _ = _surface_shader(mat)
    colour = shader.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f)
    rough = shader.CreateInput("roughness", Sdf.ValueTypeNames.Float)
    module = geo.get("wetmap_module")
    if module is None or not s.has("wetmap"):
        colour.Set(Gf.Vec3f(*STONE_DRY))
        rough.Set(ROUGHNESS_DRY)
        return mat
    reader = UsdShade.Shader.Define(stage, mat.GetPath().AppendChild("st"))
    reader.CreateIdAttr("UsdPrimvarReader_float2")
    reader.CreateInput("varname", Sdf.ValueTypeNames.String).Set("st")
    st_out = reader.CreateOutput("result", Sdf.ValueTypeNames.Float2)
    dry = Gf.Vec4f(*STONE_DRY, 1.0)
    wet_delta = Gf.Vec4f(*[c * (WET_DARKENING - 1.0) for c in STONE_DRY], 0.0)
    textures = []
    for tex_name, scale, bias, output, typ, target in (
            ("wetmap_colour", wet_delta, dry, "rgb", Sdf.ValueTypeNames.Float3, colour),
            ("wetmap_roughness", Gf.Vec4f(ROUGHNESS_WET - ROUGHNESS_DRY, 0, 0, 0),
             Gf.Vec4f(ROUGHNESS_DRY, 0, 0, 1), "r", Sdf.ValueTypeNames.Float, rough)):
        tex = UsdShade.Shader.Define(stage, mat.GetPath().AppendChild(tex_name))
        tex.CreateIdAttr("UsdUVTexture")
        tex.CreateInput("st", Sdf.ValueTypeNames.Float2).ConnectToSource(st_out)
        tex.CreateInput("sourceColorSpace", Sdf.ValueTypeNames.Token).Set("raw")
        tex.CreateInput("wrapS", Sdf.ValueTypeNames.Token).Set("clamp")
        tex.CreateInput("wrapT", Sdf.ValueTypeNames.Token).Set("clamp")
        tex.CreateInput("scale", Sdf.ValueTypeNames.Float4).Set(scale)
        tex.CreateInput("bias", Sdf.ValueTypeNames.Float4).Set(bias)
        target.ConnectToSource(tex.CreateOutput(output, typ))
        textures.append(tex.CreateInput("file", Sdf.ValueTypeNames.Asset))
    for f in s.frames:
        path = Sdf.AssetPath(s.rel("wetmap", f, module))
        for file_input in textures:
            file_input.Set(path, f)
    return mat


def _camera(stage, cam):
    """The manifest camera: eye/target/up, vertical fov (degrees), size."""
    import math

    from pxr import Gf, UsdGeom

    eye, target, up = (Gf.Vec3d(*cam[k]) for k in ("eye", "target", "up"))
    z = (eye - target).GetNormalized()  # a USD camera looks down its -z
    x = Gf.Cross(up, z).GetNormalized()
    y = Gf.Cross(z, x)
    m = Gf.Matrix4d(x[0], x[1], x[2], 0, y[0], y[1], y[2], 0, z[0], z[1], z[2], 0, eye[0], eye[1], eye[2], 1)
    c = UsdGeom.Camera.Define(stage, f"{ROOT}/Camera")
    c.AddTransformOp().Set(m)
    w, h = cam.get("size", [960, 540])
    vertical = 24.0  # mm; only the ratios to the focal length matter
    c.CreateVerticalApertureAttr(vertical)
    c.CreateHorizontalApertureAttr(vertical * w / h)
    c.CreateFocalLengthAttr(0.5 * vertical / math.tan(math.radians(cam["fov"]) / 2))
    c.CreateClippingRangeAttr(Gf.Vec2f(0.01, 1000.0))


def _write_root(pxr, s, path, clip_paths):
    from pxr import Sdf, Usd, UsdGeom, UsdShade, UsdVol

    stage = Usd.Stage.CreateNew(path)
    layer = stage.GetRootLayer()
    layer.subLayerPaths.append(GEOMETRY_LAYER)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    stage.SetTimeCodesPerSecond(s.frame_rate)
    stage.SetFramesPerSecond(s.frame_rate)
    stage.SetStartTimeCode(s.start)
    stage.SetEndTimeCode(s.end)
    root = UsdGeom.Xform.Define(stage, ROOT)
    stage.SetDefaultPrim(root.GetPrim())
    layer.customLayerData = {"fountain:output": "fountain.json"}
    for group in ("Geometry", "Film", "Spray", "Pool", "Materials"):
        UsdGeom.Scope.Define(stage, f"{ROOT}/{group}")
    water = _water_material(stage)

    for name, geo in s.geometry.items():
        mesh = UsdGeom.Mesh.Define(stage, _prim("Geometry", name))
        UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim()).Bind(_stone_material(stage, s, name, geo))
    per_frame = []
    if s.has("film_mesh"):
        per_frame += [(UsdGeom.Mesh, _prim("Film", m)) for m in s.film_modules()]
    if s.has("pool_mesh"):
        per_frame += [(UsdGeom.Mesh, _prim("Pool", m)) for m in s.pool_modules()]
    if s.has("particles"):
        per_frame += [(UsdGeom.Points, _prim("Spray", m)) for m in s.spray_modules()]
    for schema, prim_path in per_frame:
        prim = schema.Define(stage, prim_path)
        if schema is UsdGeom.Mesh:
            prim.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
        if prim_path.startswith(f"{ROOT}/Film/"):
            # clips carry values only: the primvar's interpolation is declared here
            UsdGeom.PrimvarsAPI(prim).CreatePrimvar(
                "thickness", Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex)
        UsdShade.MaterialBindingAPI.Apply(prim.GetPrim()).Bind(water)

    if s.has("spray_vdb"):
        vol = UsdVol.Volume.Define(stage, f"{ROOT}/Spray/surface")
        UsdShade.MaterialBindingAPI.Apply(vol.GetPrim()).Bind(water)
        for field, grid, dtype in (("surface", "surface", "float"), ("velocity", "v", "vector3f")):
            asset = UsdVol.OpenVDBAsset.Define(stage, f"{ROOT}/Spray/surface/{field}")
            asset.CreateFieldNameAttr(grid)
            asset.CreateFieldDataTypeAttr(dtype)
            file_attr = asset.CreateFilePathAttr()
            for f in s.frames:
                file_attr.Set(Sdf.AssetPath(s.rel("spray_vdb", f)), f)
            vol.CreateFieldRelationship(field, asset.GetPath())
    if s.camera:
        _camera(stage, s.camera)

    if clip_paths:
        clips = Usd.ClipsAPI(root.GetPrim())
        clips.SetClipPrimPath(ROOT)
        clips.SetClipAssetPaths(pxr.Sdf.AssetPathArray([Sdf.AssetPath(p) for p in clip_paths]))
        clips.SetClipActive([(float(f), float(i)) for i, f in enumerate(s.frames)])
        clips.SetClipTimes([(float(f), float(f)) for f in s.frames])
        clip_layers = [Sdf.Layer.FindOrOpen(os.path.join(os.path.dirname(path), p)) for p in clip_paths]
        manifest = Usd.ClipsAPI.GenerateClipManifestFromLayers(clip_layers, pxr.Sdf.Path(ROOT))
        manifest.Export(os.path.join(os.path.dirname(path), CLIP_MANIFEST))
        clips.SetClipManifestAssetPath(Sdf.AssetPath(CLIP_MANIFEST))
    layer.Save()


def write_stage(out):
    """Write OUT/fountain.usda and OUT/usd/ from the output folder OUT.

    Everything is written into a hidden folder first and renamed into place,
    so a failure leaves the folder as it was. Returns the root layer's path.
    """
    pxr = _pxr()
    s = Shot(out)
    s.require(needed_files(s))
    tmp = os.path.join(s.out, f".fountain-usd.tmp-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        os.makedirs(os.path.join(tmp, FRAMES_DIR))
        _write_geometry_layer(pxr, s, os.path.join(tmp, GEOMETRY_LAYER))
        clip_paths = []
        if any(s.has(k) for k in ("film_mesh", "particles", "pool_mesh")):
            for f in s.frames:
                rel = f"{FRAMES_DIR}/frame_{f:04d}.usdc"
                _write_frame_clip(pxr, s, f, os.path.join(tmp, rel))
                clip_paths.append(rel)
        _write_root(pxr, s, os.path.join(tmp, "fountain.usda"), clip_paths)
        old = os.path.join(tmp, "old-usd")
        if os.path.isdir(os.path.join(s.out, "usd")):
            os.replace(os.path.join(s.out, "usd"), old)
        os.replace(os.path.join(tmp, "usd"), os.path.join(s.out, "usd"))
        os.replace(os.path.join(tmp, "fountain.usda"), os.path.join(s.out, "fountain.usda"))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return os.path.join(s.out, "fountain.usda")


def main(argv=None):
    p = argparse.ArgumentParser(prog="fountain-usd", description=(
        "Turn a Fountain output folder into a USD stage, OUT/fountain.usda."))
    p.add_argument("out", metavar="OUT", help="output folder of a run (holds fountain.json)")
    args = p.parse_args(argv)
    try:
        path = write_stage(args.out)
    except ShotError as e:
        return _shot.fail("fountain-usd", e)
    print(f"fountain-usd: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
