// Edge adjacency of a welded triangle list: for edge e of triangle t (0 = AB,
// 1 = BC, 2 = CA) the triangle across it and that edge's index there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fountain::geometry {

struct Adjacency {
    std::vector<uint32_t> neighbors;      // 3 per triangle, FTN_NONE if open or non-manifold
    std::vector<uint8_t> neighbor_edges;  // 3 per triangle, 0 where neighbors is FTN_NONE
    size_t open_edges = 0;                // undirected edges used by one triangle
    size_t nonmanifold_edges = 0;         // undirected edges used by three or more
    size_t inconsistent_edges = 0;        // paired edges both triangles run in the same direction
};

// Edges are matched by their two vertex indices, so the triangles must be
// welded first. Deterministic: sorting, no hash-order dependence.
Adjacency build_adjacency(const std::vector<uint32_t>& triangles);

}  // namespace fountain::geometry
