#include "output/ply_writer.hpp"

#include "output/safe_file.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>

namespace fountain::output {
namespace {

static_assert(std::endian::native == std::endian::little, "PLY writers assume a little-endian host");

// Packs fixed-size records into a buffer written in large blocks.
class Packer {
public:
    explicit Packer(SafeFile& file) : file_(file) { buf_.reserve(kBlock + 64); }
    template <class T>
    void put(T v) {
        const size_t n = buf_.size();
        buf_.resize(n + sizeof(T));
        std::memcpy(buf_.data() + n, &v, sizeof(T));
    }
    void maybe_flush() {
        if (buf_.size() >= kBlock) flush();
    }
    void flush() {
        file_.write(buf_.data(), buf_.size());
        buf_.clear();
    }

private:
    static constexpr size_t kBlock = 1 << 20;
    SafeFile& file_;
    std::vector<char> buf_;
};

}  // namespace

void write_particles_ply(const std::filesystem::path& path, const ParticleSet& set) {
    if (set.count > 0 && (!set.position || !set.velocity || !set.mass || !set.id))
        throw OutputError(path.string() + ": particle set '" + set.module + "' lacks position, velocity, mass or id");
    uint64_t max_id = 0;
    for (size_t i = 0; i < set.count; ++i) max_id = std::max(max_id, set.id[i]);
    const bool wide_id = max_id > 0xffffffffull;

    SafeFile file(path);
    file.write("ply\nformat binary_little_endian 1.0\ncomment Fountain particles of module " + set.module +
               " (type " + set.type + "), SI units\nelement vertex " + std::to_string(set.count) +
               "\nproperty float x\nproperty float y\nproperty float z\n"
               "property float vx\nproperty float vy\nproperty float vz\n"
               "property float mass\n" +
               (wide_id ? "property double id\n" : "property uint id\n") + "end_header\n");
    Packer out(file);
    for (size_t i = 0; i < set.count; ++i) {
        for (int k = 0; k < 3; ++k) out.put(float(set.position[3 * i + k]));
        for (int k = 0; k < 3; ++k) out.put(float(set.velocity[3 * i + k]));
        out.put(float(set.mass[i]));
        if (wide_id)
            out.put(double(set.id[i]));
        else
            out.put(uint32_t(set.id[i]));
        out.maybe_flush();
    }
    out.flush();
    file.commit();
}

void write_mesh_ply(const std::filesystem::path& path, const std::vector<float>& points,
                    const std::vector<uint32_t>& triangles, const std::vector<float>& normals,
                    const std::vector<VertexAttribute>& extra, const std::vector<std::string>& comments) {
    const size_t nv = points.size() / 3, nt = triangles.size() / 3;
    if (points.size() % 3 || triangles.size() % 3 || (!normals.empty() && normals.size() != points.size()))
        throw OutputError(path.string() + ": mesh arrays have inconsistent sizes");
    std::string extra_header;
    for (const VertexAttribute& a : extra) {
        if (!a.values || a.names.empty() || a.values->size() != nv * a.names.size())
            throw OutputError(path.string() + ": vertex attribute arrays have inconsistent sizes");
        for (const std::string& n : a.names) extra_header += "property float " + n + "\n";
    }
    std::string comment_lines;
    for (const std::string& c : comments) comment_lines += "comment " + c + "\n";
    for (uint32_t v : triangles)
        if (v >= nv) throw OutputError(path.string() + ": triangle refers to vertex " + std::to_string(v) +
                                       " of " + std::to_string(nv));
    const bool with_normals = !normals.empty();
    SafeFile file(path);
    file.write("ply\nformat binary_little_endian 1.0\ncomment Fountain mesh, metres\n" + comment_lines +
               "element vertex " + std::to_string(nv) + "\nproperty float x\nproperty float y\nproperty float z\n" +
               (with_normals ? "property float nx\nproperty float ny\nproperty float nz\n" : "") + extra_header +
               "element face " + std::to_string(nt) + "\nproperty list uchar uint vertex_indices\nend_header\n");
    Packer out(file);
    for (size_t i = 0; i < nv; ++i) {
        for (int k = 0; k < 3; ++k) out.put(points[3 * i + k]);
        if (with_normals)
            for (int k = 0; k < 3; ++k) out.put(normals[3 * i + k]);
        for (const VertexAttribute& a : extra) {
            const size_t n = a.names.size();
            for (size_t k = 0; k < n; ++k) out.put((*a.values)[n * i + k]);
        }
        out.maybe_flush();
    }
    for (size_t t = 0; t < nt; ++t) {
        out.put(uint8_t(3));
        for (int k = 0; k < 3; ++k) out.put(triangles[3 * t + k]);
        out.maybe_flush();
    }
    out.flush();
    file.commit();
}

}  // namespace fountain::output
