#include "geometry/weld.hpp"

#include "geometry/mesh.hpp"

#include <array>
#include <cmath>
#include <unordered_map>

namespace fountain::geometry {
namespace {

using Cell = std::array<int64_t, 3>;

struct CellHash {
    size_t operator()(const Cell& c) const {
        // Large odd multipliers (as in Teschner et al. '03 spatial hashing).
        const uint64_t h = static_cast<uint64_t>(c[0]) * 73856093u ^ static_cast<uint64_t>(c[1]) * 19349663u ^
                           static_cast<uint64_t>(c[2]) * 83492791u;
        return static_cast<size_t>(h);
    }
};

// Cells hold their representatives as a linked list through `next`.
constexpr uint32_t kEnd = 0xFFFFFFFFu;

}  // namespace

WeldResult weld_vertices(const std::string& label, const std::vector<double>& vertices, double tolerance) {
    if (!(tolerance > 0.0) || !std::isfinite(tolerance))
        throw GeometryError(label + ": weld tolerance must be positive and finite, got " + std::to_string(tolerance));
    if (vertices.size() % 3 != 0)
        throw GeometryError(label + ": vertex array length " + std::to_string(vertices.size()) +
                            " is not a multiple of 3");
    const size_t n = vertices.size() / 3;
    if (n >= kEnd) throw GeometryError(label + ": too many vertices (" + std::to_string(n) + ")");

    // Cells twice the tolerance wide: everything within `tolerance` of a
    // point lies in its own cell or the nearer neighbour along each axis,
    // so 8 cells are searched. Quantised coordinates must fit in int64.
    constexpr double kMaxCell = 4.0e18;
    const double inv = 0.5 / tolerance;
    WeldResult out;
    out.remap.resize(n);
    out.vertices.reserve(vertices.size());
    std::unordered_map<Cell, uint32_t, CellHash> head;
    head.reserve(n);
    std::vector<uint32_t> next;
    next.reserve(n);
    const double tol2 = tolerance * tolerance;

    for (size_t i = 0; i < n; ++i) {
        const double* p = &vertices[3 * i];
        Cell cell, side;
        for (int k = 0; k < 3; ++k) {
            if (!std::isfinite(p[k]))
                throw GeometryError(label + ": vertex " + std::to_string(i) + " has a non-finite coordinate");
            const double q = std::floor(p[k] * inv);
            if (std::abs(q) > kMaxCell)
                throw GeometryError(label + ": vertex " + std::to_string(i) +
                                    " is too far from the origin to weld at tolerance " + std::to_string(tolerance));
            cell[k] = static_cast<int64_t>(q);
            side[k] = p[k] * inv - q < 0.5 ? -1 : 1;
        }
        uint32_t best = kEnd;
        for (int64_t dx = 0; dx < 2; ++dx)
            for (int64_t dy = 0; dy < 2; ++dy)
                for (int64_t dz = 0; dz < 2; ++dz) {
                    const auto it =
                        head.find(Cell{cell[0] + dx * side[0], cell[1] + dy * side[1], cell[2] + dz * side[2]});
                    if (it == head.end()) continue;
                    for (uint32_t r = it->second; r != kEnd; r = next[r]) {
                        if (r >= best) continue;
                        const double* q = &out.vertices[3 * r];
                        const double d0 = p[0] - q[0], d1 = p[1] - q[1], d2 = p[2] - q[2];
                        if (d0 * d0 + d1 * d1 + d2 * d2 <= tol2) best = r;
                    }
                }
        if (best == kEnd) {
            best = static_cast<uint32_t>(next.size());
            out.vertices.insert(out.vertices.end(), p, p + 3);
            auto [it, inserted] = head.try_emplace(cell, best);
            next.push_back(inserted ? kEnd : it->second);
            it->second = best;
        }
        out.remap[i] = best;
    }
    return out;
}

}  // namespace fountain::geometry
