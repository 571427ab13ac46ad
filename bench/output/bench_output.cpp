// Preview fps at 960x540 for a wedge-fountain-like frame with 100k particles,
// and OpenVDB surfacing time for 100k spray particles.
//   build-output/bin/bench_output --benchmark_min_time=2
#include "output/frame_writer.hpp"
#include "output/png_io.hpp"
#include "output/wetmap_atlas.hpp"

#if FOUNTAIN_OUTPUT_HAS_PREVIEW
#include "preview/renderer.hpp"
#endif
#if FOUNTAIN_OUTPUT_HAS_OPENVDB
#include "vdb/spray_surface.hpp"
#endif

#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

using namespace fountain;

namespace {

// CPU seconds of the whole process (all threads: llvmpipe's, TBB's). On a
// loaded machine wall time says little; CPU time per frame over 2 cores
// bounds what 2 idle cores would do.
double process_cpu_seconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// A wedge: a sloped face 1 m wide, 0.6 m long, subdivided n x n, plus its
// vertical back; 2 n^2 + 2 triangles.
geometry::Mesh wedge(int n) {
    geometry::Mesh m;
    m.name = "wedge";
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const double x = -0.5 + double(i) / n, s = double(j) / n;
            m.vertices.insert(m.vertices.end(), {x, -0.3 + 0.6 * s, 0.4 - 0.3 * s});
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            m.triangles.insert(m.triangles.end(), {a, b, d, a, d, c});
        }
    const uint32_t base = m.vertex_count();
    m.vertices.insert(m.vertices.end(), {-0.5, -0.3, 0.0, 0.5, -0.3, 0.0});
    m.triangles.insert(m.triangles.end(), {base, base + 1, uint32_t(n), base, uint32_t(n), 0});
    return m;
}

struct Particles {
    std::vector<double> pos, vel, mass;
    std::vector<uint64_t> id;
    output::ParticleSet set(const char* module, const char* type) const {
        output::ParticleSet s;
        s.module = module;
        s.type = type;
        s.count = mass.size();
        s.position = pos.data();
        s.velocity = vel.data();
        s.mass = mass.data();
        s.id = id.data();
        return s;
    }
};

// Film on the wedge face, or spray in a parabolic sheet in front of it.
Particles make_particles(size_t n, bool spray, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    Particles p;
    for (size_t i = 0; i < n; ++i) {
        const double x = -0.5 + u(rng), s = u(rng);
        if (spray) {
            const double t = s * 0.35;
            p.pos.insert(p.pos.end(), {x, 0.3 + 1.2 * t + 0.02 * u(rng), 0.1 + 0.8 * t - 4.9 * t * t});
        } else {
            p.pos.insert(p.pos.end(), {x, -0.3 + 0.6 * s, 0.401 - 0.3 * s});
        }
        p.vel.insert(p.vel.end(), {0, 1.2, -0.5});
        p.mass.push_back(spray ? 4e-6 : 2e-6);  // 1 mm and 0.8 mm drops
        p.id.push_back(i);
    }
    return p;
}

// The wet-map atlas of a 100k-triangle mesh at 8 texels (built per frame
// for the PNG and for the preview's texture).
void BM_WetmapAtlas100k(benchmark::State& state) {
    const geometry::Mesh mesh = wedge(224);
    const uint32_t res = 8;
    std::vector<float> texels(size_t(mesh.triangle_count()) * res * res);
    for (size_t i = 0; i < texels.size(); ++i) texels[i] = float(i % 7) / 6.f;
    output::WetmapView w;
    w.module = "film";
    w.mesh = &mesh;
    w.map = {sizeof(ftn_wetmap), "wedge", mesh.triangle_count(), res, texels.data()};
    for (auto _ : state) benchmark::DoNotOptimize(output::wetmap_atlas(w));
    state.counters["texels"] = double(texels.size());
}
BENCHMARK(BM_WetmapAtlas100k)->Unit(benchmark::kMillisecond);

