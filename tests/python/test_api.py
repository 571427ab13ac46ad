"""The module's surface: plugins, loading, stepping, stats, ledger, run()."""

import json
import os
import shutil
import subprocess

import numpy as np
import pytest

import fountain
from conftest import engine_binary


def test_builtin_plugins_are_listed():
    types = {p["type"]: p for p in fountain.plugins()}
    assert {"surface", "spray", "wave"} <= set(types)
    for t in ("surface", "spray", "wave"):
        p = types[t]
        assert p["id"].startswith("org.fountain.")
        assert p["version"].count(".") == 2
        assert isinstance(p["parameters"], list) and p["parameters"]
        assert {"path", "types", "default", "unit", "doc"} <= set(p["parameters"][0])
    assert types["wave"]["kind"] == "field"
    assert types["spray"]["kind"] == "particles"


def test_step_time_frame(jet):
    assert jet.time == 0.0 and jet.frame == 0
    jet.step()
    assert jet.time == pytest.approx(jet.dt)
    jet.step(3)
    assert jet.time == pytest.approx(4 * jet.dt)
    jet.run(frames=2)
    assert jet.frame == 2
    assert jet.time == pytest.approx(4 * jet.dt + 2 / jet.frame_rate)
    assert jet.steps_per_frame == 10
    assert jet.frame_count == 20


def test_path_like_and_str(jet_path):
    a = fountain.Simulation(jet_path)
    b = fountain.Simulation(str(jet_path))
    assert a.scene_path == b.scene_path
    assert "jet.yaml" in repr(a)


def test_stats_record_and_ledger(jet):
    jet.run(frames=3)
    s = jet.stats()
    assert list(s) == ["frame", "time", "modules", "transitions", "ledger"]
    assert s["frame"] == 3
    assert s["modules"]["spray"]["type"] == "spray"
    assert s["modules"]["spray"]["particles"] == jet.modules["spray"].count > 0
    assert s["modules"]["pool"]["type"] == "wave"
    led = jet.ledger
    assert set(led) == {"emitted", "alive", "held", "drained", "culled", "injected", "recirculated", "imbalance"}
    assert led == s["ledger"]
    assert led["emitted"] > 0
    total = led["alive"] + led["held"] + led["drained"] + led["culled"]
    assert total == pytest.approx(led["emitted"], rel=1e-9, abs=1e-12)


def test_modules_mapping(jet):
    mods = jet.modules
    assert list(mods) == ["spray", "pool"]
    spray, pool = mods["spray"], mods["pool"]
    assert (spray.name, spray.type, spray.kind) == ("spray", "spray", "particles")
    assert (pool.name, pool.type, pool.kind) == ("pool", "wave", "field")
    assert pool.particles == {}
    assert jet.module("pool").type == "wave"
    with pytest.raises(KeyError):
        jet.module("nope")
    with pytest.raises(AttributeError):
        spray.height


def test_run_out_writes_what_the_cli_writes(jet_path, tmp_path):
    sim = fountain.Simulation(jet_path, overrides={"output.particles": True})
    sim.run(frames=4, out=tmp_path / "py")
    lines = (tmp_path / "py" / "stats.jsonl").read_text().splitlines()
    assert len(lines) == 4
    assert [json.loads(l)["frame"] for l in lines] == [1, 2, 3, 4]
    assert not (tmp_path / "py" / "stats.jsonl.part").exists()
    assert (tmp_path / "py" / "particles" / "spray_0004.ply").exists()
    exe = engine_binary()
    if not exe:
        pytest.skip("fountain-engine not found")
    subprocess.run([exe, "--quiet", "--frames", "4", "--set", "output.particles=true", "--out", str(tmp_path / "cli"),
                    str(jet_path)], check=True)
    assert (tmp_path / "cli" / "stats.jsonl").read_text().splitlines() == lines

    def files(d):
        return sorted(str(p.relative_to(d)) for p in d.rglob("*") if p.is_file())

    assert files(tmp_path / "cli") == files(tmp_path / "py")
    for f in files(tmp_path / "cli"):
        assert (tmp_path / "cli" / f).read_bytes() == (tmp_path / "py" / f).read_bytes(), f


