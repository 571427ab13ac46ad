"""Python hooks: emitters, on_step, exporters; their errors; the GIL."""

import threading

import numpy as np
import pytest

import fountain


def test_hooks_run_at_the_right_times_with_the_right_data(jet):
    calls = []

    @jet.add_emitter
    def emitter(sim, dt):
        assert sim is jet
        calls.append(("emitter", round(sim.time / sim.dt), dt, sim.frame))

    @jet.on_step
    def after(sim):
        calls.append(("on_step", round(sim.time / sim.dt), sim.modules["spray"].count, sim.frame))

    def exporter(sim, frame):
        calls.append(("exporter", round(sim.time / sim.dt), frame, sim.frame))

    assert jet.add_exporter(exporter) is exporter
    jet.step(2)
    assert calls == [
        ("emitter", 0, jet.dt, 0),
        ("on_step", 1, calls[1][2], 0),
        ("emitter", 1, jet.dt, 0),
        ("on_step", 2, calls[3][2], 0),
    ]
    calls.clear()
    jet.run(frames=2)
    kinds = [c[0] for c in calls]
    assert kinds == (["emitter", "on_step"] * 10 + ["exporter"]) * 2
    exports = [c for c in calls if c[0] == "exporter"]
    assert exports == [("exporter", 12, 1, 1), ("exporter", 22, 2, 2)]
    # on_step sees the particles of the step that just ran
    steps = [c for c in calls if c[0] == "on_step"]
    assert steps[-1][2] == jet.modules["spray"].count
    assert jet.hooks == {"emitter": [emitter], "on_step": [after], "exporter": [exporter]}
    assert jet.remove_hook(after) and not jet.remove_hook(after)
    calls.clear()
    jet.step()
    assert [c[0] for c in calls] == ["emitter"]


def test_python_emitter_with_an_animated_rate(jet_path):
    sim = fountain.Simulation(jet_path, overrides={"emitters.jet.rate": 0.0})
    em = fountain.PointEmitter("spray", position=[0, 0, 0.8], velocity=[0, 0, 1], rate=0.5, particle_mass=1e-4)
    sim.add_emitter(em)

    @sim.on_step
    def animate(s):
        em.rate = 0.5 if s.time < 0.0975 else 0.0  # shut off after 20 steps (0.1 s)

    sim.run(frames=4)
    # 0.5 kg/s for 0.1 s (20 steps)
    assert 499 <= em.emitted <= 500  # 25 a step (up to rounding of the carry)
    assert sim.ledger["emitted"] == pytest.approx(em.emitted * 1e-4, rel=1e-9)
    assert sim.modules["spray"].count <= em.emitted
    assert sim.ledger["imbalance"] == pytest.approx(0.0, abs=1e-9)


def test_emitter_particles_show_in_the_views(jet_path):
    sim = fountain.Simulation(jet_path, overrides={"emitters.jet.rate": 0.0})

    @sim.add_emitter
    def one(s, dt):
        if s.time == 0.0:
            s.modules["spray"].emit(position=[[0.1, 0.0, 1.0]], velocity=[[0.0, 0.0, 0.0]], mass=0.003)

    sim.step()
    p = sim.modules["spray"].particles
    assert len(p["mass"]) == 1 and p["mass"][0] == 0.003
    assert p["position"][0, 2] < 1.0  # it was stepped in the step it was emitted


@pytest.mark.parametrize("kind", ["emitter", "on_step", "exporter"])
def test_exceptions_in_hooks_name_the_hook(jet, kind):
    def broken(*args):
        raise ValueError("boom")

    {"emitter": jet.add_emitter, "on_step": jet.on_step, "exporter": jet.add_exporter}[kind](broken)
    with pytest.raises(fountain.HookError) as info:
        jet.run(frames=1)
    err = info.value
    assert err.hook == kind
    assert err.callable is broken
    assert isinstance(err.__cause__, ValueError)
    assert f"{kind} hook" in str(err) and "broken" in str(err) and "boom" in str(err)
    assert isinstance(err, fountain.FountainError)
    # the simulation stays usable
    jet.remove_hook(broken)
    jet.run(frames=1)


def test_stepping_from_a_hook_is_refused(jet):
    jet.on_step(lambda sim: sim.step())
    with pytest.raises(fountain.HookError) as info:
        jet.step()
    assert isinstance(info.value.__cause__, RuntimeError)
    assert "from a hook" in str(info.value.__cause__)


def test_hook_must_be_callable(jet):
    with pytest.raises(TypeError):
        jet.on_step(42)


def test_gil_is_released_while_stepping(jet_path):
    sim = fountain.Simulation(jet_path)
    # enough particles that a step takes milliseconds (a waiting thread
    # needs that long to wake up and take the GIL)
    rng = np.random.default_rng(0)
    sim.modules["spray"].emit(position=rng.uniform(-0.4, 0.4, (100000, 3)) + [0, 0, 1.2], mass=1e-6)
    count = 0
    stop = threading.Event()

    def spin():
        nonlocal count
        while not stop.is_set():
            count += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        before = count
        sim.step(3)  # one call into C++
        during = count - before
    finally:
        stop.set()
        t.join()
    assert during > 100


def test_access_from_another_thread_while_stepping_is_refused(jet_path):
    sim = fountain.Simulation(jet_path)
    started, release = threading.Event(), threading.Event()
    errors = []

    @sim.on_step
    def wait(s):
        started.set()
        release.wait(5)

    def other():
        started.wait(5)
        try:
            sim.modules["spray"].particles
        except RuntimeError as e:
            errors.append(str(e))
        finally:
            release.set()

    t = threading.Thread(target=other)
    t.start()
    sim.step()
    t.join()
    assert errors and "another thread" in errors[0]