#if FOUNTAIN_OUTPUT_HAS_PREVIEW
void BM_Preview960x540(benchmark::State& state) {
    const geometry::Mesh mesh = wedge(int(state.range(0)));
    const Particles film = make_particles(80000, false, 1), spray = make_particles(20000, true, 2);
    const uint32_t res = 8;
    std::vector<float> texels(size_t(mesh.triangle_count()) * res * res);
    for (size_t i = 0; i < texels.size(); ++i) texels[i] = float(i % 7) / 6.f;
    const uint32_t nx = 128, ny = 96;
    std::vector<double> h(nx * ny), g(nx * ny, -0.2);
    for (uint32_t j = 0; j < ny; ++j)
        for (uint32_t i = 0; i < nx; ++i) h[j * nx + i] = 0.005 * std::sin(0.3 * i) * std::cos(0.2 * j);
    std::vector<uint8_t> mask(nx * ny, 1);

    output::Snapshot s;
    s.meshes.push_back(&mesh);
    s.particles.push_back(film.set("film", "surface"));
    s.particles.push_back(spray.set("jet", "spray"));
    output::WetmapView w;
    w.module = "film";
    w.mesh = &mesh;
    w.map = {sizeof(ftn_wetmap), "wedge", mesh.triangle_count(), res, texels.data()};
    s.wetmaps.push_back(w);
    output::FieldView f;
    f.module = "pool";
    f.grid.struct_size = sizeof f.grid;
    f.grid.nx = nx;
    f.grid.ny = ny;
    f.grid.origin[0] = -0.8;
    f.grid.origin[1] = 0.3;
    f.grid.dx = f.grid.dy = 0.0125;
    f.grid.height = h.data();
    f.grid.ground = g.data();
    f.grid.mask = mask.data();
    s.fields.push_back(f);

    PreviewSettings settings;  // default camera, 960 x 540
    preview::Renderer renderer(settings.width, settings.height);
    benchmark::DoNotOptimize(renderer.render(s, settings));  // shader variants compile on first use
    const double cpu0 = process_cpu_seconds();
    for (auto _ : state) benchmark::DoNotOptimize(renderer.render(s, settings));
    state.counters["cpu_ms_per_frame"] = 1e3 * (process_cpu_seconds() - cpu0) / double(state.iterations());
    state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["triangles"] = double(mesh.triangle_count());
    if (state.range(1)) {  // also encode the PNG, as FrameWriter does
        const auto path = std::filesystem::temp_directory_path() / "fountain_bench_preview.png";
        const auto img = renderer.render(s, settings);
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < 5; ++i) output::write_png(path, img);
        state.counters["png_ms"] =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / 5;
        std::filesystem::remove(path);
    }
}
BENCHMARK(BM_Preview960x540)->Args({100, 1})->Args({224, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

#if FOUNTAIN_OUTPUT_HAS_OPENVDB
void BM_SpraySurface100k(benchmark::State& state) {
    const Particles spray = make_particles(100000, true, 3);
    const output::ParticleSet set = spray.set("jet", "spray");
    SprayVdbSettings settings;  // voxel 5 mm
    settings.enabled = true;
    const bool mesh = state.range(0) != 0;
    size_t voxels = 0, triangles = 0;
    const double cpu0 = process_cpu_seconds();
    for (auto _ : state) {
        const auto surface = vdb::SpraySurface::build({&set}, settings, 0, 0.0);
        voxels = surface.active_voxel_count();
        if (mesh) triangles = surface.mesh().triangles.size() / 3;
    }
    state.counters["cpu_ms"] = 1e3 * (process_cpu_seconds() - cpu0) / double(state.iterations());
    state.counters["active_voxels"] = double(voxels);
    if (mesh) state.counters["triangles"] = double(triangles);
}
BENCHMARK(BM_SpraySurface100k)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SprayVdbWrite100k(benchmark::State& state) {
    const Particles spray = make_particles(100000, true, 3);
    const output::ParticleSet set = spray.set("jet", "spray");
    SprayVdbSettings settings;
    settings.enabled = true;
    const auto surface = vdb::SpraySurface::build({&set}, settings, 0, 0.0);
    const auto path = std::filesystem::temp_directory_path() / "fountain_bench_spray.vdb";
    for (auto _ : state) surface.write(path);
    state.counters["MB"] = double(std::filesystem::file_size(path)) / 1e6;
    std::filesystem::remove(path);
}
BENCHMARK(BM_SprayVdbWrite100k)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

}  // namespace

BENCHMARK_MAIN();
