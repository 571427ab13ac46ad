"""fountain-usd: the USD stage of an output folder (docs/rendering.md)."""

import json
import os
import subprocess
import sys

import pytest

from shot_fixture import make_output

pxr = pytest.importorskip("pxr", reason="usd-core is not installed (requirements-dev.txt)")
from pxr import Sdf, Usd, UsdGeom, UsdShade, UsdVol  # noqa: E402

from fountain import usd  # noqa: E402

FRAMES = (0, 1, 2, 3)


@pytest.fixture(scope="module")
def stage_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("shot")
    make_output(out, frames=FRAMES, frame_rate=25)
    assert usd.main([str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def stage(stage_dir):
    s = Usd.Stage.Open(str(stage_dir / "fountain.usda"))
    assert s
    return s


def test_units_axis_and_time(stage):
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetTimeCodesPerSecond() == 25
    assert stage.GetStartTimeCode() == FRAMES[0]
    assert stage.GetEndTimeCode() == FRAMES[-1]
    assert stage.GetDefaultPrim().GetPath() == Sdf.Path("/Fountain")


def test_every_prim(stage):
    expect = {
        "/Fountain/Geometry/column": "Mesh", "/Fountain/Geometry/basin": "Mesh",
        "/Fountain/Film/film": "Mesh", "/Fountain/Spray/surface": "Volume",
        "/Fountain/Spray/spray": "Points", "/Fountain/Pool/pool": "Mesh",
        "/Fountain/Camera": "Camera",
    }
    for path, typ in expect.items():
        prim = stage.GetPrimAtPath(path)
        assert prim.IsValid(), path
        assert prim.GetTypeName() == typ, path


def test_time_samples_for_every_frame(stage):
    per_frame = [
        UsdGeom.Mesh(stage.GetPrimAtPath("/Fountain/Film/film")).GetPointsAttr(),
        UsdGeom.Mesh(stage.GetPrimAtPath("/Fountain/Film/film")).GetVelocitiesAttr(),
        UsdGeom.Points(stage.GetPrimAtPath("/Fountain/Spray/spray")).GetPointsAttr(),
        UsdGeom.Points(stage.GetPrimAtPath("/Fountain/Spray/spray")).GetIdsAttr(),
        UsdGeom.Mesh(stage.GetPrimAtPath("/Fountain/Pool/pool")).GetPointsAttr(),
        UsdVol.OpenVDBAsset(stage.GetPrimAtPath("/Fountain/Spray/surface/surface")).GetFilePathAttr(),
        UsdShade.Shader(stage.GetPrimAtPath("/Fountain/Materials/stone_column/wetmap_colour")).GetInput("file").GetAttr(),
    ]
    for attr in per_frame:
        assert attr.GetTimeSamples() == [float(f) for f in FRAMES], attr.GetPath()


def test_values_follow_the_files(stage):
    # the fixture's film layer grows down the column by 0.1 m a frame
    film = UsdGeom.Mesh(stage.GetPrimAtPath("/Fountain/Film/film"))
    for f in FRAMES:
        z = [p[2] for p in film.GetPointsAttr().Get(f)]
        assert min(z) == pytest.approx(0.6 - 0.1 * (f + 1), abs=1e-6)
    assert list(film.GetFaceVertexCountsAttr().Get(2)) == [3] * 12
    thickness = UsdGeom.PrimvarsAPI(film).GetPrimvar("thickness")
    assert thickness.GetInterpolation() == UsdGeom.Tokens.vertex
    assert list(thickness.Get(1)) == pytest.approx([0.002] * 8)
    assert film.GetVelocitiesAttr().Get(3)[0][2] == pytest.approx(-0.3)

    spray = UsdGeom.Points(stage.GetPrimAtPath("/Fountain/Spray/spray"))
    assert list(spray.GetIdsAttr().Get(2))[:3] == [2000, 2001, 2002]
    # width = the diameter of a 1e-4 kg water drop: 2 cbrt(3 m / (4 pi rho))
    assert spray.GetWidthsAttr().Get(0)[0] == pytest.approx(2 * (3e-4 / (4 * 3.141592653589793 * 1000)) ** (1 / 3))
    assert spray.GetVelocitiesAttr().Get(1)[0] == pytest.approx((1, 0, -1))

    pool = UsdGeom.Mesh(stage.GetPrimAtPath("/Fountain/Pool/pool"))
    assert pool.GetPointsAttr().Get(3)[0][2] == pytest.approx(0.053)
    assert len(pool.GetNormalsAttr().Get(3)) == 9


def test_texture_path_of_frame_n(stage, stage_dir):
    for tex in ("wetmap_colour", "wetmap_roughness"):
        file_input = UsdShade.Shader(stage.GetPrimAtPath(f"/Fountain/Materials/stone_column/{tex}")).GetInput("file")
        for f in FRAMES:
            asset = file_input.Get(f)
            assert asset.path == f"wetmap/film_{f:04d}.png"
            assert os.path.samefile(asset.resolvedPath, stage_dir / "wetmap" / f"film_{f:04d}.png")
    vdb = UsdVol.OpenVDBAsset(stage.GetPrimAtPath("/Fountain/Spray/surface/surface")).GetFilePathAttr()
    assert vdb.Get(2).path == "spray/spray_0002.vdb"
    velocity = UsdVol.Volume(stage.GetPrimAtPath("/Fountain/Spray/surface")).GetFieldPath("velocity")
    assert UsdVol.OpenVDBAsset(stage.GetPrimAtPath(velocity)).GetFieldNameAttr().Get() == "v"


def test_stone_follows_the_wet_map(stage):
    mat = UsdShade.Material(stage.GetPrimAtPath("/Fountain/Materials/stone_column"))
    surface = mat.ComputeSurfaceSource()[0]
    assert surface.GetIdAttr().Get() == "UsdPreviewSurface"
    colour_src = surface.GetInput("diffuseColor").GetConnectedSources()[0][0].source
    rough_src = surface.GetInput("roughness").GetConnectedSources()[0][0].source
    for src in (colour_src, rough_src):
        assert UsdShade.Shader(src.GetPrim()).GetIdAttr().Get() == "UsdUVTexture"
    # texel w gives bias + w * scale: dry at 0, darker and glossier at 1
    c = UsdShade.Shader(colour_src.GetPrim())
    bias, scale = c.GetInput("bias").Get(), c.GetInput("scale").Get()
    assert all(bias[i] + scale[i] < bias[i] for i in range(3))
    r = UsdShade.Shader(rough_src.GetPrim())
    assert r.GetInput("bias").Get()[0] + r.GetInput("scale").Get()[0] < r.GetInput("bias").Get()[0]
    binding = UsdShade.MaterialBindingAPI(stage.GetPrimAtPath("/Fountain/Geometry/column"))
    assert binding.ComputeBoundMaterial()[0].GetPath() == mat.GetPath()
    st = UsdGeom.PrimvarsAPI(stage.GetPrimAtPath("/Fountain/Geometry/column")).GetPrimvar("st")
    assert st.GetInterpolation() == UsdGeom.Tokens.faceVarying
    assert len(st.ComputeFlattened()) == 36  # a corner per triangle of the 12-triangle column


def test_camera(stage):
    cam = UsdGeom.Camera(stage.GetPrimAtPath("/Fountain/Camera")).GetCamera(0)
    frustum = cam.frustum
    assert tuple(frustum.GetPosition()) == pytest.approx((2, -3, 1.5))
    view = frustum.ComputeViewDirection()
    target_dir = pxr.Gf.Vec3d(-2, 3, -1.2).GetNormalized()
    assert tuple(view) == pytest.approx(tuple(target_dir), abs=1e-9)
    assert cam.GetFieldOfView(pxr.Gf.Camera.FOVVertical) == pytest.approx(40)
    assert cam.aspectRatio == pytest.approx(960 / 540)


def test_per_frame_data_lives_in_clips(stage_dir):
    root = Sdf.Layer.FindOrOpen(str(stage_dir / "fountain.usda"))
    assert "usd/geometry.usdc" in list(root.subLayerPaths)
    stage = Usd.Stage.Open(root)
    clips = Usd.ClipsAPI(stage.GetPrimAtPath("/Fountain")).GetClipAssetPaths()
    assert [a.path for a in clips] == [f"usd/frames/frame_{f:04d}.usdc" for f in FRAMES]
    assert root.GetAttributeAtPath("/Fountain/Film/film.points") is None  # not in the root layer


def test_module_entry_point(tmp_path):
    make_output(tmp_path, frames=(0, 1))
    r = subprocess.run([sys.executable, "-m", "fountain.usd", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert Usd.Stage.Open(str(tmp_path / "fountain.usda")).GetPrimAtPath("/Fountain/Film/film")


def test_outputs_switched_off_are_left_out(tmp_path):
    make_output(tmp_path, outputs={"wetmap", "wetmap_uv", "pool_mesh"})
    assert usd.main([str(tmp_path)]) == 0
    s = Usd.Stage.Open(str(tmp_path / "fountain.usda"))
    assert s.GetPrimAtPath("/Fountain/Pool/pool")
    assert not s.GetPrimAtPath("/Fountain/Film/film")
    assert not s.GetPrimAtPath("/Fountain/Spray/surface")


def _files(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.mark.parametrize("missing", ["fountain.json", "film/film_0001.ply", "geometry/column.obj",
                                     "wetmap/film_0002.png", "spray/spray_0000.vdb", "particles/spray_0002.ply"])
def test_missing_file(tmp_path, capsys, missing):
    make_output(tmp_path)
    (tmp_path / missing).unlink()
    before = _files(tmp_path)
    assert usd.main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert missing in err and "missing file" in err
    assert _files(tmp_path) == before  # nothing written, no temporary left


def test_bad_files_leave_the_old_stage(tmp_path, capsys):
    make_output(tmp_path)
    assert usd.main([str(tmp_path)]) == 0
    old = (tmp_path / "fountain.usda").read_bytes()
    before = _files(tmp_path)
    (tmp_path / "film" / "film_0002.ply").write_bytes(b"ply\nformat ascii 1.0\nend_header\n")
    assert usd.main([str(tmp_path)]) == 2
    assert "film_0002.ply: PLY format 'ascii'" in capsys.readouterr().err
    assert (tmp_path / "fountain.usda").read_bytes() == old
    assert _files(tmp_path) == before


def test_malformed_manifest(tmp_path, capsys):
    make_output(tmp_path)
    (tmp_path / "fountain.json").write_text('{"format": "fountain-output",\n "version": 1,,}')
    assert usd.main([str(tmp_path)]) == 2
    assert "fountain.json:2:15" in capsys.readouterr().err
    m = make_output(tmp_path)
    del m["frames"]
    (tmp_path / "fountain.json").write_text(json.dumps(m))
    assert usd.main([str(tmp_path)]) == 2
    assert 'missing key "frames"' in capsys.readouterr().err


def test_build_tree_executable(tmp_path):
    from conftest import engine_binary

    engine = engine_binary()
    tool = engine and os.path.join(os.path.dirname(engine), "fountain-usd")
    if not tool or not os.path.exists(tool):
        pytest.skip("no build tree with bin/fountain-usd next to fountain-engine")
    make_output(tmp_path, frames=(0,))
    r = subprocess.run([tool, str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "fountain.usda").exists()
    (tmp_path / "fountain.json").unlink()
    r = subprocess.run([tool, str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 2 and "fountain.json: missing file" in r.stderr


def test_usd_validators_find_nothing(stage):
    validation = pytest.importorskip("pxr.UsdValidation", reason="this usd-core has no UsdValidation")
    import pxr.UsdShade  # noqa: F401  (their validators register on import)
    import pxr.UsdGeom  # noqa: F401

    validators = validation.ValidationRegistry().GetOrLoadAllValidators()
    errors = validation.ValidationContext(validators).Validate(stage)
    assert [f"{e.GetName()}: {e.GetMessage()}" for e in errors] == []


def test_names_usd_does_not_allow(tmp_path):
    m = make_output(tmp_path, frames=(0, 1))
    m["modules"]["my-pool"] = m["modules"].pop("pool")
    (tmp_path / "fountain.json").write_text(json.dumps(m))
    for f in (0, 1):
        (tmp_path / "pool" / f"pool_{f:04d}.ply").rename(tmp_path / "pool" / f"my-pool_{f:04d}.ply")
    assert usd.main([str(tmp_path)]) == 0
    s = Usd.Stage.Open(str(tmp_path / "fountain.usda"))
    pool = UsdGeom.Mesh(s.GetPrimAtPath("/Fountain/Pool/my_pool"))
    assert pool.GetPointsAttr().GetTimeSamples() == [0.0, 1.0]
