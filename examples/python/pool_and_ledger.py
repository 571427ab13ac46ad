#!/usr/bin/env python3
"""A scene built as a dict: a spray jet, driven from Python, falling into a
wave pool. Runs it, then plots a wave profile through the pool and the mass
ledger over time.

    PYTHONPATH=build/python .venv/bin/python examples/python/pool_and_ledger.py [OUT]

With matplotlib installed it writes OUT/profile_and_ledger.png; without it,
OUT/preview.png through the engine's preview renderer and the two series as
CSV files. OUT defaults to out/python_example.
"""

import math
import pathlib
import sys

import numpy as np

import fountain

OUT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python_example")

scene = {
    "fountain": 1,
    "simulation": {
        "dt": 1 / 240,
        "frame_rate": 24,
        "duration": 1.5,
        "gravity": [0, 0, -9.81],
        "seed": 1,
        "bounds": {"min": [-1.5, -1.5, -0.5], "max": [1.5, 1.5, 2.5]},
    },
    "modules": {
        "spray": {"type": "spray", "drag": {"linear": 0.2}},
        "pool": {
            "type": "wave",
            "origin": [-1.0, -1.0],
            "size": [2.0, 2.0],
            "resolution": [100, 100],
            "level": 0.2,
            "ground": 0,
            "mask": [[-0.95, -0.95], [0.95, -0.95], [0.95, 0.95], [-0.95, 0.95]],
            "damping_rate": 2.41,
        },
    },
    # no emitters in the scene: the jet is a Python emitter below
    "output": {
        "preview": {"size": [480, 270], "camera": {"eye": [0, -3.2, 1.6], "target": [0, 0, 0.4], "up": [0, 0, 1]}},
    },
}

sim = fountain.Simulation(scene)

# A jet from 1.2 m up, aimed down and slightly forward, pulsing at 1 Hz.
jet = fountain.PointEmitter("spray", position=[-0.4, 0.0, 1.2], velocity=[0.6, 0.0, -0.5], rate=0.0,
                            particle_mass=2e-4, jitter=0.05, seed=1)
sim.add_emitter(jet)


@sim.on_step
def pulse(s):
    jet.rate = 0.4 * max(0.0, math.sin(2 * math.pi * s.time)) ** 2  # kg/s


ledger = []


@sim.add_exporter
def record(s, frame):
    ledger.append(dict(time=s.time, **s.ledger))


sim.run(out=OUT)  # the scene's duration; writes OUT/stats.jsonl and OUT/preview/frame_NNNN.png

pool = sim.modules["pool"]
g = pool.grid
j = g["ny"] // 2
x = g["origin"][0] + g["dx"] * np.arange(g["nx"])
profile = np.where(pool.mask[j] > 0, pool.height[j], np.nan)
t = np.array([r["time"] for r in ledger])
series = {k: np.array([r[k] for r in ledger]) for k in ("emitted", "alive", "held", "drained", "culled")}

print(f"{sim.frame} frames, t = {sim.time:.2f} s; emitted {series['emitted'][-1]:.4f} kg, "
      f"in the air {series['alive'][-1]:.4f} kg, in the pool {series['held'][-1]:.4f} kg, "
      f"imbalance {sim.ledger['imbalance']:.2e} kg")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None

OUT.mkdir(parents=True, exist_ok=True)
if plt is not None:
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 7))
    a.plot(x, profile)
    a.axhline(g["level"], color="grey", lw=0.5)
    a.set(xlabel="x (m)", ylabel="surface z (m)", title=f"wave profile at y = {g['origin'][1] + j * g['dy']:.2f} m, t = {sim.time:.2f} s")
    for k, v in series.items():
        b.plot(t, v, label=k)
    b.set(xlabel="time (s)", ylabel="mass (kg)", title="mass ledger")
    b.legend()
    fig.tight_layout()
    fig.savefig(OUT / "profile_and_ledger.png", dpi=100)
    print("wrote", OUT / "profile_and_ledger.png")
else:
    np.savetxt(OUT / "profile.csv", np.column_stack([x, profile]), delimiter=",", header="x,z", comments="")
    np.savetxt(OUT / "ledger.csv", np.column_stack([t] + list(series.values())), delimiter=",",
               header="time," + ",".join(series), comments="")
    try:
        sim.render_preview(OUT / "preview.png", width=480, height=270)
        print("matplotlib is not installed: wrote", OUT / "preview.png", "and the series as CSV")
    except fountain.OutputError as e:
        print("matplotlib is not installed and there is no preview:", e, "- wrote the series as CSV")
