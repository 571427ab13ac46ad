#include "footprint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fountain::wave {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Tri {
    double ax, ay, az, bx, by, bz, cx, cy, cz;
    double det;  // twice the signed x-y area; 0 for a vertical triangle
};

Tri triangle(const ftn_mesh& m, uint32_t t) {
    const double* a = m.vertices + 3 * m.triangles[3 * t];
    const double* b = m.vertices + 3 * m.triangles[3 * t + 1];
    const double* c = m.vertices + 3 * m.triangles[3 * t + 2];
    Tri r{a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2], 0};
    r.det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
    return r;
}

// z where the vertical line through (x, y) meets the triangle, or NaN.
// Vertical triangles (det = 0) are never hit by a vertical ray.
double hit(const Tri& t, double x, double y) {
    if (t.det == 0) return kNaN;
    double u = ((x - t.ax) * (t.cy - t.ay) - (t.cx - t.ax) * (y - t.ay)) / t.det;
    double v = ((t.bx - t.ax) * (y - t.ay) - (x - t.ax) * (t.by - t.ay)) / t.det;
    constexpr double eps = 1e-12;  // inclusive on edges, see header
    if (u < -eps || v < -eps || u + v > 1 + eps) return kNaN;
    return t.az + u * (t.bz - t.az) + v * (t.cz - t.az);
}

double keep_top(double current, double z) { return std::isnan(current) || z > current ? z : current; }

}  // namespace

std::vector<double> top_heights(const Grid& grid, const ftn_mesh& mesh) {
    std::vector<double> top(grid.cells(), kNaN);
    for (uint32_t t = 0; t < mesh.triangle_count; ++t) {
        Tri tri = triangle(mesh, t);
        if (tri.det == 0) continue;
        double lo_x = std::min({tri.ax, tri.bx, tri.cx}), hi_x = std::max({tri.ax, tri.bx, tri.cx});
        double lo_y = std::min({tri.ay, tri.by, tri.cy}), hi_y = std::max({tri.ay, tri.by, tri.cy});
        // Node range under the bounding box, widened by one for the edge tolerance.
        auto first = [](double lo, double o, double d) { return std::floor((lo - o) / d) - 1; };
        auto last = [](double hi, double o, double d) { return std::ceil((hi - o) / d) + 1; };
        double i0 = std::max(0.0, first(lo_x, grid.ox, grid.dx));
        double i1 = std::min(static_cast<double>(grid.nx) - 1, last(hi_x, grid.ox, grid.dx));
        double j0 = std::max(0.0, first(lo_y, grid.oy, grid.dy));
        double j1 = std::min(static_cast<double>(grid.ny) - 1, last(hi_y, grid.oy, grid.dy));
        for (double fj = j0; fj <= j1; ++fj)
            for (double fi = i0; fi <= i1; ++fi) {
                size_t i = static_cast<size_t>(fi), j = static_cast<size_t>(fj);
                double z = hit(tri, grid.x(i), grid.y(j));
                if (!std::isnan(z)) top[grid.index(i, j)] = keep_top(top[grid.index(i, j)], z);
            }
    }
    return top;
}

double top_height_at(const ftn_mesh& mesh, double x, double y) {
    double top = kNaN;
    for (uint32_t t = 0; t < mesh.triangle_count; ++t) {
        double z = hit(triangle(mesh, t), x, y);
        if (!std::isnan(z)) top = keep_top(top, z);
    }
    return top;
}

}  // namespace fountain::wave
