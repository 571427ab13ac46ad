// Binary little-endian PLY writers (Blender, Houdini, MeshLab read them).
#pragma once

#include "output/snapshot.hpp"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace fountain::output {

// One vertex per particle: float x y z, float vx vy vz, float mass, and the
// id as `uint id` (or `double id`, exact to 2^53, when an id does not fit in
// 32 bits: PLY has no 64-bit integer type). No faces.
void write_particles_ply(const std::filesystem::path& path, const ParticleSet& set);

// A triangle mesh: float x y z per vertex (plus float nx ny nz when `normals`
// is not empty), faces as `list uchar uint vertex_indices`.
void write_mesh_ply(const std::filesystem::path& path, const std::vector<float>& points,
                    const std::vector<uint32_t>& triangles, const std::vector<float>& normals = {});

}  // namespace fountain::output
