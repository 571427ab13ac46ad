// The preview's cost on a shot's own frames, in CPU seconds: steps a scene
// (from a state saved with --save-state, or from its start) and renders
// each frame as the frame writer does (the spray's level set drawn as its
// spheres), then encodes the PNG. Each frame is rendered --repeat times and
// the least CPU of the repeats is kept, so a busy machine's noise counts
// less; the simulation's steps are not timed.
//
//   preview_shot SCENE [--state FILE] [--frames 24] [--repeat 3] [--threads 1] [--out DIR]
//
// Prints the CPU seconds over the frames of the rendering thread (the
// writer thread's part: GL calls, vertex work, setup), of the renderer's
// own threads (llvmpipe's rasterisers: the process's CPU less the calling
// thread's) and of the PNG encoding. --out writes the frames' PNGs
// (frame_NNNN.png) there, to compare two builds' images.
#include "output/png_io.hpp"
#include "preview/camera.hpp"
#include "preview/renderer.hpp"
#include "run/frame_writer.hpp"
#include "run/run_timings.hpp"
#include "run/snapshot_of.hpp"
#include "sim/simulation.hpp"
#include "vdb/spray_surface.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace fountain;

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::cerr << "usage: preview_shot SCENE [--state FILE] [--frames N] [--repeat R] [--threads T] [--out DIR]\n";
        return 2;
    }
    const std::string scene = argv[1];
    std::string state, out;
    int frames = 24, repeat = 3;
    Options opt;
    opt.threads = 1;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&] {
            if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
            return std::string(argv[++i]);
        };
        if (a == "--state") state = value();
        else if (a == "--frames") frames = std::stoi(value());
        else if (a == "--repeat") repeat = std::max(1, std::stoi(value()));
        else if (a == "--threads") opt.threads = std::stoi(value());
        else if (a == "--out") out = value();
        else throw std::runtime_error("unknown argument " + a);
    }
    auto sim = Simulation::load(scene, opt);
    if (!state.empty()) sim->load_state(state);
    const OutputSettings settings = effective_output(*sim);
    if (!settings.preview.enabled || !settings.spray_vdb.enabled || settings.spray_vdb.anisotropic)
        throw std::runtime_error(scene + ": needs a preview and an isotropic spray_vdb");
    // The camera as the frame writer resolves it: once, from the start.
    PreviewSettings camera = settings.preview;
    {
        const preview::Camera cam = preview::make_camera(settings.preview, snapshot_of(*sim, false));
        camera.has_camera = true;
        for (int k = 0; k < 3; ++k) camera.eye[k] = cam.eye[k], camera.target[k] = cam.target[k], camera.up[k] = cam.up[k];
        camera.fov = cam.fov_deg;
    }
    if (!out.empty()) fs::create_directories(out);
    preview::Renderer renderer(settings.preview.width, settings.preview.height);
    bool warm = false;
    double own = 0, others = 0, png = 0;
    size_t spheres = 0;
    const fs::path scratch = fs::temp_directory_path() / fmt::format("preview_shot_{}.png", ::getpid());
    for (int f = 0; f < frames; ++f) {
        sim->step_frame();
        const output::Snapshot s = snapshot_of(*sim, false);
        std::vector<const output::ParticleSet*> sets;
        std::vector<std::string> modules;
        for (const auto& p : s.particles)
            if (p.has(FTN_CAP_DROPS)) sets.push_back(&p), modules.push_back(p.module);
        const vdb::SpraySurface surface = vdb::SpraySurface::build(sets, settings.spray_vdb, s.frame, s.time);
        preview::WaterSurface water{modules};
        water.spheres = &surface.spheres();
        spheres += surface.spheres().size() / 4;
        const std::vector<preview::WaterSurface> surfaces{water};
        if (!warm) renderer.render(s, camera, surfaces), warm = true;  // shaders compile on first use
        double best_own = std::numeric_limits<double>::max(), best_others = 0;
        output::Image image;
        for (int r = 0; r < repeat; ++r) {
            const double t0 = thread_cpu_seconds(), p0 = process_cpu_seconds();
            image = renderer.render(s, camera, surfaces);
            const double t = thread_cpu_seconds() - t0, p = process_cpu_seconds() - p0;
            if (t + std::max(p - t, 0.0) < best_own + best_others) best_own = t, best_others = std::max(p - t, 0.0);
        }
        own += best_own;
        others += best_others;
        double best_png = std::numeric_limits<double>::max();
        for (int r = 0; r < repeat; ++r) {
            const double t0 = thread_cpu_seconds();
            output::write_png(scratch, image);
            best_png = std::min(best_png, thread_cpu_seconds() - t0);
        }
        png += best_png;
        if (!out.empty()) output::write_png(fs::path(out) / (output::frame_name("frame_", s.frame) + ".png"), image);
    }
    fs::remove(scratch);
    fmt::print("{} frames of {} ({} spheres a frame on average), CPU seconds, least of {}: rendering thread {:.3f}, "
               "renderer's threads {:.3f}, together {:.3f}; PNG encoding {:.3f}\n",
               frames, scene, spheres / size_t(std::max(frames, 1)), repeat, own, others, own + others, png);
    return 0;
} catch (const std::exception& e) {
    std::cerr << "preview_shot: " << e.what() << "\n";
    return 2;
}
