"""Shared fixtures of the Python tests. Run from the repository root:

    PYTHONPATH=build/python .venv/bin/python -m pytest -q tests/python
"""

import copy
import math
import os
import pathlib
import shutil

import pytest

import fountain

HERE = pathlib.Path(__file__).resolve().parent
SCENES = HERE / "scenes"

# The same scene as scenes/jet.yaml, as a dict (test_dict_scene.py checks
# that both give identical stats).
JET = {
    "fountain": 1,
    "simulation": {
        "dt": 0.005,
        "frame_rate": 20,
        "duration": 1,
        "gravity": [0, 0, -9.81],
        "seed": 3,
        "bounds": {"min": [-1, -1, -0.5], "max": [1, 1, 2]},
    },
    "modules": {
        "spray": {"type": "spray"},
        "pool": {
            "type": "wave",
            "origin": [-0.5, -0.5],
            "size": [1.0, 1.0],
            "resolution": [40, 30],
            "level": 0.1,
            "ground": 0,
            "mask": [[-0.45, -0.45], [0.45, -0.45], [0.45, 0.45], [-0.45, 0.45]],
            "damping_rate": 10.26,
        },
    },
    "emitters": {
        "jet": {
            "module": "spray",
            "shape": "disk",
            "center": [0, 0, 0.6],
            "radius": 0.02,
            "rate": 0.2,
            "particle_mass": 0.0005,
            "velocity": [0.3, 0, 0.5],
            "speed_spread": 0.1,
        }
    },
    "output": {"preview": False},
}


@pytest.fixture
def jet_dict():
    return copy.deepcopy(JET)


@pytest.fixture
def jet_path():
    return SCENES / "jet.yaml"


@pytest.fixture
def film_path():
    return SCENES / "film.yaml"


@pytest.fixture
def jet(jet_path):
    return fountain.Simulation(jet_path)


def engine_binary():
    """The CLI of the build this module comes from, or None."""
    env = os.environ.get("FOUNTAIN_ENGINE")
    if env:
        return env
    pkg = pathlib.Path(fountain.__file__).resolve().parent  # BUILD/python/fountain
    cand = pkg.parent.parent / "bin" / "fountain-engine"
    if cand.exists():
        return str(cand)
    return shutil.which("fountain-engine")


def close(a, b, tol=1e-12):
    return math.isclose(a, b, rel_tol=tol, abs_tol=tol)
