#include "output/frame_writer.hpp"

#include "output/ply_writer.hpp"
#include "output/png_io.hpp"
#include "output/pool_surface.hpp"
#include "output/safe_file.hpp"
#include "output/wetmap_atlas.hpp"

#if FOUNTAIN_OUTPUT_HAS_PREVIEW
#include "preview/camera.hpp"
#include "preview/renderer.hpp"
#endif
#if FOUNTAIN_OUTPUT_HAS_OPENVDB
#include "vdb/spray_surface.hpp"
#endif

#include <spdlog/spdlog.h>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace fountain::output {

bool build_has_preview() { return FOUNTAIN_OUTPUT_HAS_PREVIEW != 0; }
bool build_has_openvdb() { return FOUNTAIN_OUTPUT_HAS_OPENVDB != 0; }

std::string frame_name(const std::string& prefix, int frame) {
    if (frame < 0) throw OutputError("frame number " + std::to_string(frame) + " is negative");
    char digits[16];
    std::snprintf(digits, sizeof digits, "%04d", frame);
    return prefix + digits;
}

namespace {

// Module names become file names: refuse what would escape the folder.
const std::string& safe_module(const std::string& name) {
    if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos ||
        name.find('\0') != std::string::npos)
        throw OutputError("module name '" + name + "' cannot be used in an output file name");
    return name;
}

// The first executable `name` on PATH, or empty.
fs::path find_on_path(const std::string& name) {
    const char* path = std::getenv("PATH");
    if (!path) return {};
    std::stringstream dirs(path);
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
        const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
        if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) return candidate;
    }
    return {};
}

