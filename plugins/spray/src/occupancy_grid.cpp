#include "occupancy_grid.hpp"

#include <algorithm>
#include <cmath>

namespace fountain::spray {

namespace {
Eigen::Vector3d vertex(const ftn_mesh& m, uint32_t v) {
    return {m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2]};
}
}  // namespace

OccupancyGrid::OccupancyGrid(const ftn_mesh& mesh, int max_cells) {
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
    const double cell = (hi_ - lo_).maxCoeff() / max_cells;
    inv_cell_ = 1.0 / cell;
    for (int a = 0; a < 3; ++a) n_[a] = std::clamp(int(std::ceil((hi_[a] - lo_[a]) * inv_cell_)), 1, max_cells);
    cells_.assign(size_t(n_.x()) * n_.y() * n_.z(), 0);

    for (uint32_t t = 0; t < mesh.triangle_count; ++t) {
        Eigen::Vector3d a = vertex(mesh, mesh.triangles[3 * t]);
        Eigen::Vector3d tlo = a, thi = a;
        for (int e = 1; e < 3; ++e) {
            const Eigen::Vector3d p = vertex(mesh, mesh.triangles[3 * t + e]);
            tlo = tlo.cwiseMin(p);
            thi = thi.cwiseMax(p);
        }
        tlo.array() -= margin;
        thi.array() += margin;
        const Eigen::Array3i c0 = cell_of(tlo), c1 = cell_of(thi);
        for (int k = c0.z(); k <= c1.z(); ++k)
            for (int j = c0.y(); j <= c1.y(); ++j)
                for (int i = c0.x(); i <= c1.x(); ++i) cells_[index(i, j, k)] = 1;
    }
}

size_t OccupancyGrid::marked_cells() const { return size_t(std::count(cells_.begin(), cells_.end(), uint8_t(1))); }

}  // namespace fountain::spray
