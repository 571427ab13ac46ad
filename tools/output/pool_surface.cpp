#include "output/pool_surface.hpp"

#include "output/output_error.hpp"

#include <cmath>
#include <cstdint>

namespace fountain::output {

PoolSurface build_pool_surface(const ftn_heightfield& g, const std::string& module) {
    if (!g.height || g.nx == 0 || g.ny == 0 || !(g.dx > 0) || !(g.dy > 0))
        throw OutputError("pool surface of module '" + module +
                          "': heightfield has no heights, zero size or non-positive spacing");
    const uint32_t nx = g.nx, ny = g.ny;
    auto idx = [nx](uint32_t i, uint32_t j) { return size_t(j) * nx + i; };
    auto wet = [&](uint32_t i, uint32_t j) { return !g.mask || g.mask[idx(i, j)] != 0; };

    PoolSurface s;
    std::vector<uint32_t> vertex_of(size_t(nx) * ny, UINT32_MAX);
    for (uint32_t j = 0; j < ny; ++j)
        for (uint32_t i = 0; i < nx; ++i) {
            if (!wet(i, j)) continue;
            const double h = g.height[idx(i, j)];
            if (!std::isfinite(h))
                throw OutputError("pool surface of module '" + module + "': non-finite height at node (" +
                                  std::to_string(i) + ", " + std::to_string(j) + ")");
            vertex_of[idx(i, j)] = uint32_t(s.points.size() / 3);
            s.points.push_back(float(g.origin[0] + i * g.dx));
            s.points.push_back(float(g.origin[1] + j * g.dy));
            s.points.push_back(float(h));
            // Central differences inside the mask, one-sided at its border.
            auto h_at = [&](uint32_t a, uint32_t b) { return g.height[idx(a, b)]; };
            const uint32_t i0 = (i > 0 && wet(i - 1, j)) ? i - 1 : i, i1 = (i + 1 < nx && wet(i + 1, j)) ? i + 1 : i;
            const uint32_t j0 = (j > 0 && wet(i, j - 1)) ? j - 1 : j, j1 = (j + 1 < ny && wet(i, j + 1)) ? j + 1 : j;
            const double sx = i1 > i0 ? (h_at(i1, j) - h_at(i0, j)) / ((i1 - i0) * g.dx) : 0.0;
            const double sy = j1 > j0 ? (h_at(i, j1) - h_at(i, j0)) / ((j1 - j0) * g.dy) : 0.0;
            const double len = std::sqrt(sx * sx + sy * sy + 1.0);
            s.normals.push_back(float(-sx / len));
            s.normals.push_back(float(-sy / len));
            s.normals.push_back(float(1.0 / len));
        }
    for (uint32_t j = 0; j + 1 < ny; ++j)
        for (uint32_t i = 0; i + 1 < nx; ++i) {
            const uint32_t a = vertex_of[idx(i, j)], b = vertex_of[idx(i + 1, j)], c = vertex_of[idx(i + 1, j + 1)],
                           d = vertex_of[idx(i, j + 1)];
            if (a == UINT32_MAX || b == UINT32_MAX || c == UINT32_MAX || d == UINT32_MAX) continue;
            s.triangles.insert(s.triangles.end(), {a, b, c, a, c, d});
        }
    return s;
}

}  // namespace fountain::output
