"""Zero-copy particle views: write-through, lifetime across growth."""

import gc

import numpy as np
import pytest

import fountain


def test_views_are_zero_copy_with_the_right_shapes(jet):
    jet.run(frames=2)
    spray = jet.modules["spray"]
    p = spray.particles
    n = spray.count
    assert n > 0
    assert p["position"].shape == (n, 3) and p["position"].dtype == np.float64
    assert p["velocity"].shape == (n, 3)
    assert p["mass"].shape == (n,)
    assert p["id"].shape == (n,) and p["id"].dtype == np.uint64
    assert p["position_prev"].shape == (n, 3)
    assert not p["id"].flags.writeable
    assert p["position"].flags.writeable and not p["position"].flags.owndata
    # two views of the same channel share memory
    assert np.shares_memory(p["position"], spray.particles["position"])
    assert len(np.unique(p["id"])) == n


def test_write_through_changes_the_next_step(jet):
    jet.run(frames=2)
    spray = jet.modules["spray"]
    p = spray.particles
    ids = np.array(p["id"])
    p["velocity"][:] = 0.0
    p["position"][:, 0] = 0.25
    start = np.array(p["position"])
    jet.step()
    q = spray.particles
    keep = np.isin(q["id"], ids)
    moved = q["position"][keep]
    assert np.all(np.diff(ids.astype(np.int64)) > 0)
    order = np.searchsorted(ids, q["id"][keep])
    assert np.allclose(moved[:, 0], 0.25, atol=1e-9)  # no horizontal speed left
    g, dt = 9.81, jet.dt
    dz = moved[:, 2] - start[order, 2]
    assert np.allclose(dz, -0.5 * g * dt * dt, rtol=1e-2, atol=1e-9)
    # mass written through shows in the ledger at once
    before = jet.ledger["alive"]
    q["mass"][0] += 0.5
    assert jet.ledger["alive"] == pytest.approx(before + 0.5)


def test_old_view_stays_readable_after_growth_and_deletion(jet_path):
    sim = fountain.Simulation(jet_path)
    sim.step()
    spray = sim.modules["spray"]
    old = spray.particles
    n_old = len(old["mass"])
    copy = {k: np.array(v) for k, v in old.items()}
    first_ids = copy["id"]
    # grow well past any capacity so the store reallocates
    spray.emit(position=np.tile([0.0, 0.0, 1.0], (5000, 1)), mass=1e-6)
    sim.run(frames=3)
    assert spray.count > 5 * max(n_old, 1)
    assert len(old["mass"]) == n_old  # an old view keeps its shape
    assert np.array_equal(old["id"], first_ids)  # and reads the storage it pointed at
    assert np.isfinite(old["position"]).all()
    new = spray.particles
    assert not np.shares_memory(new["position"], old["position"])
    # the views outlive the simulation itself
    del sim, spray, new
    gc.collect()
    assert np.array_equal(old["id"], first_ids)
    assert float(old["position"].sum()) == pytest.approx(float(old["position"].sum()))
    old["velocity"][:] = 1.0  # writing into a detached buffer is harmless


def test_views_of_an_empty_module(jet):
    p = jet.modules["spray"].particles
    assert p["position"].shape == (0, 3)
    assert p["mass"].shape == (0,)


def test_height_view_keeps_the_simulation_alive(jet_path):
    sim = fountain.Simulation(jet_path)
    h = sim.modules["pool"].height
    level = sim.modules["pool"].grid["level"]
    del sim
    gc.collect()
    assert h.max() == pytest.approx(level)


def test_film_thickness_view_and_channel(film_path):
    """The film's thickness field: a read-only (triangles, res, res) view in m
    holding the particles' water volume; the particles carry its value."""
    sim = fountain.Simulation(film_path)
    sim.run(frames=4)
    film = sim.modules["film"]
    h = film.thickness
    assert h.dtype == np.float64 and h.ndim == 3 and h.shape[1] == h.shape[2]
    assert not h.flags.writeable
    assert h.max() > 0 and h.min() >= 0
    t = film.particles["thickness"]
    assert t.shape == (film.count,) and (t > 0).any()
    with pytest.raises(AttributeError):
        sim.modules["spray"].thickness
