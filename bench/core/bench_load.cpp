// What loading a scene costs against the mesh size and the emitter count
// (bench/RESULTS.md, "Cost in proportion"): Simulation::from_yaml, which is
// what --check runs (parse, validate, load and weld the mesh, create the
// modules), and one frame (10 steps) of 250 film particles on the mesh.
//
//   Load_Mesh/N      a film on a 2 m plane of N x N quads (2 N^2 triangles)
//   Frame_Mesh/N     the same scene, one frame after loading
//   Load_Emitters/N  N point emitters on a 2-triangle plane
//
// The counter rss_MB is the process's peak resident memory so far (it only
// grows: read each row against the ones before it).
#include "sim/simulation.hpp"

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

namespace {

namespace fs = std::filesystem;

fs::path scratch() {
    static const fs::path dir = [] {
        fs::path d = fs::temp_directory_path() / fmt::format("fountain_bench_load_{}", getpid());
        fs::create_directories(d);
        return d;
    }();
    return dir;
}

// A 2 m x 2 m plane tilted 30 degrees about y, n x n quads; written once per n.
std::string grid_obj(int n) {
    fs::path p = scratch() / fmt::format("plane_{}.obj", n);
    if (fs::exists(p)) return p.filename().string();
    std::ofstream f(p);
    const double h = 2.0 / n;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            double x = -1.0 + i * h;
            f << fmt::format("v {:.7f} {:.7f} {:.7f}\n", x * 0.866025, -1.0 + j * h, 1.0 - 0.5 * x);
        }
    const int w = n + 1;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            int a = j * w + i + 1;
            f << fmt::format("f {} {} {}\nf {} {} {}\n", a, a + 1, a + w + 1, a, a + w + 1, a + w);
        }
    return p.filename().string();
}

std::string scene(const std::string& mesh, const std::string& emitters) {
    return fmt::format(R"(fountain: 1
simulation:
  dt: 0.004166666666666667
  frame_rate: 24
  duration: 1
  seed: 1
  bounds: {{min: [-2, -2, -1], max: [2, 2, 3]}}
geometry:
  plane: {{mesh: {}}}
modules:
  film: {{type: surface, geometry: plane, model: report, wetmap: {{resolution: 8}}}}
emitters:
{}
)", mesh, emitters);
}

// 250 particles of 1e-4 kg in one frame (1/24 s).
const char* kSegment = "  top: {module: film, shape: segment, a: [-0.6, -0.5, 1.4], b: [-0.6, 0.5, 1.4], rate: 0.6, "
                       "particle_mass: 0.0001, velocity: [0.866, 0, -0.5]}\n";

std::unique_ptr<fountain::Simulation> load(const std::string& yaml) {
    fountain::Options o;
    o.plugin_paths = {FOUNTAIN_SURFACE_PLUGIN_DIR};
    return fountain::Simulation::from_yaml(yaml, "bench_load.yaml", scratch().string(), o);
}

double peak_rss_mb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;
}

void Load_Mesh(benchmark::State& state) {
    const int n = int(state.range(0));
    const std::string yaml = scene(grid_obj(n), kSegment);
    for (auto _ : state) benchmark::DoNotOptimize(load(yaml));
    state.counters["triangles"] = 2.0 * n * n;
    state.counters["rss_MB"] = peak_rss_mb();
}

void Frame_Mesh(benchmark::State& state) {
    const int n = int(state.range(0));
    const std::string yaml = scene(grid_obj(n), kSegment);
    for (auto _ : state) {
        state.PauseTiming();
        auto sim = load(yaml);
        state.ResumeTiming();
        for (int k = 0; k < 10; ++k) sim->step();
        state.PauseTiming();
        sim.reset();
        state.ResumeTiming();
    }
    state.counters["triangles"] = 2.0 * n * n;
    state.counters["rss_MB"] = peak_rss_mb();
}

void Load_Emitters(benchmark::State& state) {
    const int n = int(state.range(0));
    std::string em;
    for (int k = 0; k < n; ++k)
        em += fmt::format("  e{}: {{module: film, shape: point, position: [{:.4f}, {:.4f}, 1.4], rate: 1.0e-6, "
                          "particle_mass: 0.0001, velocity: [0.866, 0, -0.5]}}\n",
                          k, -0.6 + (k % 1000) * 1e-3, -0.5 + (k / 1000) * 2e-3);
    const std::string yaml = scene(grid_obj(1), em);
    for (auto _ : state) benchmark::DoNotOptimize(load(yaml));
    state.counters["emitters"] = n;
    state.counters["rss_MB"] = peak_rss_mb();
}

}  // namespace

BENCHMARK(Load_Emitters)->Arg(1000)->Arg(10000)->Arg(40000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Load_Mesh)->Arg(100)->Arg(300)->Arg(1000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Frame_Mesh)->Arg(100)->Arg(300)->Arg(1000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    std::error_code ec;
    fs::remove_all(scratch(), ec);
}
