"""Recirculation (emitters.NAME.source): an emitter draws its water from a
pool, whose volume drops by what it emits; the ledger books it as
`recirculated`, not as new water, and still closes."""

import subprocess

import pytest

import fountain

from conftest import engine_binary


def recirculating(jet_dict):
    jet_dict["emitters"]["jet"]["source"] = "pool"
    return jet_dict


def test_pool_drops_by_the_emitted_mass_while_nothing_returns(jet_dict):
    sim = fountain.Simulation(recirculating(jet_dict))
    pool, spray = sim.modules["pool"], sim.modules["spray"]
    full = pool.mass
    sim.step(30)  # 0.15 s: the jet (up from 0.6 m) has not come down yet
    led = sim.ledger
    alive = spray.mass
    assert led["emitted"] == 0.0
    # 0.2 kg/s for 0.15 s, in whole particles of 0.5 g.
    assert led["recirculated"] == pytest.approx(0.2 * 0.15, abs=0.0005 + 1e-12)
    assert alive == pytest.approx(led["recirculated"], rel=1e-12)
    assert full - pool.mass == pytest.approx(led["recirculated"], rel=1e-9)
    assert led["held"] == pytest.approx(-led["recirculated"], rel=1e-9)
    assert abs(led["imbalance"]) < 1e-9


def test_closed_loop_keeps_pool_plus_alive_and_the_ledger(jet_dict):
    sim = fountain.Simulation(recirculating(jet_dict))
    pool, spray = sim.modules["pool"], sim.modules["spray"]
    total = pool.mass + spray.mass
    worst = 0.0
    for _ in range(10):  # 2 s: the jet falls back into the pool it came from
        sim.step(40)
        led = sim.ledger
        worst = max(worst, abs(led["imbalance"]))
        assert pool.mass + spray.mass + led["culled"] == pytest.approx(total, rel=1e-12)
    led = sim.ledger
    assert led["emitted"] == 0.0
    assert led["recirculated"] == pytest.approx(0.4, abs=0.0005 + 1e-12)
    assert led["held"] > -led["recirculated"]  # water came back
    assert worst < 1e-9
    assert "recirculated" in sim.stats()["ledger"]


def test_a_pool_gives_at_most_what_it_holds(jet_dict):
    jet_dict["modules"]["pool"]["level"] = 0.0005  # 0.81 m^2 x 0.5 mm: about 0.4 kg
    jet_dict["emitters"]["jet"]["rate"] = 4.0
    jet_dict["emitters"]["jet"]["velocity"] = [0.3, 0, 3.0]  # high: nothing returns within the run
    sim = fountain.Simulation(recirculating(jet_dict))
    pool = sim.modules["pool"]
    full = pool.mass
    sim.step(40)  # owes 0.8 kg
    led = sim.ledger
    assert led["recirculated"] == pytest.approx(full, rel=1e-9)
    assert pool.mass == pytest.approx(0.0, abs=1e-9 * full)
    assert abs(led["imbalance"]) < 1e-9


def test_restart_continues_the_recirculation(jet_dict, tmp_path):
    a = fountain.Simulation(recirculating(jet_dict))
    a.step(100)
    a.save_state(tmp_path / "s.state")
    b = fountain.Simulation(recirculating(jet_dict))
    b.load_state(tmp_path / "s.state")
    assert b.ledger == a.ledger
    a.step(100)
    b.step(100)
    assert b.ledger == a.ledger
    assert b.modules["pool"].mass == a.modules["pool"].mass


BAD = """fountain: 1
simulation: {{dt: 0.005, bounds: {{min: [-1, -1, -0.5], max: [1, 1, 2]}}}}
modules:
  spray: {{type: spray}}
  pool: {{type: wave, origin: [-0.5, -0.5], size: [1, 1], resolution: [20, 20], level: 0.1, ground: 0}}
emitters:
  jet: {{module: spray, position: [0, 0, 0.6], rate: 0.2, particle_mass: 0.0005,
        source: {source}}}
"""


@pytest.mark.parametrize("source, what", [
    ("nosuch", "emitters.jet.source: unknown module 'nosuch'"),
    ("spray", "emitters.jet.source: module 'spray' (spray) is not a pool"),
    ("[pool]", "emitters.jet.source"),
])
def test_bad_source_is_a_located_scene_error(tmp_path, source, what):
    exe = engine_binary()
    if not exe:
        pytest.skip("fountain-engine not found")
    scene = tmp_path / "bad.yaml"
    scene.write_text(BAD.format(source=source))
    r = subprocess.run([exe, "--check", str(scene)], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert f"{scene}:8:17: error: " in r.stderr, r.stderr
    assert what in r.stderr
