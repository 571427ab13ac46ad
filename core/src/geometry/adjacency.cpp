#include "geometry/adjacency.hpp"

#include <fountain/plugin.h>

#include <algorithm>
#include <utility>

namespace fountain::geometry {
namespace {

// One directed edge slot 3t+e, keyed by its undirected vertex pair.
struct EdgeSlot {
    uint64_t key;   // (min vertex << 32) | max vertex
    uint32_t slot;  // 3 * triangle + edge
};

}  // namespace

Adjacency build_adjacency(const std::vector<uint32_t>& triangles) {
    const size_t slots = triangles.size() - triangles.size() % 3;
    Adjacency adj;
    adj.neighbors.assign(slots, FTN_NONE);
    adj.neighbor_edges.assign(slots, 0);

    std::vector<EdgeSlot> edges(slots);
    for (size_t s = 0; s < slots; ++s) {
        const size_t t = s / 3, e = s % 3;
        const uint32_t a = triangles[3 * t + e], b = triangles[3 * t + (e + 1) % 3];
        const uint64_t lo = std::min(a, b), hi = std::max(a, b);
        edges[s] = {lo << 32 | hi, static_cast<uint32_t>(s)};
    }
    // Ties broken by slot, so the groups come out in a fixed order.
    std::sort(edges.begin(), edges.end(), [](const EdgeSlot& x, const EdgeSlot& y) {
        return x.key != y.key ? x.key < y.key : x.slot < y.slot;
    });

    for (size_t i = 0; i < edges.size();) {
        size_t j = i + 1;
        while (j < edges.size() && edges[j].key == edges[i].key) ++j;
        const size_t users = j - i;
        if (users == 1) {
            ++adj.open_edges;
        } else if (users == 2) {
            const uint32_t s0 = edges[i].slot, s1 = edges[i + 1].slot;
            adj.neighbors[s0] = s1 / 3;
            adj.neighbor_edges[s0] = static_cast<uint8_t>(s1 % 3);
            adj.neighbors[s1] = s0 / 3;
            adj.neighbor_edges[s1] = static_cast<uint8_t>(s0 % 3);
            // Consistent winding runs a shared edge in opposite directions.
            if (triangles[s0] == triangles[s1]) ++adj.inconsistent_edges;
        } else {
            ++adj.nonmanifold_edges;  // all its slots stay FTN_NONE
        }
        i = j;
    }
    return adj;
}

}  // namespace fountain::geometry
