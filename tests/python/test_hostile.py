"""Hostile input through the Python API: scene dicts that hold themselves,
damaged or special state files, and writes that must keep the mass ledger
closed (or be refused)."""

import os
import time

import numpy as np
import pytest

import fountain


def quick(seconds=1.0):
    """Context: the block must finish within `seconds` (the hang cases)."""

    class Timer:
        def __enter__(self):
            self.t0 = time.monotonic()

        def __exit__(self, *exc):
            assert time.monotonic() - self.t0 < seconds
            return False

    return Timer()


# --- scene dicts ------------------------------------------------------------


@pytest.mark.parametrize("where", ["top", "module", "list", "tuple", "deep"])
def test_a_dict_that_contains_itself_is_a_scene_error(jet_dict, where):
    if where == "top":
        jet_dict["modules"]["spray"]["again"] = jet_dict
    elif where == "module":
        jet_dict["modules"]["spray"]["self"] = jet_dict["modules"]
    elif where == "list":
        loop = [1, 2]
        loop.append(loop)
        jet_dict["simulation"]["gravity"] = loop
    elif where == "tuple":
        inner = []
        inner.append((inner,))
        jet_dict["modules"]["pool"]["mask"] = inner
    else:
        d = jet_dict["modules"]["pool"]
        d["x"] = {"y": {"z": [d]}}
    with quick(), pytest.raises(fountain.SceneError, match="contains itself"):
        fountain.Simulation(jet_dict)


def test_shared_sublists_cannot_multiply_without_bound(jet_dict):
    bomb = [1.0] * 10
    for _ in range(9):
        bomb = [bomb] * 10  # 10^10 values from a few kB of objects
    jet_dict["modules"]["spray"]["bomb"] = bomb
    with quick(), pytest.raises(fountain.SceneError, match="more than 1000000 values"):
        fountain.Simulation(jet_dict)


def test_deep_dicts_are_refused(jet_dict):
    deep = {}
    cur = deep
    for _ in range(400):
        cur["k"] = {}
        cur = cur["k"]
    jet_dict["modules"]["spray"]["deep"] = deep
    with quick(), pytest.raises(fountain.SceneError, match="deeper than 256"):
        fountain.Simulation(jet_dict)


def test_a_shared_but_acyclic_value_is_fine(jet_dict):
    v = [0.3, 0, 0.5]
    jet_dict["emitters"]["jet"]["velocity"] = v
    jet_dict["emitters"]["jet2"] = dict(jet_dict["emitters"]["jet"], velocity=v)
    assert fountain.Simulation(jet_dict).frame == 0


@pytest.mark.parametrize(
    "value, what",
    [
        (float("inf"), "not finite"),
        (1e308, "too large"),
    ],
)
def test_non_finite_dict_values_name_the_key(jet_dict, value, what):
    jet_dict["modules"]["pool"]["level"] = value
    with pytest.raises(fountain.SceneError, match=what) as e:
        fountain.Simulation(jet_dict)
    assert e.value.path == "modules.pool.level"


# --- state files --------------------------------------------------------------


def test_load_state_accepts_only_regular_files(jet_path, tmp_path):
    fifo = tmp_path / "state.fifo"
    os.mkfifo(fifo)
    cases = [(tmp_path, "it is a folder"), ("/dev/zero", "it is a device"), (fifo, "it is a FIFO")]
    for path, what in cases:
        sim = fountain.Simulation(jet_path)
        with quick(), pytest.raises(RuntimeError, match=what):
            sim.load_state(path)
        assert sim.frame == 0


def test_load_state_refuses_every_damaged_byte_sampled(jet_path, tmp_path):
    state = tmp_path / "jet.state"
    sim = fountain.Simulation(jet_path)
    sim.run(frames=3)
    sim.save_state(state)
    good = state.read_bytes()
    rng = np.random.default_rng(18)
    for at in list(range(0, 80, 3)) + list(rng.integers(0, len(good), 40)):
        bad = bytearray(good)
        bad[at] ^= 1 << int(rng.integers(0, 8))
        state.write_bytes(bytes(bad))
        fresh = fountain.Simulation(jet_path)
        with pytest.raises(RuntimeError, match=str(state) + ": not a usable saved state"):
            fresh.load_state(state)
        assert fresh.frame == 0 and fresh.modules["spray"].count == 0


# --- writes and the ledger ------------------------------------------------------


def test_set_height_is_booked_as_injected(jet):
    jet.run(frames=2)
    pool = jet.modules["pool"]
    before = jet.ledger
    assert before["injected"] == 0.0
    h = np.array(pool.height)
    j, i = h.shape[0] // 2, h.shape[1] // 2
    mass_before = pool.mass
    h[j, i] += 1.0  # the 1 m spike that used to give an imbalance of 150
    pool.set_height(h)
    led = jet.ledger
    assert led["injected"] == pytest.approx(pool.mass - mass_before, rel=1e-12)
    assert led["injected"] > 0
    assert abs(led["imbalance"]) < 1e-9
    jet.run(frames=3)
    assert abs(jet.ledger["imbalance"]) < 1e-9
    assert jet.stats()["ledger"]["injected"] == led["injected"]
    with pytest.raises(ValueError, match="not finite"):
        h[0, 0] = np.nan
        pool.set_height(h)


def test_mass_written_through_a_view_is_booked_or_refused(jet):
    jet.run(frames=2)
    spray = jet.modules["spray"]
    p = spray.particles
    p["mass"][0] += 0.25  # a positive write: booked as injected
    assert jet.ledger["injected"] == pytest.approx(0.25)
    assert abs(jet.ledger["imbalance"]) < 1e-9
    jet.step()
    assert abs(jet.ledger["imbalance"]) < 1e-9
    q = spray.particles
    q["mass"][1] = -10.0
    with pytest.raises(ValueError, match=r"module 'spray': particle 1 \(id \d+\) has mass -10 kg"):
        jet.step()
    q["mass"][1] = float("nan")
    with pytest.raises(ValueError, match="module 'spray': particle 1"):
        jet.step()
    q["mass"][1] = 1e-3
    q["position"][2, 0] = float("inf")
    with pytest.raises(ValueError, match=r"module 'spray': particle 2 \(id \d+\) .*position \(inf"):
        jet.step()


@pytest.mark.parametrize(
    "kwargs, what",
    [
        ({"position": "abc", "mass": 1e-3}, "position cannot be read as an array of numbers"),
        ({"position": [0, 0, 1], "velocity": "fast", "mass": 1e-3}, "velocity cannot be read"),
        ({"position": [0, 0, 1], "mass": "heavy"}, "mass cannot be read"),
    ],
)
def test_emit_with_wrong_values_says_which(jet, kwargs, what):
    with pytest.raises(TypeError, match=what):
        jet.modules["spray"].emit(**kwargs)
