// Surface film step throughput: 100k and 1M particles on a 10,000-triangle
// torus, gravity + friction + roughness on, about one edge crossing every
// 10 steps, on 1 and 2 threads; model report (0) and film (1: the
// thickness field built every step, kernel radius 1 cm); steps_per_frame
// 1: every step is read after (the host's step(), a script's hooks), 10:
// the steps of output frames of 10 steps, each but the last flagged
// FTN_STEP_UNREAD as the host's step_frame() does (the wedge scenes' 240
// Hz in 24 frames a second: the film then sums its deposit's momenta, for
// the film velocity output, in 1 step of 10); spatial_order 1: the
// particles kept in texel order (the first step sorts the emitted random
// order, the timed steps include the sorts the decay calls for); 10k and 10M
// particles on 2 threads for the cost per particle beyond any cache, and a
// STREAM-style triad over 8192^2 doubles as that run's memory bound. The
// module runs under the real host (fountain_testing's ModuleHost); the timed
// step is its own, through its descriptor on the host's store
// (ModuleHost::step_unchecked). Figures are CPU times of the main thread.
//   build/bin/bench_surface
#include "geometry/mesh.hpp"
#include "geometry/primitives.hpp"
#include "module_host.hpp"
#include "film_module.hpp"
#include "test_meshes.hpp"

#include <fountain/random.h>

#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <memory>

using namespace fountain;
using namespace fountain::testing;

namespace {

void BM_SurfaceStep(benchmark::State& state) {
    const size_t count = size_t(state.range(0));
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(state.range(1)));
    ModuleConfig config;
    config.set("model", state.range(2) ? "film" : "report");
    config.set("kernel_radius", 0.01);      // about 1.5 texels of this torus
    config.set("geometry", "torus");
    config.set("friction", 2e-5);           // v_inf = m g / k ~ 5 m/s for m = 1e-5
    config.set("adhesion", 1e5);            // nothing leaves: the count stays fixed
    config.set("roughness.amplitude", 0.3);
    config.set("roughness.scale", 0.1);
    config.set("spatial_order", state.range(4) != 0);
    SceneSettings scene;
    scene.name = "film";
    scene.dt = 1e-3;
    scene.seed = 3;
    scene.with_bounds(1e3);
    ModuleHost film(sdk::module_descriptor<surface::FilmModule>(), config,
                    {named("torus", geometry::make_torus(1.0, 0.3, 100, 50))}, scene);  // 10,000 triangles
    auto triangle = [&film](size_t i) { return film.channel<uint32_t>("triangle")[i]; };
    for (size_t i = 0; i < count; ++i) {
        double a = 6.283185307179586 * ftn_random_uniform(1, 0, i, 0, 0);
        double b = 6.283185307179586 * ftn_random_uniform(1, 0, i, 0, 1);
        Eigen::Vector3d p((1 + 0.3 * std::cos(b)) * std::cos(a), (1 + 0.3 * std::cos(b)) * std::sin(a), 0.3 * std::sin(b));
        film.emit(p, Eigen::Vector3d(-4 * std::sin(a), 4 * std::cos(a), 0), 1e-5);
    }
    std::string error;
    const size_t per_frame = size_t(state.range(3));
    size_t stepped = 0;
    auto step = [&] {
        const uint32_t flags = ++stepped % per_frame != 0 ? FTN_STEP_UNREAD : 0u;
        if (film.step_unchecked(&error, flags) != FTN_OK) state.SkipWithError(error.c_str());
    };
    for (int n = 0; n < 20; ++n) step();  // settle into the flow
    std::vector<uint32_t> before(count);
    size_t crossed = 0, steps = 0, compared = 0, left = 0;
    auto sorts = [&film] { return film.instance<surface::FilmModule>().sorts(); };
    for (auto _ : state) {
        // The crossing count is the benchmark's own bookkeeping (two serial
        // passes over the triangles): kept out of the timed step, and left
        // out of a step that sorted (its indices name other particles).
        state.PauseTiming();
        for (size_t i = 0; i < count; ++i) before[i] = triangle(i);
        const size_t sorted = sorts();
        state.ResumeTiming();
        step();
        state.PauseTiming();
        left += film.particles().fate_count();
        ++steps;
        if (sorts() == sorted) {
            for (size_t i = 0; i < count; ++i) crossed += triangle(i) != before[i];
            ++compared;
        }
        state.ResumeTiming();
    }
    state.SetItemsProcessed(int64_t(steps * count));
    // Bytes the step moves per particle through the host's arrays (a count
    // of the code's loads and stores, not a measurement): reads position,
    // velocity, mass, triangle, uv (76 B); writes position_prev (24 B,
    // streamed) and position, velocity, triangle, uv, thickness (76 B, each
    // line also read for ownership); the film model's deposit reads triangle
    // and uv again, mass and velocity (52 B; 28 B without the velocity in
    // an unread step) on each of its ranges' threads.
    const double ranges = state.range(2) ? double(state.range(1)) : 0.0;
    const double deposit = (52.0 + 28.0 * double(per_frame - 1)) / double(per_frame);
    state.counters["bytes_per_particle_step"] = 76 + 24 + 2 * 76 + deposit * ranges;
    state.counters["steps_per_crossing"] = double(compared * count) / double(crossed ? crossed : 1);
    state.counters["left"] = double(left);  // fates set (adhesion holds all: none)
    state.counters["sorts"] = double(sorts());  // the settling steps' included
}

