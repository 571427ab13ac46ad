// A grid of cells over one collider mesh, marking the cells a triangle passes
// through (separating-axis test of triangle against cell, Akenine-Moller
// 2001, cells slightly inflated so rounding never drops one). It is the broad
// phase in front of the Bullet ray cast: a segment whose bounding box covers
// no marked cell cannot hit the mesh, so free flight, and flight close over a
// surface, cost a few comparisons instead of a BVH walk.
#pragma once

#include <fountain/plugin.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace fountain::spray {

class OccupancyGrid {
public:
    // Cubic cells: 1/512 of the longest extent, coarser if the grid would
    // exceed `max_total` cells (one bit each).
    explicit OccupancyGrid(const ftn_mesh& mesh, size_t max_total = size_t(1) << 21);

    // Whether the box [lo, hi] may touch a triangle (conservative).
    bool may_touch(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
        if ((hi.array() < lo_.array()).any() || (lo.array() > hi_.array()).any()) return false;
        const Eigen::Array3i a = cell_of(lo), b = cell_of(hi);
        for (int k = a.z(); k <= b.z(); ++k)
            for (int j = a.y(); j <= b.y(); ++j)
                for (int i = a.x(); i <= b.x(); ++i)
                    if (marked(index(i, j, k))) return true;
        return false;
    }

    const Eigen::Vector3d& lo() const { return lo_; }
    const Eigen::Vector3d& hi() const { return hi_; }
    Eigen::Array3i resolution() const { return n_; }
    double cell() const { return 1.0 / inv_cell_; }
    size_t marked_cells() const;

private:
    Eigen::Array3i cell_of(const Eigen::Vector3d& p) const {
        Eigen::Array3i c = ((p - lo_).array() * inv_cell_).floor().cast<int>();
        return c.max(0).min(n_ - 1);
    }
    size_t index(int i, int j, int k) const { return (size_t(k) * n_.y() + j) * n_.x() + i; }
    bool marked(size_t c) const { return (bits_[c >> 6] >> (c & 63)) & 1u; }
    void mark(size_t c) { bits_[c >> 6] |= uint64_t(1) << (c & 63); }

    Eigen::Vector3d lo_, hi_;  // the mesh's bounds, slightly inflated
    double inv_cell_ = 1.0;
    Eigen::Array3i n_{1, 1, 1};
    std::vector<uint64_t> bits_;  // one bit per cell: small enough to stay in cache
};

}  // namespace fountain::spray
