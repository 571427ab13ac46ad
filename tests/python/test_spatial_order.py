"""modules.film.spatial_order through the Python API, and
tests/scripts/compare_states.py that matches particles by id: a film-only
scene run with and without the sort stores its particles in another order
but gives every particle (by id) the same bytes in every channel, the same
wet map, and the same clock, emitters and transitions."""

import pathlib
import sys

import fountain
from conftest import SCENES

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "scripts"))
import compare_states  # noqa: E402


def film_only(spatial_order):
    """scenes/film.yaml without its spray and pool, whose float sums would
    see the film's order."""
    film = {"type": "surface", "geometry": "plate"}
    if spatial_order:
        film["spatial_order"] = True
    return {
        "fountain": 1,
        "simulation": {"dt": 0.005, "frame_rate": 20, "duration": 2, "gravity": [0, 0, -9.81], "seed": 5,
                       "bounds": {"min": [-1, -1, -0.5], "max": [2, 1, 2]}},
        "geometry": {"plate": {"mesh": str(SCENES / "plate.obj")}},
        "modules": {"film": film},
        "emitters": {"top": {"module": "film", "shape": "segment", "a": [0.02, -0.3, 0.995], "b": [0.02, 0.3, 0.995],
                             "rate": 0.05, "particle_mass": 0.0001, "velocity": [0.3, 0, -0.12],
                             "speed_spread": 0.1}},
        "output": {"preview": False},
    }


def test_sorted_film_is_the_same_film_in_another_order(tmp_path):
    paths = []
    for on in (False, True):
        sim = fountain.Simulation(film_only(on))
        sim.run()
        assert sim.frame == 40
        paths.append(tmp_path / f"order_{int(on)}.state")
        sim.save_state(str(paths[-1]))
    plain, ordered = (dict(compare_states.sections(p)) for p in paths)
    assert list(plain) == list(ordered)
    # The store's bytes differ (the particles were sorted) ...
    assert plain["module film"] != ordered["module film"]
    # ... but not the particles, matched by id.
    _, chans_a, ids_a, _ = compare_states.store(plain["module film"])
    _, chans_b, ids_b, _ = compare_states.store(ordered["module film"])
    assert len(ids_a) >= 1000 and sorted(ids_a) == sorted(ids_b) and list(ids_a) != list(ids_b)
    assert compare_states.by_id(chans_a, ids_a) == compare_states.by_id(chans_b, ids_b)
    # The plugin's part is the same wet map, then the sorting rule's count
    # (an array of three doubles: its 8-byte length, then 24 bytes).
    part = "module film (its plugin's part)"
    assert ordered[part][:len(plain[part])] == plain[part] and len(ordered[part]) == len(plain[part]) + 32
    for name in ("clock", "emitters", "transitions"):
        assert plain[name] == ordered[name]
    # The script's own verdict names only that part.
    assert compare_states.compare(*paths) == [f"section '{part}'"]