// Runs a program without a shell (no quoting issues); its exit status.
int run_program(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

#if FOUNTAIN_OUTPUT_HAS_PREVIEW
struct FrameWriter::Preview {
    preview::Renderer renderer;
    Preview(int w, int h) : renderer(w, h) {}
};
#else
struct FrameWriter::Preview {};
#endif

FrameWriter::FrameWriter(const OutputSettings& settings, fs::path out_dir)
    : settings_(settings), out_(std::move(out_dir)) {
    if (settings_.every < 1)
        throw OutputError("output.every must be >= 1 (got " + std::to_string(settings_.every) + ")");
    if (settings_.preview.enabled) {
#if FOUNTAIN_OUTPUT_HAS_PREVIEW
        preview::validate_preview_settings(settings_.preview);
#else
        throw OutputError("output.preview: this build of Fountain has no preview renderer "
                          "(built with FOUNTAIN_WITH_PREVIEW=OFF); switch the preview off");
#endif
    }
    if (settings_.spray_vdb.enabled) {
#if !FOUNTAIN_OUTPUT_HAS_OPENVDB
        throw OutputError("output.spray_vdb: this build of Fountain has no OpenVDB "
                          "(built with FOUNTAIN_WITH_OPENVDB=OFF); remove spray_vdb");
#else
        if (!(settings_.spray_vdb.voxel > 0))
            throw OutputError("output.spray_vdb.voxel must be > 0 (got " + std::to_string(settings_.spray_vdb.voxel) +
                              ")");
        if (!(settings_.spray_vdb.radius_scale > 0))
            throw OutputError("output.spray_vdb.radius_scale must be > 0 (got " +
                              std::to_string(settings_.spray_vdb.radius_scale) + ")");
#endif
    }
    ensure_directory(out_);
#if FOUNTAIN_OUTPUT_HAS_PREVIEW
    if (settings_.preview.enabled)
        preview_ = std::make_unique<Preview>(settings_.preview.width, settings_.preview.height);
#endif
}

FrameWriter::~FrameWriter() = default;

void FrameWriter::write(const Snapshot& s) {
    if (s.frame < 0) throw OutputError("frame number " + std::to_string(s.frame) + " is negative");
    if (s.frame % settings_.every != 0) return;
    if (settings_.preview.enabled) write_preview(s);
    if (settings_.spray_vdb.enabled) write_spray(s);
    if (settings_.particles) write_particles(s);
    if (settings_.pool_mesh) write_pool(s);
    if (settings_.wetmap) write_wetmaps(s);
}

void FrameWriter::write_preview(const Snapshot& s) {
#if FOUNTAIN_OUTPUT_HAS_PREVIEW
    const fs::path dir = out_ / "preview";
    ensure_directory(dir);
    write_png(dir / (frame_name("frame_", s.frame) + ".png"), preview_->renderer.render(s, settings_.preview));
    if (preview_frames_++ == 0) first_frame_ = s.frame, first_time_ = s.time;
    last_frame_ = s.frame;
    last_time_ = s.time;
#else
    (void)s;
#endif
}

void FrameWriter::write_spray(const Snapshot& s) {
#if FOUNTAIN_OUTPUT_HAS_OPENVDB
    const fs::path dir = out_ / "spray";
    ensure_directory(dir);
    // Every "spray" set goes into one level set: one file per frame.
    std::vector<const ParticleSet*> sets;
    for (const auto& p : s.particles)
        if (p.type == "spray") sets.push_back(&p);
    const vdb::SpraySurface surface = vdb::SpraySurface::build(sets, settings_.spray_vdb, s.frame, s.time);
    const std::string base = frame_name("spray_", s.frame);
    write_via_temp_path(dir / (base + ".vdb"), [&](const fs::path& temp) { surface.write(temp); });
    if (settings_.spray_vdb.mesh) {
        const vdb::TriangleMesh mesh = surface.mesh();
        write_mesh_ply(dir / (base + ".ply"), mesh.points, mesh.triangles);
    }
#else
    (void)s;
#endif
}

void FrameWriter::write_particles(const Snapshot& s) {
    const fs::path dir = out_ / "particles";
    ensure_directory(dir);
    for (const auto& p : s.particles)
        write_particles_ply(dir / (frame_name(safe_module(p.module) + "_", s.frame) + ".ply"), p);
}

void FrameWriter::write_pool(const Snapshot& s) {
    const fs::path dir = out_ / "pool";
    ensure_directory(dir);
    for (const auto& f : s.fields) {
        const PoolSurface pool = build_pool_surface(f.grid, f.module);
        write_mesh_ply(dir / (frame_name(safe_module(f.module) + "_", s.frame) + ".ply"), pool.points,
                       pool.triangles, pool.normals);
    }
}

void FrameWriter::write_wetmaps(const Snapshot& s) {
    const fs::path dir = out_ / "wetmap";
    ensure_directory(dir);
    for (const auto& w : s.wetmaps) {
        const std::string& module = safe_module(w.module);
        write_png(dir / (frame_name(module + "_", s.frame) + ".png"), wetmap_atlas(w));
        if (!obj_written_.count(module)) {
            write_wetmap_obj(dir / (module + "_uv.obj"), *w.mesh,
                             atlas_layout(w.map.triangle_count, w.map.resolution));
            obj_written_.insert(module);
        }
    }
}

void FrameWriter::finish() {
    if (!settings_.preview.enabled || !settings_.preview.video) return;
    if (preview_frames_ == 0) {
        spdlog::warn("output.preview.video: no preview frames were written, so no {}",
                     (out_ / "preview.mp4").string());
        return;
    }
    const fs::path ffmpeg = find_on_path("ffmpeg");
    if (ffmpeg.empty()) {
        spdlog::warn("output.preview.video: ffmpeg is not on PATH; frames are in {} but no preview.mp4",
                     (out_ / "preview").string());
        return;
    }
    // Frames per second of written frames, from the simulation clock.
    double fps = 25.0;
    if (preview_frames_ > 1 && last_time_ > first_time_)
        fps = double(preview_frames_ - 1) / (last_time_ - first_time_);
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.6g", fps);
    const fs::path final_path = out_ / "preview.mp4";
    write_via_temp_path(final_path, [&](const fs::path& temp) {
        // The temporary name must end in .mp4 for ffmpeg to pick the container.
        const fs::path temp_mp4 = temp.string() + ".mp4";
        const int rc = run_program({ffmpeg.string(), "-y", "-loglevel", "error", "-framerate", rate, "-pattern_type",
                                    "glob", "-i", (out_ / "preview" / "frame_*.png").string(), "-vf",
                                    "scale=trunc(iw/2)*2:trunc(ih/2)*2", "-pix_fmt", "yuv420p", temp_mp4.string()});
        std::error_code ec;
        if (rc != 0) {
            fs::remove(temp_mp4, ec);
            throw OutputError("ffmpeg (" + ffmpeg.string() + ") failed with exit status " + std::to_string(rc));
        }
        fs::rename(temp_mp4, temp, ec);
        if (ec) throw OutputError("cannot rename ffmpeg's output: " + ec.message());
    });
}

}  // namespace fountain::output
