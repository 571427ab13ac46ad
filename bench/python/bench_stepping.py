#!/usr/bin/env python3
"""Stepping through Python against the CLI on the same scene.

    PYTHONPATH=build/python .venv/bin/python bench/python/bench_stepping.py \
        [--engine build/bin/fountain-engine] [--scene scenes/wedge_fountain_low.yaml] \
        [--frames 240] [--repeat 3]

Both runs write stats.jsonl to a scratch folder with the preview and the
VDB output switched off (--set output.preview=false, output.spray_vdb=false),
so what is compared is loading and stepping. Measured (best of --repeat, wall clock):
  cli          the fountain-engine process, start to exit
  py_run       in this process: fountain.Simulation(scene) + sim.run(frames, out)
  py_frames    the same with a Python loop of sim.step_frame() + sim.stats()
  py_hooks     py_run with a no-op on_step hook (the GIL taken every step)
and the stats of the runs are checked to be identical.
"""

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import fountain

ROOT = pathlib.Path(__file__).resolve().parents[2]


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times), times


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    default_engine = pathlib.Path(fountain.__file__).resolve().parents[2] / "bin" / "fountain-engine"
    ap.add_argument("--engine", default=str(default_engine))
    ap.add_argument("--scene", default=str(ROOT / "scenes" / "wedge_fountain_low.yaml"))
    ap.add_argument("--frames", type=int, default=240)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()
    overrides = ["output.preview=false", "output.spray_vdb=false"]
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="fountain-bench-py-"))

    def cli():
        cmd = [args.engine, "--quiet", "--frames", str(args.frames), "--out", str(tmp / "cli")]
        if args.threads:
            cmd += ["--threads", str(args.threads)]
        for o in overrides:
            cmd += ["--set", o]
        subprocess.run(cmd + [args.scene], check=True)

    def py_run(hook=False):
        sim = fountain.Simulation(args.scene, overrides=overrides, threads=args.threads)
        if hook:
            sim.on_step(lambda s: None)
        sim.run(frames=args.frames, out=tmp / ("hook" if hook else "py"))

    frames_stats = []

    def py_frames():
        sim = fountain.Simulation(args.scene, overrides=overrides, threads=args.threads)
        frames_stats.clear()
        for _ in range(args.frames):
            sim.step_frame()
            frames_stats.append(sim.stats())

    results = {}
    # interleave so that load on the shared machine hits all alike
    order = [("cli", cli), ("py_run", py_run), ("py_frames", py_frames), ("py_hooks", lambda: py_run(True))]
    all_times = {k: [] for k, _ in order}
    for _ in range(args.repeat):
        for k, f in order:
            t, _ = best(f, 1)
            all_times[k].append(t)
    for k in all_times:
        results[k] = min(all_times[k])

    cli_stats = (tmp / "cli" / "stats.jsonl").read_text().splitlines()
    py_stats = (tmp / "py" / "stats.jsonl").read_text().splitlines()
    hook_stats = (tmp / "hook" / "stats.jsonl").read_text().splitlines()
    same = cli_stats == py_stats == hook_stats and [json.loads(l) for l in cli_stats] == frames_stats

    print(f"scene {os.path.relpath(args.scene, ROOT)}, {args.frames} frames, preview and VDB off, best of {args.repeat}")
    for k, t in results.items():
        rel = (t / results["cli"] - 1) * 100
        print(f"  {k:10s} {t:8.3f} s  ({rel:+.1f}% vs cli)  all: {', '.join(f'{x:.3f}' for x in all_times[k])}")
    print("  stats identical:", same)
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
