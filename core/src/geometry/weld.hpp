// Welding: merge vertices that lie within a tolerance of each other, so
// triangles that share a corner share its index (needed for adjacency).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fountain::geometry {

struct WeldResult {
    std::vector<double> vertices;  // 3 per welded vertex, in order of first use
    std::vector<uint32_t> remap;   // input vertex -> welded vertex
};

// Hash grid with cells of twice `tolerance`. Vertices are taken in input
// order; each one merges into the lowest-numbered earlier representative
// within `tolerance` (Euclidean) or becomes a new representative, keeping
// its own position. So the result depends only on the input, and chains
// (a~b, b~c, a!~c) never drag a vertex further than `tolerance`.
// Throws GeometryError (message starts with `label`) for a non-finite
// coordinate, a tolerance that is not positive and finite, or coordinates
// too large to quantise at that tolerance.
WeldResult weld_vertices(const std::string& label, const std::vector<double>& vertices, double tolerance);

}  // namespace fountain::geometry
