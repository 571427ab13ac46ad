"""The whole way from a run to a stage and frames: a 2-second run of the
wedge fountain by the engine of this build, then fountain-usd and
fountain-render on its output folder."""

import json
import pathlib
import subprocess

import pytest

from conftest import engine_binary
from test_render import ARGS, luminance, needs_blender, newly_wet_pixels

from fountain import render, usd

SCENE = pathlib.Path(__file__).resolve().parents[2] / "scenes" / "wedge_fountain.yaml"
# the preview stays on: the manifest's camera is then the scene's own
OUTPUTS = ["output.every=24", "simulation.duration=2", "output.geometry=true",
           "output.film_mesh=true", "output.wetmap=true", "output.pool_mesh=true", "output.particles=true",
           "output.spray_vdb.mesh=true"]


@pytest.fixture(scope="module")
def wedge_run(tmp_path_factory):
    engine = engine_binary()
    if not engine:
        pytest.skip("no fountain-engine binary (set FOUNTAIN_ENGINE or build the engine)")
    out = tmp_path_factory.mktemp("wedge")
    cmd = [engine, "--out", str(out)] + [a for s in OUTPUTS for a in ("--set", s)] + [str(SCENE)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (out / "fountain.json").exists(), "the engine wrote no fountain.json manifest"
    return out


def test_stage_of_a_wedge_run(wedge_run):
    from pxr import Usd, UsdGeom

    assert usd.main([str(wedge_run)]) == 0
    manifest = json.loads((wedge_run / "fountain.json").read_text())
    stage = Usd.Stage.Open(str(wedge_run / "fountain.usda"))
    films = [m for m, d in manifest["modules"].items() if "fountain.film/1" in d["capabilities"]]
    paths = ["/Fountain/Geometry/column", "/Fountain/Geometry/basin", "/Fountain/Spray/surface",
             "/Fountain/Spray/spray", "/Fountain/Pool/pool", "/Fountain/Camera"] + [f"/Fountain/Film/{m}" for m in films]
    for path in paths:
        assert stage.GetPrimAtPath(path).IsValid(), path
    frames = [float(f) for f in manifest["frames"]]
    pool = UsdGeom.Mesh(stage.GetPrimAtPath("/Fountain/Pool/pool"))
    assert pool.GetPointsAttr().GetTimeSamples() == frames
    spray = UsdGeom.Points(stage.GetPrimAtPath("/Fountain/Spray/spray"))
    assert spray.GetIdsAttr().GetTimeSamples() == frames  # (the low regime has no spray yet at 2 s)
    for m in films:
        film = UsdGeom.Mesh(stage.GetPrimAtPath(f"/Fountain/Film/{m}"))
        assert film.GetPointsAttr().GetTimeSamples() == frames
        assert len(film.GetPointsAttr().Get(frames[-1])) > 0  # the film has wet the stone by the end
    assert UsdGeom.Camera(stage.GetPrimAtPath("/Fountain/Camera")).GetCamera(0).frustum.GetPosition() == \
        pytest.approx(manifest["camera"]["eye"])


@needs_blender
def test_frames_of_a_wedge_run(wedge_run):
    frames = json.loads((wedge_run / "fountain.json").read_text())["frames"]
    a, b = frames[0], frames[1]
    assert render.main([str(wedge_run), "--frames", f"{a}:{b}"] + ARGS) == 0
    first, later = (wedge_run / "render" / f"frame_{f:04d}.png" for f in (a, b))
    assert first.exists() and later.exists()
    # where the wet map turned wet between the two frames, the stone under
    # the film is darker in the later frame
    wet = newly_wet_pixels(wedge_run, a, b, (192, 108))
    assert len(wet) > 20
    assert luminance(later, wet) < 0.95 * luminance(first, wet)