def test_run_timings_say_where_the_run_went(jet_path, tmp_path):
    """sim.run_timings: the CLI's timing summary for the last run(out=...),
    as numbers that add up (None before one and after a run without out)."""
    sim = fountain.Simulation(jet_path, overrides={"output.particles": True})
    assert sim.run_timings is None
    sim.run(frames=3, out=tmp_path / "py")
    t = sim.run_timings
    assert t["frames"] == 3 and t["write_queue"] == 2
    assert set(t["modules"]) == set(sim.modules)
    assert t["simulation"] == pytest.approx(t["host"] + sum(t["modules"].values()))
    assert 0 < t["simulation"] <= t["wall"]
    w = t["writer"]
    assert w["other_files"] > 0  # the particle files
    assert w["total"] == pytest.approx(sum(v for k, v in w.items() if k != "total"))
    assert t["cpu"]["process"] >= t["cpu"]["simulation_thread"] > 0 and t["cpu"]["writer_thread"] > 0
    assert t["cpu"]["preview_thread"] == 0  # no preview in this scene: no preview thread
    assert t["summary"].count("time: ") == 3 and "3 frames" in t["summary"]
    sim.run(frames=1)
    assert sim.run_timings is None


def test_run_out_true_uses_the_scene_output_dir(jet_dict, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    jet_dict["output"]["dir"] = "scene_out"
    fountain.Simulation(jet_dict).run(frames=1, out=True)
    assert len((tmp_path / "scene_out" / "stats.jsonl").read_text().splitlines()) == 1


def test_options_seed_threads_overrides(jet_path):
    base = fountain.Simulation(jet_path, threads=1)
    base.run(frames=2)
    other_seed = fountain.Simulation(jet_path, seed=99)
    assert other_seed.seed == 99
    other_seed.run(frames=2)
    assert other_seed.stats()["ledger"]["emitted"] > 0
    faster = fountain.Simulation(jet_path, overrides={"emitters.jet.rate": 0.8})
    faster.run(frames=2)
    assert faster.ledger["emitted"] == pytest.approx(4 * base.ledger["emitted"], rel=0.2)
    same = fountain.Simulation(jet_path, overrides=["emitters.jet.rate=0.8"])
    same.run(frames=2)
    assert same.stats() == faster.stats()
    assert fountain.Simulation(jet_path, seed=np.int64(7)).seed == 7


def test_options_of_the_wrong_kind_are_refused_by_name(jet_path):
    for seed, error in ((-1, ValueError), (2**53 + 1, ValueError), (1.5, TypeError), (True, TypeError)):
        with pytest.raises(error, match="seed must be"):
            fountain.Simulation(jet_path, seed=seed)
    with pytest.raises(TypeError, match="a list's entries are 'path.to.key=value' strings, not int"):
        fountain.Simulation(jet_path, overrides=[1, 2])
    with pytest.raises(TypeError, match="overrides must be a dict"):
        fountain.Simulation(jet_path, overrides=5)
    with pytest.raises(fountain.SceneError, match="is a folder, not a scene file"):
        fountain.Simulation(os.path.dirname(jet_path))


def test_height_view_and_set_height(jet):
    pool = jet.modules["pool"]
    g = pool.grid
    h = pool.height
    assert h.shape == (g["ny"], g["nx"]) == (30, 40)
    assert h.dtype == np.float64
    assert not h.flags.writeable
    assert pool.mask.shape == h.shape and pool.ground.shape == h.shape
    inside = pool.mask.astype(bool)
    assert np.allclose(h[inside], g["level"])
    bump = np.array(h)
    j, i = g["ny"] // 2, g["nx"] // 2
    bump[j, i] += 0.01
    pool.set_height(bump)
    assert pool.height[j, i] == pytest.approx(g["level"] + 0.01)
    jet.step()
    after = pool.height
    assert after[j, i] < g["level"] + 0.01  # the bump spreads
    assert after[j, i + 1] > g["level"]
    with pytest.raises(ValueError):
        pool.set_height(np.zeros((3, 3)))


def test_emit_many(jet):
    spray = jet.modules["spray"]
    before = jet.ledger["emitted"]
    n0 = spray.count
    pos = np.column_stack([np.linspace(-0.1, 0.1, 7), np.zeros(7), np.full(7, 1.0)])
    spray.emit(position=pos, velocity=np.zeros((7, 3)), mass=0.001)
    assert spray.count == n0 + 7
    assert jet.ledger["emitted"] == pytest.approx(before + 0.007)
    p = spray.particles
    assert np.allclose(p["position"][-7:], pos)
    spray.emit(position=[0, 0, 1], mass=[0.002])
    assert spray.count == n0 + 8
    spray.emit(position=pos[:2], velocity=[0, 0, 1], mass=np.array([0.001, 0.002]))
    assert np.allclose(spray.particles["velocity"][-2:], [[0, 0, 1], [0, 0, 1]])
    with pytest.raises(ValueError):
        spray.emit(position=np.zeros((3, 2)), mass=0.001)
    with pytest.raises(ValueError):
        spray.emit(position=pos, mass=np.ones(3))
    with pytest.raises(ValueError):
        spray.emit(position=pos, mass=-1.0)
    with pytest.raises(ValueError):
        jet.modules["pool"].emit(position=pos, mass=0.001)


def test_emit_on_surface_snaps_to_the_mesh(film_path):
    sim = fountain.Simulation(film_path)
    film = sim.modules["film"]
    film.emit(position=[[0.5, 0.1, 1.3], [0.25, -0.2, 0.7]], mass=1e-4)
    p = film.particles
    assert film.count == 2
    x, z = p["position"][:, 0], p["position"][:, 2]
    assert np.allclose(z, 1.0 - 0.4 * x, atol=1e-6)  # on the plate
    assert "triangle" in p and p["triangle"].dtype == np.uint32
    assert "uv" in p and p["uv"].shape == (2, 2)


def test_render_preview(jet, tmp_path):
    jet.run(frames=2)
    try:
        img = jet.render_preview(tmp_path / "p.png", width=64, height=48)
    except fountain.OutputError as e:
        pytest.skip(f"no preview in this build: {e}")
    assert img.shape[:2] == (48, 64) and img.dtype == np.uint8
    assert (tmp_path / "p.png").stat().st_size > 0


def test_save_and_load_state_continue_bit_for_bit(jet_path, tmp_path):
    straight = fountain.Simulation(jet_path)
    straight.run(frames=10)
    first = fountain.Simulation(jet_path)
    first.run(frames=5)
    state = tmp_path / "jet.state"
    first.save_state(state)  # path-like or str
    resumed = fountain.Simulation(jet_path)
    resumed.load_state(str(state))
    assert resumed.frame == 5 and resumed.time == first.time
    resumed.run(frames=5)
    assert resumed.stats() == straight.stats()
    for name, module in straight.modules.items():
        other = resumed.modules[name]
        if name == "pool":
            assert (module.height == other.height).all()
        else:
            for channel in ("position", "velocity", "mass", "id"):
                assert (module.particles[channel] == other.particles[channel]).all()


def test_load_state_refuses_another_scene(jet_path, film_path, tmp_path):
    state = tmp_path / "jet.state"
    sim = fountain.Simulation(jet_path)
    sim.step(3)
    sim.save_state(state)
    with pytest.raises(RuntimeError, match="saved from another scene"):
        fountain.Simulation(film_path).load_state(state)
    with pytest.raises(RuntimeError, match="has not stepped"):
        sim.load_state(state)


def test_run_into_the_same_folder_after_a_restart_keeps_earlier_records(jet_path, tmp_path):
    out, state = tmp_path / "out", tmp_path / "jet.state"
    first = fountain.Simulation(jet_path)
    first.run(frames=4, out=out)
    first.save_state(state)
    resumed = fountain.Simulation(jet_path)
    resumed.load_state(state)
    resumed.run(frames=3, out=out)
    frames = [json.loads(line)["frame"] for line in (out / "stats.jsonl").read_text().splitlines()]
    assert frames == list(range(1, 8))


def test_continued_and_resumed_runs_keep_the_earlier_records_as_the_cli(jet_path, tmp_path):
    """run(out=...) past frame 0 (a second run(), or after load_state) keeps
    the folder's records before it, as `fountain-engine --resume` does: the
    folder's stats.jsonl is byte for byte the one of an uninterrupted run."""
    one = fountain.Simulation(jet_path)
    one.run(frames=6, out=tmp_path / "one")
    expected = (tmp_path / "one" / "stats.jsonl").read_bytes()
    state = tmp_path / "jet.state"
    first = fountain.Simulation(jet_path)
    first.run(frames=3, out=tmp_path / "continued")
    first.save_state(state)
    shutil.copytree(tmp_path / "continued", tmp_path / "resumed")
    first.run(frames=3, out=tmp_path / "continued")
    resumed = fountain.Simulation(jet_path)
    resumed.load_state(state)
    resumed.run(frames=3, out=tmp_path / "resumed")
    for folder in ("continued", "resumed"):
        assert (tmp_path / folder / "stats.jsonl").read_bytes() == expected, folder
    exe = engine_binary()
    if not exe:
        pytest.skip("fountain-engine not found")
    cli, cli_state = tmp_path / "cli", tmp_path / "cli.state"
    base = [exe, "--quiet", "--out", str(cli)]
    subprocess.run(base + ["--frames", "3", "--save-state", str(cli_state), str(jet_path)], check=True)
    subprocess.run(base + ["--frames", "3", "--resume", str(cli_state), str(jet_path)], check=True)
    assert (cli / "stats.jsonl").read_bytes() == expected
