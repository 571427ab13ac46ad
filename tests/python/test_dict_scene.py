"""A dict scene and the same YAML file give identical stats."""

import math

import numpy as np

import fountain
from conftest import SCENES


def run_stats(sim, frames):
    out = []
    for _ in range(frames):
        sim.step_frame()
        out.append(sim.stats())
    return out


def test_dict_and_yaml_file_give_identical_stats(jet_dict, jet_path):
    a = run_stats(fountain.Simulation(jet_dict), 10)
    b = run_stats(fountain.Simulation(jet_path), 10)
    assert a == b
    assert a[-1]["modules"]["spray"]["particles"] > 0
    assert a[-1]["ledger"]["held"] != 0.0  # the pool caught some


def test_dict_and_file_particles_are_identical(jet_dict, jet_path):
    a, b = fountain.Simulation(jet_dict), fountain.Simulation(jet_path)
    a.run(frames=3)
    b.run(frames=3)
    pa, pb = a.modules["spray"].particles, b.modules["spray"].particles
    for k in pa:
        assert np.array_equal(pa[k], pb[k]), k
    assert np.array_equal(a.modules["pool"].height, b.modules["pool"].height)


def test_values_convert_exactly(jet_dict):
    # floats go through repr(): 0.1 + 0.2 must arrive as the same double
    jet_dict["simulation"]["dt"] = 1 / 240
    jet_dict["emitters"]["jet"]["velocity"] = (np.float64(0.1) + 0.2, 0, np.int64(1))  # tuple, numpy scalars
    jet_dict["emitters"]["jet"]["stop"] = math.inf
    sim = fountain.Simulation(jet_dict)
    assert sim.dt == 1 / 240
    sim.run(frames=1)
    assert sim.ledger["emitted"] > 0


def test_film_scene_as_dict_runs_all_three_plugins(film_path):
    scene = {
        "fountain": 1,
        "simulation": {"dt": 0.005, "frame_rate": 20, "duration": 1, "seed": 5,
                       "bounds": {"min": [-1, -1, -0.5], "max": [2, 1, 2]}},
        "geometry": {"plate": {"mesh": "plate.obj"}},
        "modules": {
            "film": {"type": "surface", "geometry": "plate"},
            "spray": {"type": "spray"},
            "pool": {"type": "wave", "origin": [-0.2, -0.6], "size": [1.8, 1.2], "resolution": [36, 24],
                     "level": 0.1, "ground": 0,
                     "mask": [[-0.15, -0.55], [1.55, -0.55], [1.55, 0.55], [-0.15, 0.55]]},
        },
        "emitters": {"top": {"module": "film", "shape": "segment", "a": [0.02, -0.3, 0.995],
                             "b": [0.02, 0.3, 0.995], "rate": 0.05, "particle_mass": 0.0001,
                             "velocity": [0.3, 0, -0.12], "speed_spread": 0.1}},
        "output": {"preview": False},
    }
    a = fountain.Simulation(scene, base_dir=SCENES)
    b = fountain.Simulation(film_path)
    assert run_stats(a, 8) == run_stats(b, 8)
