#include "run/frame_writer.hpp"

#include "output/ply_writer.hpp"
#include "output/png_io.hpp"
#include "output/pool_surface.hpp"
#include "output/safe_file.hpp"
#include "output/wetmap_atlas.hpp"
#include "preview/camera.hpp"

#if FOUNTAIN_OUTPUT_HAS_PREVIEW
#include "preview/renderer.hpp"
#endif
#if FOUNTAIN_OUTPUT_HAS_OPENVDB
#include "vdb/spray_surface.hpp"
#endif

#include <spdlog/spdlog.h>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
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

FrameWriter::FrameWriter(const OutputSettings& settings, fs::path out_dir, const RunInfo& run, const Snapshot& start)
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
    if (!(settings_.film_mesh.min_thickness >= 0) || !std::isfinite(settings_.film_mesh.min_thickness))
        throw OutputError("output.film_mesh.min_thickness must be >= 0");
    // One camera for the whole run, so the preview and the final frames
    // (which read it from the manifest) show the same view.
    preview::validate_preview_settings(settings_.preview);
    // A resumed run without a camera of its own keeps the framing of the run
    // it continues (the automatic one depends on the state it starts from).
    PreviewSettings framing = settings_.preview;
    if (run.first_frame > 0 && !framing.has_camera)
        if (const auto earlier = manifest_camera(out_)) {
            framing.has_camera = true;
            for (int k = 0; k < 3; ++k)
                framing.eye[k] = earlier->eye[k], framing.target[k] = earlier->target[k], framing.up[k] = earlier->up[k];
            framing.fov = earlier->fov;
        }
    const preview::Camera cam = preview::make_camera(framing, start);
    preview_camera_ = settings_.preview;
    preview_camera_.has_camera = true;
    for (int k = 0; k < 3; ++k) {
        preview_camera_.eye[k] = cam.eye[k];
        preview_camera_.target[k] = cam.target[k];
        preview_camera_.up[k] = cam.up[k];
    }
    preview_camera_.fov = cam.fov_deg;

    ensure_directory(out_);
    manifest_.run = run;
    manifest_.every = settings_.every;
    CameraInfo& c = manifest_.camera;
    for (int k = 0; k < 3; ++k) c.eye[k] = cam.eye[k], c.target[k] = cam.target[k], c.up[k] = cam.up[k];
    c.fov = cam.fov_deg;
    c.width = settings_.preview.width;
    c.height = settings_.preview.height;
    manifest_.files = output_file_patterns(settings_);
    if (run.first_frame > 0)
        manifest_.frames =
            manifest_frames_before(out_, run.first_frame + 1, settings_.every, manifest_.files, run.modules);
    if (settings_.film_mesh.enabled) {
        manifest_.film_min_thickness = settings_.film_mesh.min_thickness;
        bool any = false;
        for (const ModuleInfo& m : run.modules)
            any |= std::find(m.capabilities.begin(), m.capabilities.end(), FTN_CAP_FILM) != m.capabilities.end();
        if (!any)
            spdlog::warn("output.film_mesh: no module answers {} (a film thickness field), so no film layers are "
                         "written",
                         FTN_CAP_FILM);
    }
    if (settings_.geometry) write_geometry(start);
    manifest_.write(out_);
}

FrameWriter::~FrameWriter() { close_renderer(); }

void FrameWriter::open_renderer() {
#if FOUNTAIN_OUTPUT_HAS_PREVIEW
    if (settings_.preview.enabled && !preview_)
        preview_ = std::make_unique<Preview>(settings_.preview.width, settings_.preview.height);
#endif
}

void FrameWriter::close_renderer() noexcept { preview_.reset(); }

struct FrameWriter::Water {
    std::vector<std::pair<std::string, FilmLayer>> films;  // module, layer
    std::vector<std::string> spray_modules;
    std::vector<float> spray_points;
    std::vector<uint32_t> spray_triangles;
    std::vector<float> spray_spheres;  // in place of the mesh: the isotropic level set's spheres
};

