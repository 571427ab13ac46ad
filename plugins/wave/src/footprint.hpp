// Vertical ray casts of a scene mesh over the grid: for every node, the
// highest z where a vertical line through the node meets the mesh (the
// first hit of a ray cast from above), NaN where it misses. Exact
// ray-triangle tests, done per triangle over the nodes under its x-y
// bounding box, so the cost is the triangles' footprint, not nodes x
// triangles. Points on a shared edge count for both triangles (inclusive
// test), so axis-aligned meshes leave no holes.
#pragma once

#include "grid.hpp"

#include <fountain/plugin.h>

#include <vector>

namespace fountain::wave {

std::vector<double> top_heights(const Grid& grid, const ftn_mesh& mesh);

// The top height of a mesh at one point (NaN if the vertical line misses).
double top_height_at(const ftn_mesh& mesh, double x, double y);

}  // namespace fountain::wave
