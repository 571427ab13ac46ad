"""Keys of the report model that a film-model scene sets are named in a
warning at load, with their line (docs/scene-format.md, surface)."""

import shutil
import subprocess

import pytest

from conftest import SCENES, engine_binary

REPORT_KEYS = ["    friction: 0.001", "    wetmap: {wet_friction_factor: 0.3, saturation_flow: 0.2}"]


def check(tmp_path, model):
    exe = engine_binary()
    if not exe:
        pytest.skip("fountain-engine not found")
    lines = (SCENES / "film.yaml").read_text().splitlines()
    i = lines.index("    geometry: plate") + 1
    lines[i:i] = [f"    model: {model}"] + REPORT_KEYS
    (tmp_path / "film.yaml").write_text("\n".join(lines) + "\n")
    shutil.copy(SCENES / "plate.obj", tmp_path / "plate.obj")
    r = subprocess.run([exe, "--check", str(tmp_path / "film.yaml")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stderr, i + 2  # 1-based line of friction


def test_film_model_warns_about_report_keys_at_their_lines(tmp_path):
    err, line = check(tmp_path, "film")
    warned = [l for l in err.splitlines() if "model: film ignores it" in l]
    assert len(warned) == 3, err
    assert f"film.yaml:{line}:15: surface: 'friction'" in warned[0]
    assert f"film.yaml:{line + 1}:" in warned[1] and "'wetmap.wet_friction_factor'" in warned[1]
    assert f"film.yaml:{line + 1}:" in warned[2] and "'wetmap.saturation_flow'" in warned[2]


def test_report_model_uses_them_without_a_warning(tmp_path):
    err, _ = check(tmp_path, "report")
    assert "ignores it" not in err, err


@pytest.mark.parametrize("extra,message", [
    (["    capillary_pressure: true"], "capillary_pressure needs surface_tension > 0"),
    (["    model: report", "    surface_tension: 0.072", "    capillary_pressure: true"],
     "capillary_pressure is a law of model: film"),
    (["    model: report", "    velocity_sharing: true"], "velocity_sharing is a law of model: film"),
    (["    model: report", "    film_separation: true"], "film_separation is a law of model: film"),
])
def test_film_laws_without_their_parts_are_errors_at_their_line(tmp_path, extra, message):
    exe = engine_binary()
    if not exe:
        pytest.skip("fountain-engine not found")
    line = with_lines(tmp_path, extra)
    r = subprocess.run([exe, "--check", str(tmp_path / "film.yaml")], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert f"film.yaml:{line}:" in r.stderr and message in r.stderr, r.stderr


def with_lines(tmp_path, extra):
    lines = (SCENES / "film.yaml").read_text().splitlines()
    i = lines.index("    geometry: plate") + 1
    lines[i:i] = extra
    (tmp_path / "film.yaml").write_text("\n".join(lines) + "\n")
    shutil.copy(SCENES / "plate.obj", tmp_path / "plate.obj")
    return i + len(extra)  # 1-based line of the last extra line


def test_edge_radius_below_zero_is_an_error_at_its_line(tmp_path):
    exe = engine_binary()
    if not exe:
        pytest.skip("fountain-engine not found")
    line = with_lines(tmp_path, ["    edge_radius: -0.001"])
    r = subprocess.run([exe, "--check", str(tmp_path / "film.yaml")], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert f"film.yaml:{line}:" in r.stderr and "edge_radius" in r.stderr and "out of range" in r.stderr, r.stderr


def test_edge_radius_under_the_report_model_is_named_in_a_warning(tmp_path):
    exe = engine_binary()
    if not exe:
        pytest.skip("fountain-engine not found")
    line = with_lines(tmp_path, ["    model: report", "    edge_radius: 0.002"])
    r = subprocess.run([exe, "--check", str(tmp_path / "film.yaml")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    warned = [l for l in r.stderr.splitlines() if "'edge_radius' is a parameter of model: film" in l]
    assert len(warned) == 1 and f"film.yaml:{line}:" in warned[0], r.stderr
