// Wave heightfield speed: ms per Kass-Miller step at 256^2 .. 4096^2 on 1
// and 2 threads (2048^2 and 4096^2: 190 and 755 MB of state, beyond the
// 8-64 MiB caches of users' machines; 4096^2 also beyond this machine's
// 480 MiB L3), and a STREAM-style triad (a = b + s c, 24 bytes per
// element) for the memory-bandwidth bound, on 2048^2 doubles (96 MiB, in
// a big L3) and 8192^2 (1.5 GiB, main memory). Times are the process's CPU
// time (both threads' on 2), so that other load on a shared machine does
// not count; the ratios to the triad, measured the same way in the same
// run, are what an idle machine's wall times give. Run through
// run_bench.py, which adds the numpy reference of the same method.
#include "solver.hpp"

#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <utility>
#include <vector>

namespace {

using fountain::wave::Grid;
using fountain::wave::Solver;

// A basin 0.5 m deep with a Gaussian bump, as in the tests; dt at Courant
// 0.5. Its floor is flat (ground 0) or, with bowl, rises as 0.025 r^2 to
// 0.2 m at the corners: no two nodes of a row on one ground, so the
// sweeps' per-row shortcuts for a flat floor never apply.
void wave_step(benchmark::State& state, bool bowl) {
    const size_t n = static_cast<size_t>(state.range(0));
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(1)));
    const double dx = 4.0 / static_cast<double>(n - 1), depth = 0.5, dt = 0.5 * dx / std::sqrt(9.81 * depth);
    Grid g{n, n, -2, -2, dx, dx};
    std::vector<double> ground(g.cells(), 0.0);
    if (bowl)
        for (size_t c = 0; c < ground.size(); ++c) {
            const double x = g.x(c % n), y = g.y(c / n);
            ground[c] = 0.025 * (x * x + y * y);
        }
    Solver s(g, std::move(ground), std::vector<uint8_t>(g.cells(), 1), 9.81, depth);
    std::vector<double> h(g.cells());
    for (size_t c = 0; c < h.size(); ++c) {
        double x = g.x(c % n), y = g.y(c / n);
        h[c] = depth + 0.01 * std::exp(-(x * x + y * y) / (2 * 0.05 * 0.05));
    }
    s.set_surface(h.data());
    for (auto _ : state) {
        s.step(dt, 0.0);
        benchmark::DoNotOptimize(s.height());
    }
    state.counters["cells"] = static_cast<double>(g.cells());
    state.counters["ns_per_node"] = benchmark::Counter(static_cast<double>(g.cells()) * 1e-9,
                                                       benchmark::Counter::kIsIterationInvariantRate |
                                                           benchmark::Counter::kInvert);
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * g.cells()));
}
void BM_WaveStep(benchmark::State& state) { wave_step(state, false); }
BENCHMARK(BM_WaveStep)
    ->ArgsProduct({{256, 1024, 2048, 4096}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
void BM_WaveStepBowl(benchmark::State& state) { wave_step(state, true); }
BENCHMARK(BM_WaveStepBowl)
    ->ArgsProduct({{2048, 4096}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// a[i] = b[i] + s c[i] over n^2 doubles: 24 bytes per element (STREAM
// counts no write-allocate). Blocks of 64 Ki elements across TBB threads.
// 2048^2 (96 MiB) fits a big L3 as the grids up to 2048^2 do; 8192^2
// (1.5 GiB) measures main memory.
void BM_Triad(benchmark::State& state) {
    const size_t n = static_cast<size_t>(state.range(0)), cells = n * n;
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(1)));
    std::vector<double> a(cells, 0.0), b(cells, 1.0), c(cells, 2.0);
    const double s = 3.0;
    for (auto _ : state) {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, cells, 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t i = r.begin(); i != r.end(); ++i) a[i] = b[i] + s * c[i];
        });
        benchmark::DoNotOptimize(a.data());
        benchmark::ClobberMemory();
    }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * cells * 24));
}
BENCHMARK(BM_Triad)
    ->ArgsProduct({{2048, 8192}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
