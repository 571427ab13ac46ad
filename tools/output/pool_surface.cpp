#include "output/pool_surface.hpp"

#include "output/output_error.hpp"

#include <cmath>
#include <cstdint>

namespace fountain::output {

namespace {

void check_grid(const ftn_heightfield& g, const std::string& module) {
    if (!g.height || g.nx == 0 || g.ny == 0 || !(g.dx > 0) || !(g.dy > 0))
        throw OutputError("pool surface of module '" + module +
                          "': heightfield has no heights, zero size or non-positive spacing");
}

struct Nodes {
    const ftn_heightfield& g;
    size_t idx(uint32_t i, uint32_t j) const { return size_t(j) * g.nx + i; }
    bool wet(uint32_t i, uint32_t j) const { return !g.mask || g.mask[idx(i, j)] != 0; }
    // The height of a node inside the mask; OutputError if it is not finite.
    double height(uint32_t i, uint32_t j, const std::string& module) const {
        const double h = g.height[idx(i, j)];
        if (!std::isfinite(h))
            throw OutputError("pool surface of module '" + module + "': non-finite height at node (" +
                              std::to_string(i) + ", " + std::to_string(j) + ")");
        return h;
    }
    // Central differences inside the mask, one-sided at its border.
    void normal(uint32_t i, uint32_t j, float* out) const {
        auto h_at = [&](uint32_t a, uint32_t b) { return g.height[idx(a, b)]; };
        const uint32_t nx = g.nx, ny = g.ny;
        const uint32_t i0 = (i > 0 && wet(i - 1, j)) ? i - 1 : i, i1 = (i + 1 < nx && wet(i + 1, j)) ? i + 1 : i;
        const uint32_t j0 = (j > 0 && wet(i, j - 1)) ? j - 1 : j, j1 = (j + 1 < ny && wet(i, j + 1)) ? j + 1 : j;
        const double sx = i1 > i0 ? (h_at(i1, j) - h_at(i0, j)) / ((i1 - i0) * g.dx) : 0.0;
        const double sy = j1 > j0 ? (h_at(i, j1) - h_at(i, j0)) / ((j1 - j0) * g.dy) : 0.0;
        const double len = std::sqrt(sx * sx + sy * sy + 1.0);
        out[0] = float(-sx / len);
        out[1] = float(-sy / len);
        out[2] = float(1.0 / len);
    }
};

}  // namespace

PoolSurface build_pool_surface(const ftn_heightfield& g, const std::string& module) {
    check_grid(g, module);
    const Nodes n{g};
    const uint32_t nx = g.nx, ny = g.ny;
    PoolSurface s;
    std::vector<uint32_t> vertex_of(size_t(nx) * ny, UINT32_MAX);
    for (uint32_t j = 0; j < ny; ++j)
        for (uint32_t i = 0; i < nx; ++i) {
            if (!n.wet(i, j)) continue;
            const double h = n.height(i, j, module);
            vertex_of[n.idx(i, j)] = uint32_t(s.points.size() / 3);
            s.points.push_back(float(g.origin[0] + i * g.dx));
            s.points.push_back(float(g.origin[1] + j * g.dy));
            s.points.push_back(float(h));
            s.normals.resize(s.normals.size() + 3);
            n.normal(i, j, &s.normals[s.normals.size() - 3]);
        }
    for (uint32_t j = 0; j + 1 < ny; ++j)
        for (uint32_t i = 0; i + 1 < nx; ++i) {
            const uint32_t a = vertex_of[n.idx(i, j)], b = vertex_of[n.idx(i + 1, j)],
                           c = vertex_of[n.idx(i + 1, j + 1)], d = vertex_of[n.idx(i, j + 1)];
            if (a == UINT32_MAX || b == UINT32_MAX || c == UINT32_MAX || d == UINT32_MAX) continue;
            s.triangles.insert(s.triangles.end(), {a, b, c, a, c, d});
        }
    return s;
}

PoolGrid build_pool_grid(const ftn_heightfield& g, const std::string& module) {
    check_grid(g, module);
    const Nodes n{g};
    const uint32_t nx = g.nx, ny = g.ny;
    PoolGrid p;
    p.normals.assign(size_t(nx) * ny * 3, 0.f);
    for (uint32_t j = 0; j < ny; ++j)
        for (uint32_t i = 0; i < nx; ++i) {
            float* out = &p.normals[3 * n.idx(i, j)];
            if (!n.wet(i, j)) {
                out[2] = 1.f;
                continue;
            }
            n.height(i, j, module);
            n.normal(i, j, out);
        }
    if (nx > 1 && ny > 1) {
        p.cells.resize(size_t(nx - 1) * (ny - 1));
        for (uint32_t j = 0; j + 1 < ny; ++j)
            for (uint32_t i = 0; i + 1 < nx; ++i)
                p.cells[size_t(j) * (nx - 1) + i] = n.wet(i, j) && n.wet(i + 1, j) && n.wet(i + 1, j + 1) && n.wet(i, j + 1);
    }
    return p;
}

}  // namespace fountain::output
