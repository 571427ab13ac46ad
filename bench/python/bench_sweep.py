#!/usr/bin/env python3
"""Scheduling overhead of fountain.sweep: a sweep of N variants against the
sum of their single runs divided by the worker count.

    PYTHONPATH=build/python .venv/bin/python bench/python/bench_sweep.py \
        [--scene scenes/wedge_fountain_low.yaml] [--variants 8] [--frames 120] \
        [--workers 2] [--repeat 2] [--one-at-a-time]

The variants differ in simulation.seed. Single runs: each variant's
variant.yaml run by fountain-engine one after the other with the command
line and environment the sweep gives it (--threads 1, --checkpoint-every,
LP_NUM_THREADS=1 for the preview renderer), wall clock from start to exit. Sweep: fountain.sweep.run(...) on a LocalCluster of
--workers workers, wall clock from the call to its return (cluster start,
the checks of the sweep file, every variant, summary and contact sheet).
Ratio = sweep / (sum of single runs / workers); the issue's bound is 1.2.
Also printed: the variants' own wall times inside the sweep (runs side by
side share the machine) and the sweep against their sum / workers, which is
the scheduling overhead alone.
"""

import argparse
import io
import pathlib
import subprocess
import sys
import tempfile
import time

import fountain.sweep
from fountain.sweep.engine import find_engine
from fountain.sweep.variant import engine_env

ROOT = pathlib.Path(__file__).resolve().parents[2]


def single_runs(sweep, scratch):
    times = []
    for v in sweep.variants:
        d = scratch / v.name
        d.mkdir(parents=True)
        (d / "variant.yaml").write_text(v.text)
        t0 = time.monotonic()
        subprocess.run([find_engine(), "--quiet", "--threads", "1", "--checkpoint-every", str(sweep.checkpoint_every),
                        "--out", str(d), str(d / "variant.yaml")], env=engine_env(1), check=True)
        times.append(time.monotonic() - t0)
    return times


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default=str(ROOT / "scenes" / "wedge_fountain_low.yaml"))
    ap.add_argument("--variants", type=int, default=8)
    ap.add_argument("--frames", type=int, default=120)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--one-at-a-time", action="store_true",
                    help="the sweep on one worker with one core: no runs side by side, so the ratio "
                         "sweep / sum of single runs is the overhead even on a busy machine")
    a = ap.parse_args()
    if a.one_at_a_time:
        a.workers = 1
    spec = {"sweep": 1, "scene": str(pathlib.Path(a.scene).resolve()), "frames": a.frames,
            "parameters": {"simulation.seed": list(range(1, a.variants + 1))}}
    sweep = fountain.sweep.load(spec)
    print(f"{a.variants} variants of {a.scene}, {a.frames} frames each, {a.workers} workers")
    for r in range(a.repeat):
        with tempfile.TemporaryDirectory() as tmp:
            tmp = pathlib.Path(tmp)
            singles = single_runs(sweep, tmp / "single")
            t0 = time.monotonic()
            if a.one_at_a_time:
                from distributed import Client, LocalCluster

                with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, resources={"cores": 1},
                                  dashboard_address=None, scheduler_kwargs={"dashboard_address": ":0"}) as cluster, \
                        Client(cluster) as client:
                    rows = fountain.sweep.run(spec, client=client, out=tmp / "sweep", progress=io.StringIO())
            else:
                rows = fountain.sweep.run(spec, out=tmp / "sweep", workers=a.workers, progress=io.StringIO())
            wall = time.monotonic() - t0
            assert all(row["status"] == "ok" for row in rows)
            ideal = sum(singles) / a.workers
            inside = [row["wall_time"] for row in rows]
            print(f"round {r + 1}: single runs {' '.join(f'{t:.2f}' for t in singles)} s, sum {sum(singles):.2f} s; "
                  f"sweep {wall:.2f} s; sum/workers {ideal:.2f} s; ratio {wall / ideal:.3f}\n"
                  f"  the same runs inside the sweep (side by side): sum {sum(inside):.2f} s, "
                  f"x{sum(inside) / sum(singles):.2f} of alone; sweep / (their sum / workers) "
                  f"{wall / (sum(inside) / a.workers):.3f}")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
