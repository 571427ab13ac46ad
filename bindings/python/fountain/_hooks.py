"""Pure-Python helpers over the hook API."""

from __future__ import annotations

import json
import os

import numpy as np


class PointEmitter:
    """A Python emitter: `rate` kg/s of particles of `particle_mass` kg from
    `position`, with `velocity` plus a Gaussian `jitter` (m/s). Install it
    with ``sim.add_emitter(emitter)``; change ``emitter.rate`` from an
    ``on_step`` hook to animate the flow. The fractional particle carried
    between steps keeps the emitted mass exact on average.
    """

    def __init__(self, module, position, velocity=(0.0, 0.0, 0.0), rate=0.01, particle_mass=1e-5,
                 jitter=0.0, seed=0):
        self.module = module
        self.position = np.asarray(position, dtype=float).reshape(3)
        self.velocity = np.asarray(velocity, dtype=float).reshape(3)
        self.rate = float(rate)
        self.particle_mass = float(particle_mass)
        self.jitter = float(jitter)
        self.emitted = 0  # particles so far
        self._carry = 0.0
        self._rng = np.random.default_rng(seed)

    def __call__(self, sim, dt):
        self._carry += max(self.rate, 0.0) * dt / self.particle_mass
        n = int(self._carry)
        if n <= 0:
            return
        self._carry -= n
        pos = np.repeat(self.position[None, :], n, axis=0)
        vel = np.repeat(self.velocity[None, :], n, axis=0)
        if self.jitter > 0:
            vel = vel + self._rng.normal(0.0, self.jitter, size=(n, 3))
        sim.modules[self.module].emit(position=pos, velocity=vel, mass=self.particle_mass)
        self.emitted += n


def stats_series(source):
    """The records of a stats.jsonl file (or of an output folder holding one)
    as a list of dicts, for plotting."""
    path = os.fspath(source)
    if os.path.isdir(path):
        path = os.path.join(path, "stats.jsonl")
    with open(path, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]
