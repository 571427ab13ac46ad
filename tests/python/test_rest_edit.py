"""Resting spray drops moved through the particle views wake and fall.

The spray skips asleep drops that have not moved since the last step. A
script that writes `position` and `position_prev` alike leaves no trace of a
move in the drops themselves; taking the views marks the module edited, so
its next step checks every asleep drop against its face again.
"""

import numpy as np
import pytest

import fountain


def scene(tmp_path):
    (tmp_path / "floor.obj").write_text(
        "v -0.5 -0.5 0.2\nv 0.5 -0.5 0.2\nv 0.5 0.5 0.2\nv -0.5 0.5 0.2\n"
        "v 0.5 -0.5 0.4\nv 0.5 0.5 0.4\n"
        "f 1 2 3\nf 1 3 4\nf 2 5 6\nf 2 6 3\n")  # a floor and a wall
    return {
        "fountain": 1,
        "simulation": {"dt": 0.005, "frame_rate": 20, "duration": 4,
                       "gravity": [0, 0, -9.81], "seed": 7,
                       "bounds": {"min": [-1, -1, -0.5], "max": [1, 1, 1]}},
        "geometry": {"floor": {"mesh": str(tmp_path / "floor.obj"),
                               "restitution": 0.0, "friction": 1.0}},
        "modules": {"spray": {"type": "spray", "colliders": ["floor"]}},
        "emitters": {"drops": {"module": "spray", "shape": "disk",
                               "center": [0, 0, 0.3], "radius": 0.1,
                               "rate": 0.02, "particle_mass": 1e-4,
                               "velocity": [0, 0, -0.1], "stop": 0.2}},
        "output": {"preview": False},
    }


def test_resting_drops_lifted_with_their_previous_position_fall(tmp_path):
    sim = fountain.Simulation(scene(tmp_path))
    sim.run(frames=20)  # 1 s: every drop has landed and come to rest
    spray = sim.modules["spray"]
    p = spray.particles
    n = spray.count
    assert n > 10
    assert np.all(p["velocity"] == 0.0)  # at rest on the floor
    assert np.allclose(p["position"][:, 2], 0.2, atol=0.01)
    rest = np.array(p["position"])
    # Lift every drop 1 cm (still within the colliders' bounds, where the
    # spray keeps asleep drops that have not moved) and write the same
    # previous position: no move is left in the drops, only the views' mark.
    p["position"][:, 2] += 0.01
    p["position_prev"][:] = p["position"]
    sim.step()
    q = spray.particles
    assert spray.count == n
    dz = q["position"][:, 2] - (rest[:, 2] + 0.01)
    g, dt = 9.81, sim.dt
    assert np.allclose(dz, -0.5 * g * dt * dt, rtol=1e-2)  # all fall
    sim.run(frames=10)  # and land on the floor again
    r = spray.particles
    assert np.allclose(r["position"][:, 2], rest[:, 2], atol=0.01)
    assert sim.ledger["alive"] == pytest.approx(n * 1e-4, rel=1e-12)