void FrameWriter::write(const Snapshot& s) {
    if (const std::shared_ptr<const Water> water = write_files(s)) write_preview(s, *water);
}

std::shared_ptr<const FrameWriter::Water> FrameWriter::write_files(const Snapshot& s) {
    if (s.frame < 0) throw OutputError("frame number " + std::to_string(s.frame) + " is negative");
    if (s.frame % settings_.every != 0) return nullptr;
    auto water = std::make_shared<Water>();
    if (settings_.spray_vdb.enabled) write_spray(s, *water);
    if (settings_.film_mesh.enabled) {
        ScopedSeconds t(timings_.film, &cpu_timings_.film);
        write_films(s, *water);
    }
    {
        ScopedSeconds t(timings_.other_files, &cpu_timings_.other_files);
        if (settings_.particles) write_particles(s);
        if (settings_.pool_mesh) write_pool(s);
        if (settings_.wetmap) write_wetmaps(s);
    }
    if (manifest_.frames.empty() || manifest_.frames.back() < s.frame) manifest_.frames.push_back(s.frame);
    if (!settings_.preview.enabled) return nullptr;
    return water;
}

void FrameWriter::write_preview(const Snapshot& s, const Water& water) {
#if FOUNTAIN_OUTPUT_HAS_PREVIEW
    const fs::path dir = out_ / "preview";
    ensure_directory(dir);
    // The same water as the files: the film layers and the spray surface.
    std::vector<preview::WaterSurface> surfaces;
    if (!settings_.preview.water_points) {
        for (const auto& [module, layer] : water.films) surfaces.push_back({{module}, &layer.points, &layer.triangles});
        if (!water.spray_modules.empty()) {
            preview::WaterSurface spray{water.spray_modules};
            if (water.spray_spheres.empty() && !water.spray_triangles.empty())
                spray.points = &water.spray_points, spray.triangles = &water.spray_triangles;
            else
                spray.spheres = &water.spray_spheres;
            surfaces.push_back(std::move(spray));
        }
    }
    Image image;
    {
        ScopedSeconds t(timings_.preview, &cpu_timings_.preview);
        open_renderer();
        image = preview_->renderer.render(s, preview_camera_, surfaces);
    }
    {
        ScopedSeconds t(timings_.encoding, &cpu_timings_.encoding);
        write_png(dir / (frame_name("frame_", s.frame) + ".png"), image);
    }
    if (preview_frames_++ == 0) first_frame_ = s.frame, first_time_ = s.time;
    last_frame_ = s.frame;
    last_time_ = s.time;
#else
    (void)s;
    (void)water;
#endif
}

void FrameWriter::write_spray(const Snapshot& s, Water& water) {
#if FOUNTAIN_OUTPUT_HAS_OPENVDB
    const fs::path dir = out_ / "spray";
    ensure_directory(dir);
    // Every set of drops (fountain.drops/1) goes into one level set: one
    // file per frame.
    std::vector<const ParticleSet*> sets;
    std::vector<std::string> modules;
    for (const auto& p : s.particles)
        if (p.has(FTN_CAP_DROPS)) sets.push_back(&p), modules.push_back(p.module);
    std::optional<ScopedSeconds> t(std::in_place, timings_.surfacing, &cpu_timings_.surfacing);
    const vdb::SpraySurface surface = vdb::SpraySurface::build(sets, settings_.spray_vdb, s.frame, s.time);
    t.emplace(timings_.spray_files, &cpu_timings_.spray_files);
    const std::string base = frame_name("spray_", s.frame);
    write_via_temp_path(dir / (base + ".vdb"), [&](const fs::path& temp) { surface.write(temp, settings_.spray_vdb.compression); });
    write_behind_.add(dir / (base + ".vdb"));
    // The preview draws an isotropic level set as its spheres (the same
    // surface, per pixel); only anisotropic kernels need the mesh for it.
    const bool preview = settings_.preview.enabled && !settings_.preview.water_points;
    const bool preview_mesh = preview && surface.spheres().empty() && surface.particle_count() > 0;
    if (preview) {
        water.spray_modules = std::move(modules);
        water.spray_spheres = surface.spheres();  // the surface goes with this frame's files
    }
    if (settings_.spray_vdb.mesh || preview_mesh) {
        t.emplace(timings_.surfacing, &cpu_timings_.surfacing);
        vdb::TriangleMesh mesh = surface.mesh();
        t.emplace(timings_.spray_files, &cpu_timings_.spray_files);
        if (settings_.spray_vdb.mesh) {
            write_mesh_ply(dir / (base + ".ply"), mesh.points, mesh.triangles, {},
                           {{{"vx", "vy", "vz"}, &mesh.velocity}});
            write_behind_.add(dir / (base + ".ply"));
        }
        if (preview_mesh) {
            water.spray_points = std::move(mesh.points);
            water.spray_triangles = std::move(mesh.triangles);
        }
    }
#else
    (void)s;
    (void)water;
#endif
}

