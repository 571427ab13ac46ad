"""Runs the wave benchmark (C++, 1 and 2 threads, STREAM triad) and the
numpy reference in one go and prints the table for bench/RESULTS.md.

    .venv/bin/python bench/wave/run_bench.py build-wave/bin/bench_wave
Timings are the minimum over repetitions (robust against other load)."""
import collections
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def cpp(binary, reps):
    out = subprocess.run([binary, f"--benchmark_repetitions={reps}", "--benchmark_format=json",
                          "--benchmark_min_time=0.2"], check=True, capture_output=True, text=True).stdout
    runs = collections.defaultdict(list)
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") == "iteration":
            runs[b["run_name"]].append(b)
    return {k: min(v, key=lambda b: b["real_time"]) for k, v in runs.items()}


def numpy_ms(n, dtype, steps):
    out = subprocess.run([sys.executable, os.path.join(HERE, "numpy_wave.py"), "--n", str(n), "--dtype", dtype,
                          "--steps", str(steps)], check=True, capture_output=True, text=True).stdout
    return float(out.split(":")[1].split("ms")[0])


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else "build-wave/bin/bench_wave"
    reps = int(os.environ.get("REPS", "5"))
    r = cpp(binary, reps)
    triad, dram = {}, {}
    for t in (1, 2):
        triad[t] = r[f"BM_Triad/n:2048/threads:{t}/real_time"]["bytes_per_second"]
        dram[t] = r[f"BM_Triad/n:8192/threads:{t}/real_time"]["bytes_per_second"]
    print(f"STREAM triad, 2048^2 doubles (in L3, like the grids): {triad[1] / 1e9:.1f} GB/s on 1 thread, "
          f"{triad[2] / 1e9:.1f} GB/s on 2")
    print(f"STREAM triad, 8192^2 doubles (main memory): {dram[1] / 1e9:.1f} GB/s on 1 thread, "
          f"{dram[2] / 1e9:.1f} GB/s on 2")
    print()
    print("| grid | 1 thread (ms) | 2 threads (ms) | ns/node, 2 thr | bound 24 B/node, 2 thr (ms) | x bound | "
          "DRAM bound (ms) | x DRAM bound | numpy f64 (ms) | numpy f32 (ms) | speed-up vs f32 (2 thr) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for n in (256, 512, 1024, 2048, 4096):
        t1 = r[f"BM_WaveStep/n:{n}/threads:1/real_time"]["real_time"]
        t2 = r[f"BM_WaveStep/n:{n}/threads:2/real_time"]["real_time"]
        bound = 24 * n * n / triad[2] * 1e3
        dbound = 24 * n * n / dram[2] * 1e3
        steps = 5 if n <= 1024 else (2 if n <= 2048 else 1)
        f64 = numpy_ms(n, "float64", steps)
        f32 = numpy_ms(n, "float32", steps)
        print(f"| {n}^2 | {t1:.2f} | {t2:.2f} | {t2 * 1e6 / (n * n):.2f} | {bound:.2f} | {t2 / bound:.1f} | {dbound:.2f} | {t2 / dbound:.1f} | "
              f"{f64:.1f} | {f32:.1f} | {f32 / t2:.1f} |")


if __name__ == "__main__":
    main()