BENCHMARK(BM_SurfaceStep)
    ->ArgNames({"particles", "threads", "film", "steps_per_frame", "spatial_order"})
    ->Args({100000, 1, 0, 1, 0})
    ->Args({100000, 1, 1, 1, 0})
    ->Args({100000, 1, 1, 10, 0})
    ->Args({100000, 2, 0, 1, 0})
    ->Args({100000, 2, 1, 1, 0})
    ->Args({1000000, 1, 0, 1, 0})
    ->Args({1000000, 1, 1, 1, 0})
    ->Args({1000000, 1, 1, 10, 0})
    ->Args({1000000, 2, 0, 1, 0})
    ->Args({1000000, 2, 1, 1, 0})
    ->Args({10000, 2, 0, 1, 0})
    ->Args({10000, 2, 1, 1, 0})
    ->Args({10000, 2, 1, 10, 0})
    ->Args({100000, 1, 0, 1, 1})
    ->Args({100000, 1, 1, 10, 1})
    ->Args({1000000, 1, 0, 1, 1})
    ->Args({1000000, 1, 1, 10, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);
// 10M: 12 timed steps, so the timed steps include the sorts that the
// order's decay calls for (one every few steps), not 2 steps after one.
BENCHMARK(BM_SurfaceStep)
    ->ArgNames({"particles", "threads", "film", "steps_per_frame", "spatial_order"})
    ->Args({10000000, 2, 0, 1, 0})
    ->Args({10000000, 2, 1, 1, 0})
    ->Args({10000000, 2, 1, 10, 0})
    ->Args({10000000, 2, 0, 1, 1})
    ->Args({10000000, 2, 1, 10, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(12);

// The wedge fountain's column (scenes/meshes/column.obj: 3652 triangles,
// 8 texels a side, 1 cm texels) with the scene's film settings: kernel
// radius 5 cm, so a texel's row reaches 100-250 texels (the torus's 1 cm
// kernel: a few), roughness on. Particles at random points of the surface
// (by area), at rest, with a total mass that makes a film about 1 mm thick
// at any count; adhesion high enough that all stay (the count is fixed).
// The film slides down the sides, so most particles change texel every few
// steps and the spread of the changed texels is the field's main cost.
// Also the 10M film case of the column's peak memory (run it alone under
// /usr/bin/time -v), unsorted and with spatial_order (its sorts' scratch).
void BM_SurfaceWedge(benchmark::State& state) {
    const size_t count = size_t(state.range(0));
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(state.range(1)));
    geometry::Mesh column =
        geometry::load_mesh("column", FOUNTAIN_SOURCE_DIR "/scenes/meshes/column.obj", geometry::Transform{});
    const uint32_t nt = column.triangle_count();
    std::vector<double> cumulative(nt);
    double total = 0;
    auto corner = [&](uint32_t t, int c) { return Eigen::Vector3d(&column.vertices[3 * column.triangles[3 * t + c]]); };
    for (uint32_t t = 0; t < nt; ++t)
        cumulative[t] = total += 0.5 * (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0)).norm();
    ModuleConfig config;
    config.set("model", state.range(2) ? "film" : "report");
    config.set("kernel_radius", 0.05);  // the wedge scenes' kernel
    config.set("geometry", "column");
    config.set("viscosity", 1e-6);
    config.set("adhesion", 1e5);  // nothing leaves: the count stays fixed
    config.set("roughness.amplitude", 0.3);
    config.set("roughness.scale", 0.05);
    config.set("spatial_order", state.range(3) != 0);
    SceneSettings scene;
    scene.name = "film";
    scene.dt = 1.0 / 240;  // the wedge scenes' step
    scene.seed = 1;
    scene.with_bounds(1e3);
    ModuleHost film(sdk::module_descriptor<surface::FilmModule>(), config, {column}, scene);
    const geometry::Mesh& placed = column;
    const double mass = 1000.0 * 1e-3 * total / double(count);  // rho * 1 mm * area, shared out
    // In batches: the emit arrays stay small beside the store (peak memory).
    constexpr size_t kBatch = 1 << 20;
    std::vector<double> x, v, m;
    for (size_t first = 0; first < count; first += kBatch) {
        const size_t n = std::min(kBatch, count - first);
        x.assign(3 * n, 0.0), v.assign(3 * n, 0.0), m.assign(n, mass);
        for (size_t j = 0; j < n; ++j) {
            const size_t i = first + j;
            const double pick = total * ftn_random_uniform(2, 0, i, 0, 0);
            const uint32_t t = uint32_t(std::min<size_t>(
                std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(), nt - 1));
            double a = ftn_random_uniform(2, 0, i, 0, 1), b = ftn_random_uniform(2, 0, i, 0, 2);
            if (a + b > 1) a = 1 - a, b = 1 - b;
            const uint32_t* c = &placed.triangles[3 * t];
            for (int k = 0; k < 3; ++k)
                x[3 * j + k] = placed.vertices[3 * c[0] + k] + a * (placed.vertices[3 * c[1] + k] - placed.vertices[3 * c[0] + k]) +
                               b * (placed.vertices[3 * c[2] + k] - placed.vertices[3 * c[0] + k]);
        }
        film.emit(n, x.data(), v.data(), m.data());
    }
    x = {}, v = {}, m = {};
    std::string error;
    auto step = [&] {
        if (film.step_unchecked(&error) != FTN_OK) state.SkipWithError(error.c_str());
    };
    for (int n = 0; n < 20; ++n) step();  // settle into the flow
    size_t steps = 0;
    for (auto _ : state) {
        step();
        ++steps;
    }
    state.SetItemsProcessed(int64_t(steps * count));
    const auto& field = film.instance<surface::FilmModule>();
    if (state.range(2)) state.counters["stored_row_entries"] = double(field.field().stored_row_entries());
}

BENCHMARK(BM_SurfaceWedge)
    ->ArgNames({"particles", "threads", "film", "spatial_order"})
    ->Args({10000, 1, 0, 0})
    ->Args({10000, 1, 1, 0})
    ->Args({100000, 1, 0, 0})
    ->Args({100000, 1, 1, 0})
    ->Args({100000, 2, 0, 0})
    ->Args({100000, 2, 1, 0})
    ->Args({10000000, 2, 1, 0})
    ->Args({10000000, 2, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

// a = b + s c over three arrays of 8192^2 doubles (512 MiB each, far beyond
// any cache): 24 B per element (32 B where the store's line is read first),
// on the same threads as the film's step.
void BM_Triad(benchmark::State& state) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(state.range(0)));
    const size_t n = size_t(8192) * 8192;
    std::unique_ptr<double[]> a(new double[n]), b(new double[n]), c(new double[n]);
    auto fill = [&](double* x, double v) {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
            std::fill(x + r.begin(), x + r.end(), v);
        });
    };
    fill(a.get(), 0), fill(b.get(), 1), fill(c.get(), 2);
    for (auto _ : state) {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t i = r.begin(); i != r.end(); ++i) a[i] = b[i] + 3.0 * c[i];
        });
        benchmark::DoNotOptimize(a[n / 2]);
    }
    state.SetBytesProcessed(int64_t(state.iterations() * n * 24));
}

BENCHMARK(BM_Triad)->ArgNames({"threads"})->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
