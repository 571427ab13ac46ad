// Binary little-endian PLY writers (Blender, Houdini, MeshLab read them).
#pragma once

#include "output/snapshot.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fountain::output {

// One vertex per particle: float x y z, float vx vy vz, float mass, and the
// id as `uint id` (or `double id`, exact to 2^53, when an id does not fit in
// 32 bits: PLY has no 64-bit integer type). No faces.
void write_particles_ply(const std::filesystem::path& path, const ParticleSet& set);

// Extra float properties of each vertex: names.size() values per vertex.
struct VertexAttribute {
    std::vector<std::string> names;  // {"vx", "vy", "vz"}
    const std::vector<float>* values = nullptr;
};

// A triangle mesh: float x y z per vertex (plus float nx ny nz when `normals`
// is not empty, then the `extra` attributes in order), faces as
// `list uchar uint vertex_indices`. `comments` become header comment lines.
void write_mesh_ply(const std::filesystem::path& path, const std::vector<float>& points,
                    const std::vector<uint32_t>& triangles, const std::vector<float>& normals = {},
                    const std::vector<VertexAttribute>& extra = {}, const std::vector<std::string>& comments = {});

}  // namespace fountain::output