void FrameWriter::write_particles(const Snapshot& s) {
    const fs::path dir = out_ / "particles";
    ensure_directory(dir);
    for (const auto& p : s.particles) {
        const fs::path file = dir / (frame_name(safe_module(p.module) + "_", s.frame) + ".ply");
        write_particles_ply(file, p);
        write_behind_.add(file);
    }
}

void FrameWriter::write_pool(const Snapshot& s) {
    const fs::path dir = out_ / "pool";
    ensure_directory(dir);
    for (const auto& f : s.fields) {
        const PoolSurface pool = build_pool_surface(f.grid, f.module);
        const fs::path file = dir / (frame_name(safe_module(f.module) + "_", s.frame) + ".ply");
        write_mesh_ply(file, pool.points, pool.triangles, pool.normals);
        write_behind_.add(file);
    }
}

void FrameWriter::write_wetmaps(const Snapshot& s) {
    const fs::path dir = out_ / "wetmap";
    ensure_directory(dir);
    for (const auto& w : s.wetmaps) {
        const std::string& module = safe_module(w.module);
        write_png(dir / (frame_name(module + "_", s.frame) + ".png"), wetmap_atlas(w));
        if (!obj_written_.count(module)) {
            const AtlasLayout layout = atlas_layout(w.map.triangle_count, w.map.resolution);
            write_mesh_obj(dir / (module + "_uv.obj"), *w.mesh, &layout);
            obj_written_.insert(module);
        }
    }
}

void FrameWriter::write_films(const Snapshot& s, Water& water) {
    const fs::path dir = out_ / "film";
    ensure_directory(dir);
    for (const auto& f : s.films) {
        FilmLayer layer = film_surfacer_.build(f, settings_.film_mesh.min_thickness);
        const fs::path file = dir / (frame_name(safe_module(f.module) + "_", s.frame) + ".ply");
        write_film_ply(file, f.module, layer);
        write_behind_.add(file);
        water.films.emplace_back(f.module, std::move(layer));
    }
}

void FrameWriter::write_geometry(const Snapshot& start) {
    const fs::path dir = out_ / "geometry";
    ensure_directory(dir);
    for (const geometry::Mesh* m : start.meshes) {
        if (!m) continue;
        const std::string& name = safe_module(m->name);
        ManifestGeometry g{name, "geometry/" + name + ".obj", ""};
        std::optional<AtlasLayout> atlas;
        for (const auto& w : start.wetmaps)
            if (w.mesh == m) {
                check_wetmap(w);
                atlas = atlas_layout(w.map.triangle_count, w.map.resolution);
                g.wetmap_module = w.module;
            }
        write_mesh_obj(out_ / g.file, *m, atlas ? &*atlas : nullptr);
        manifest_.geometry.push_back(g);
    }
}

void FrameWriter::finish() {
    manifest_.write(out_);
    encode_video();
}

void FrameWriter::encode_video() {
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
