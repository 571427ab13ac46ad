// The writer's spray work for a whole shot, stage by stage, in CPU seconds
// of one thread: reads the drops of every frame from a run's particle files
// (OUT/particles/MODULE_NNNN.ply, written with output.particles: true) and
// surfaces them as the frame writer does: the level set and velocity grid,
// the .vdb file, the file's mesh (volumeToMesh, for spray_vdb.mesh).
//
//   surface_shot OUT [--module spray] [--voxel 0.005] [--radius-scale 1.5]
//                [--anisotropic] [--threads 1] [--mesh]
//
// The particle files hold float positions and masses, so the grids are
// within float rounding of the run's own; the work is the same. The times
// are the calling thread's CPU seconds (with --threads 1, all the work): on a
// loaded machine they hold where wall seconds do not.
#include "output/snapshot.hpp"
#include "run/run_timings.hpp"
#include "vdb/spray_surface.hpp"

#include <tbb/global_control.h>

#include <fmt/format.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace fountain;

namespace {

// The drops of one particles PLY (docs/outputs.md: float x y z vx vy vz
// mass, then uint or double id), in the doubles a ParticleSet points at.
struct Drops {
    std::vector<double> pos, vel, mass;
    std::vector<uint64_t> id;
};

Drops read_particles(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open " + path.string());
    std::string line;
    size_t count = 0;
    bool id_double = false;
    while (std::getline(in, line) && line != "end_header") {
        std::istringstream ls(line);
        std::string word, type, name;
        ls >> word;
        if (word == "element") ls >> name >> count;
        if (word == "property" && (ls >> type >> name) && name == "id") id_double = type == "double";
    }
    if (!in) throw std::runtime_error(path.string() + ": no end_header");
    const size_t row = 7 * sizeof(float) + (id_double ? sizeof(double) : sizeof(uint32_t));
    std::vector<char> data(count * row);
    if (!in.read(data.data(), std::streamsize(data.size()))) throw std::runtime_error(path.string() + ": truncated");
    Drops d;
    for (size_t i = 0; i < count; ++i) {
        float f[7];
        std::memcpy(f, &data[i * row], sizeof f);
        d.pos.insert(d.pos.end(), {f[0], f[1], f[2]});
        d.vel.insert(d.vel.end(), {f[3], f[4], f[5]});
        d.mass.push_back(f[6]);
        d.id.push_back(i);
    }
    return d;
}

}  // namespace

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::cerr << "usage: surface_shot OUT [--module NAME] [--voxel M] [--radius-scale S] [--anisotropic] "
                     "[--threads N] [--mesh]\n";
        return 2;
    }
    const fs::path out = argv[1];
    std::string module = "spray";
    SprayVdbSettings settings;
    settings.enabled = true;
    settings.voxel = 0.005;
    settings.radius_scale = 1.5;  // the wedge shots'
    int threads = 1;
    bool mesh = false;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&] {
            if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
            return std::string(argv[++i]);
        };
        if (a == "--module") module = value();
        else if (a == "--voxel") settings.voxel = std::stod(value());
        else if (a == "--radius-scale") settings.radius_scale = std::stod(value());
        else if (a == "--anisotropic") settings.anisotropic = true;
        else if (a == "--threads") threads = std::stoi(value());
        else if (a == "--mesh") mesh = true;
        else throw std::runtime_error("unknown argument " + a);
    }
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(std::max(threads, 1)));

    // The frames in order of their number.
    std::map<int, fs::path> frames;
    const std::string prefix = module + "_";
    for (const auto& e : fs::directory_iterator(out / "particles")) {
        const std::string name = e.path().filename().string();
        if (name.rfind(prefix, 0) == 0 && e.path().extension() == ".ply")
            frames[std::stoi(name.substr(prefix.size()))] = e.path();
    }
    if (frames.empty()) throw std::runtime_error("no " + prefix + "NNNN.ply in " + (out / "particles").string());

    const fs::path vdb_path = fs::temp_directory_path() / fmt::format("surface_shot_{}.vdb", ::getpid());
    double read = 0, build = 0, write = 0, meshing = 0;
    size_t drops = 0, voxels = 0, triangles = 0, bytes = 0;
    for (const auto& [frame, path] : frames) {
        double ignored = 0;
        Drops d;
        {
            ScopedSeconds t(ignored, &read);
            d = read_particles(path);
        }
        output::ParticleSet set;
        set.module = module;
        set.type = "spray";
        set.capabilities = {FTN_CAP_DROPS};
        set.count = d.mass.size();
        set.position = d.pos.data();
        set.velocity = d.vel.data();
        set.mass = d.mass.data();
        set.id = d.id.data();
        drops += set.count;
        std::optional<vdb::SpraySurface> surface;
        {
            ScopedSeconds t(ignored, &build);
            surface.emplace(vdb::SpraySurface::build({&set}, settings, frame, 0.0));
        }
        voxels += surface->active_voxel_count();
        {
            ScopedSeconds t(ignored, &write);
            surface->write(vdb_path, settings.compression);
        }
        bytes += fs::file_size(vdb_path);
        if (mesh) {
            ScopedSeconds t(ignored, &meshing);
            triangles += surface->mesh().triangles.size() / 3;
        }
    }
    fs::remove(vdb_path);
    fmt::print("{} frames of '{}' from {}: {} drops, {} active voxels, {:.1f} MB of .vdb{}\n", frames.size(), module,
               out.string(), drops, voxels, double(bytes) / 1e6,
               mesh ? fmt::format(", {} mesh triangles", triangles) : std::string());
    fmt::print("CPU seconds ({} thread{}): level set + velocity {:.2f}, .vdb files {:.2f}{}; reading the PLYs {:.2f}\n",
               threads, threads == 1 ? "" : "s", build, write, mesh ? fmt::format(", mesh {:.2f}", meshing) : "",
               read);
    return 0;
} catch (const std::exception& e) {
    std::cerr << "surface_shot: " << e.what() << "\n";
    return 2;
}
