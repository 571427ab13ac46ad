"""Runs the wave benchmark (C++, 1 and 2 threads, STREAM triad) and the
numpy reference in one go and prints the table for bench/RESULTS.md.

    .venv/bin/python bench/wave/run_bench.py build/bin/bench_wave [BEFORE_BINARY]
With a second binary (an older build of the same benchmark) the two run
alternately, ROUNDS times each, and the table has both. Times are CPU time
(the process's, both threads' on 2 threads), the minimum over all
repetitions: other load on a shared machine does not count, and the
ratios to the triad of the same run are what an idle machine's wall times
give. The 2-thread figures are given per thread (CPU time / 2, the wall
time of an idle machine)."""
import collections
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SIZES = (256, 1024, 2048, 4096)


def cpp(binary, reps, runs):
    out = subprocess.run([binary, f"--benchmark_repetitions={reps}", "--benchmark_format=json",
                          "--benchmark_min_time=0.2"], check=True, capture_output=True, text=True).stdout
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") == "iteration":
            runs[b["run_name"]].append(b)


def best(runs, name):
    return min(runs[name], key=lambda b: b["cpu_time"])


def step_ms(runs, n, t, bench="BM_WaveStep"):
    return best(runs, f"{bench}/n:{n}/threads:{t}/process_time")["cpu_time"] / t


def numpy_ms(n, dtype, steps):
    out = subprocess.run([sys.executable, os.path.join(HERE, "numpy_wave.py"), "--n", str(n), "--dtype", dtype,
                          "--steps", str(steps)], check=True, capture_output=True, text=True).stdout
    return float(out.split(":")[1].split("ms")[0])


def main():
    after_bin = sys.argv[1] if len(sys.argv) > 1 else "build/bin/bench_wave"
    before_bin = sys.argv[2] if len(sys.argv) > 2 else None
    reps = int(os.environ.get("REPS", "3"))
    rounds = int(os.environ.get("ROUNDS", "2"))
    after, before = collections.defaultdict(list), collections.defaultdict(list)
    for _ in range(rounds):
        if before_bin:
            cpp(before_bin, reps, before)
        cpp(after_bin, reps, after)
    with open("/proc/loadavg") as f:
        print("load average after the C++ runs:", " ".join(f.read().split()[:3]))
    # Triad bandwidth per thread's CPU time, both builds' runs together (the same loop).
    triad = {}
    for n in (2048, 8192):
        for t in (1, 2):
            name = f"BM_Triad/n:{n}/threads:{t}/process_time"
            triad[n, t] = max(b["bytes_per_second"] for b in after[name] + before.get(name, [])) * t
            print(f"STREAM triad, {n}^2 doubles, {t} thread(s): {triad[n, t] / 1e9:.1f} GB/s")
    print()
    cols = "| grid |"
    if before_bin:
        cols += " before 1 thr (ms) | before 2 thr (ms) |"
    cols += " 1 thr (ms) | 2 thr (ms) | ns/node 1 thr | ns/node 2 thr | DRAM bound 24 B/node, 2 thr (ms) |"
    if before_bin:
        cols += " × bound before |"
    cols += " × bound | numpy f64 (ms) | numpy f32 (ms) | × numpy f32, 1 thr | × numpy f32, 2 thr |"
    print(cols)
    print("|" + "---|" * (cols.count("|") - 1))
    for n in SIZES:
        a1, a2 = step_ms(after, n, 1), step_ms(after, n, 2)
        bound = 24 * n * n / triad[8192, 2] * 1e3
        steps = 3 if n <= 1024 else 1
        f64, f32 = numpy_ms(n, "float64", steps), numpy_ms(n, "float32", steps)
        row = f"| {n}² |"
        if before_bin:
            b1, b2 = step_ms(before, n, 1), step_ms(before, n, 2)
            row += f" {b1:.3g} | {b2:.3g} |"
        row += f" {a1:.3g} | {a2:.3g} | {a1 * 1e6 / (n * n):.2f} | {a2 * 1e6 / (n * n):.2f} | {bound:.3g} |"
        if before_bin:
            row += f" {b2 / bound:.1f} |"
        row += f" {a2 / bound:.1f} | {f64:.4g} | {f32:.4g} | {f32 / a1:.1f} | {f32 / a2:.1f} |"
        print(row, flush=True)
    # The same basin on a bowl-shaped floor (no row on one ground), where present in the binaries.
    bowl = [n for n in SIZES if f"BM_WaveStepBowl/n:{n}/threads:1/process_time" in after]
    if bowl:
        print()
        cols = "| bowl floor |" + (" before 1 / 2 thr (ms) | × bound before, 2 thr |" if before_bin else "")
        print(cols + " 1 / 2 thr (ms) | ns/node 1 / 2 thr | × bound, 2 thr |")
        print("|" + "---|" * ((cols.count("|") - 1) + 3))
    for n in bowl:
        bound = 24 * n * n / triad[8192, 2] * 1e3
        a1, a2 = step_ms(after, n, 1, "BM_WaveStepBowl"), step_ms(after, n, 2, "BM_WaveStepBowl")
        row = f"| {n}² |"
        if before_bin and f"BM_WaveStepBowl/n:{n}/threads:1/process_time" in before:
            b1, b2 = step_ms(before, n, 1, "BM_WaveStepBowl"), step_ms(before, n, 2, "BM_WaveStepBowl")
            row += f" {b1:.3g} / {b2:.3g} | {b2 / bound:.1f} |"
        elif before_bin:
            row += " - | - |"
        row += f" {a1:.3g} / {a2:.3g} | {a1 * 1e6 / (n * n):.2f} / {a2 * 1e6 / (n * n):.2f} | {a2 / bound:.1f} |"
        print(row, flush=True)


if __name__ == "__main__":
    main()
