// The pool's water surface as a triangle mesh, from a heightfield: one
// vertex per grid node inside the mask (z = water height), two triangles
// per cell whose four corner nodes are all inside the mask, counter-
// clockwise seen from +z. Shared by the PLY writer and the preview.
#pragma once

#include <fountain/plugin.h>

#include <cstdint>
#include <string>
#include <vector>

namespace fountain::output {

struct PoolSurface {
    std::vector<float> points;      // 3 per vertex
    std::vector<float> normals;     // 3 per vertex, unit, from height differences
    std::vector<uint32_t> triangles;  // 3 per triangle
};

// A null mask means every node holds water. OutputError (naming `module`)
// for a grid without heights, with zero size or non-positive spacing, or
// with a non-finite height inside the mask.
PoolSurface build_pool_surface(const ftn_heightfield& grid, const std::string& module);

// The same surface on the grid itself, for drawing it per pixel: every
// node's unit normal (3 floats per node, row by row; the mesh's vertex
// normals, (0, 0, 1) outside the mask) and every cell's 1 when it is one of
// the mesh's (its four corners inside the mask), else 0. The same errors.
struct PoolGrid {
    std::vector<float> normals;  // nx * ny * 3
    std::vector<uint8_t> cells;  // (nx - 1) * (ny - 1)
};
PoolGrid build_pool_grid(const ftn_heightfield& grid, const std::string& module);

}  // namespace fountain::output
