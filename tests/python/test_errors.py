"""Scene and plugin errors arrive as the right types with their locations."""

import pickle

import pytest

import fountain


def test_unknown_key_in_a_dict_scene(jet_dict):
    jet_dict["modules"]["spray"]["bogus"] = 1
    with pytest.raises(fountain.SceneError) as info:
        fountain.Simulation(jet_dict)
    e = info.value
    assert e.file == "<dict>"
    assert e.line > 0 and e.column > 0
    assert e.path == "modules.spray.bogus"
    assert "unknown key 'bogus'" in e.message
    assert str(e).startswith(f"<dict>:{e.line}:{e.column}: error: ")
    assert isinstance(e, fountain.FountainError)


def test_wrong_type_in_a_dict_scene(jet_dict):
    jet_dict["emitters"]["jet"]["rate"] = "fast"  # a string stays a string
    with pytest.raises(fountain.SceneError) as info:
        fountain.Simulation(jet_dict)
    assert info.value.path == "emitters.jet.rate"
    assert "expected a number" in info.value.message


def test_unknown_module_type(jet_dict):
    jet_dict["modules"]["spray"]["type"] = "nosuch"
    with pytest.raises(fountain.SceneError, match="unknown module type 'nosuch'"):
        fountain.Simulation(jet_dict)


def test_error_in_a_scene_file_has_its_location(jet_path, tmp_path):
    lines = jet_path.read_text().splitlines()
    i = next(k for k, l in enumerate(lines) if l.strip().startswith("speed_spread:"))
    lines[i] = "    speed_spred: 0.1"
    bad = tmp_path / "bad.yaml"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(fountain.SceneError) as info:
        fountain.Simulation(bad)
    e = info.value
    assert e.file.endswith("bad.yaml")
    assert (e.line, e.column) == (i + 1, 5)
    assert e.path is None
    assert "speed_spred" in e.message


def test_missing_scene_file(tmp_path):
    with pytest.raises(fountain.SceneError) as info:
        fountain.Simulation(tmp_path / "nope.yaml")
    assert info.value.file.endswith("nope.yaml")


def test_yaml_syntax_error():
    with pytest.raises(fountain.SceneError) as info:
        fountain.Simulation.from_yaml("fountain: 1\nmodules: [a\n")
    assert info.value.file == "<yaml>" and info.value.line >= 2


def test_bad_override(jet_path):
    with pytest.raises(fountain.SceneError, match="emitters.jet.rate"):
        fountain.Simulation(jet_path, overrides={"emitters.jet.rate": "x"})
    with pytest.raises(fountain.SceneError, match="nope"):
        fountain.Simulation(jet_path, overrides=["emitters.jet.nope=3"])


def test_mesh_paths_resolve_against_base_dir(film_path, tmp_path):
    scene = {
        "fountain": 1,
        "simulation": {"dt": 0.01, "frame_rate": 10, "duration": 1, "bounds": {"min": [-2, -2, -2], "max": [2, 2, 2]}},
        "geometry": {"plate": {"mesh": "plate.obj"}},
        "modules": {"film": {"type": "surface", "geometry": "plate"}},
        "output": {"preview": False},
    }
    with pytest.raises(fountain.SceneError, match="not found") as info:
        fountain.Simulation(scene, base_dir=tmp_path)
    assert info.value.path == "geometry.plate.mesh"
    sim = fountain.Simulation(scene, base_dir=film_path.parent)
    assert sim.modules["film"].type == "surface"


def test_bad_python_values(jet_dict):
    with pytest.raises(TypeError, match="keys must be strings"):
        fountain.Simulation({"fountain": 1, 3: 4})
    jet_dict["simulation"]["seed"] = object()
    with pytest.raises(TypeError, match="cannot be of type object"):
        fountain.Simulation(jet_dict)
    with pytest.raises(TypeError):
        fountain.Simulation(42)


def test_plugin_errors(tmp_path, jet_dict):
    with pytest.raises(fountain.PluginError, match="not found"):
        fountain.load_plugin(tmp_path / "nope.so")
    fake = tmp_path / "fake.so"
    fake.write_bytes(b"not a shared library")
    with pytest.raises(fountain.PluginError, match="fake.so"):
        fountain.load_plugin(fake)
    with pytest.raises(fountain.PluginError):
        fountain.Simulation(jet_dict, plugins=[tmp_path / "nope.so"])


def test_scene_error_pickles():
    e = fountain.SceneError("bad", "a.yaml", 3, 4, "x.y")
    f = pickle.loads(pickle.dumps(e))
    assert (f.file, f.line, f.column, f.path, f.message) == ("a.yaml", 3, 4, "x.y", "bad")
    assert str(f) == str(e)
