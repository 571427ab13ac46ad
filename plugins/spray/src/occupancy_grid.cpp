#include "occupancy_grid.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace fountain::spray {

namespace {

using V3 = Eigen::Vector3d;

V3 vertex(const ftn_mesh& m, uint32_t v) { return {m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2]}; }

// Separating-axis test: does triangle (a, b, c), given relative to a box's
// centre, overlap the box of half-size h? Axes: the box's three, the
// triangle's normal and the nine edge-axis cross products.
bool triangle_overlaps_box(const V3& a, const V3& b, const V3& c, const V3& h) {
    const V3 e[3] = {b - a, c - b, a - c};
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) {
            V3 axis = V3::Zero();
            axis[(k + 1) % 3] = -e[i][(k + 2) % 3];  // unit_k x e_i
            axis[(k + 2) % 3] = e[i][(k + 1) % 3];
            const double pa = axis.dot(a), pb = axis.dot(b), pc = axis.dot(c);
            const double r = h.dot(axis.cwiseAbs());
            if (std::min({pa, pb, pc}) > r || std::max({pa, pb, pc}) < -r) return false;
        }
    const V3 n = e[0].cross(e[1]);
    return std::abs(n.dot(a)) <= h.dot(n.cwiseAbs());  // the box axes were checked by the caller's AABB walk
}

}  // namespace

OccupancyGrid::OccupancyGrid(const ftn_mesh& mesh, size_t max_total) {
    lo_ = Eigen::Vector3d::Constant(INFINITY);
    hi_ = Eigen::Vector3d::Constant(-INFINITY);
    for (uint32_t v = 0; v < mesh.vertex_count; ++v) {
        lo_ = lo_.cwiseMin(vertex(mesh, v));
        hi_ = hi_.cwiseMax(vertex(mesh, v));
    }
    const double extent = (hi_ - lo_).maxCoeff();
    // Inflate so that points on the surface are never lost to rounding.
    const double margin = 1e-6 * extent + 1e-9;
    lo_.array() -= margin;
    hi_.array() += margin;
    const Eigen::Vector3d size = hi_ - lo_;
    double cell = size.maxCoeff() / 512.0;
    while ((size / cell).array().ceil().prod() > double(max_total)) cell *= 1.25;
    inv_cell_ = 1.0 / cell;
    for (int a = 0; a < 3; ++a) n_[a] = std::max(int(std::ceil(size[a] * inv_cell_)), 1);
    const size_t total = size_t(n_.x()) * n_.y() * n_.z();
    bits_.assign((total + 63) / 64, 0);
    // Inflated half-size of a cell for the overlap test.
    const V3 half = V3::Constant(0.5 * cell + margin);

    for (uint32_t t = 0; t < mesh.triangle_count; ++t) {
        const V3 a = vertex(mesh, mesh.triangles[3 * t]), b = vertex(mesh, mesh.triangles[3 * t + 1]),
                 c = vertex(mesh, mesh.triangles[3 * t + 2]);
        const V3 tlo = a.cwiseMin(b).cwiseMin(c).array() - margin, thi = a.cwiseMax(b).cwiseMax(c).array() + margin;
        const Eigen::Array3i c0 = cell_of(tlo), c1 = cell_of(thi);
        for (int k = c0.z(); k <= c1.z(); ++k)
            for (int j = c0.y(); j <= c1.y(); ++j)
                for (int i = c0.x(); i <= c1.x(); ++i) {
                    const size_t id = index(i, j, k);
                    if (marked(id)) continue;
                    const V3 centre = lo_ + (Eigen::Array3d(i, j, k) + 0.5).matrix() * cell;
                    if (triangle_overlaps_box(a - centre, b - centre, c - centre, half)) mark(id);
                }
    }
}

size_t OccupancyGrid::marked_cells() const {
    size_t n = 0;
    for (uint64_t w : bits_) n += size_t(__builtin_popcountll(w));
    return n;
}

}  // namespace fountain::spray
