// The heightfield's regular grid: nx * ny nodes in x-y, node (i, j) at
// origin + (i dx, j dy), row-major (index j * nx + i). Node (i, j) stands for
// the cell [x_i - dx/2, x_i + dx/2) x [y_j - dy/2, y_j + dy/2), so the area
// of water a node holds is dx * dy.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace fountain::wave {

struct Grid {
    size_t nx = 0, ny = 0;
    double ox = 0, oy = 0;  // position of node (0, 0)
    double dx = 0, dy = 0;

    size_t cells() const { return nx * ny; }
    double cell_area() const { return dx * dy; }
    size_t index(size_t i, size_t j) const { return j * nx + i; }
    double x(size_t i) const { return ox + static_cast<double>(i) * dx; }
    double y(size_t j) const { return oy + static_cast<double>(j) * dy; }

    // The node whose cell contains (x, y), or nothing outside the grid.
    std::optional<size_t> cell_at(double px, double py) const {
        double fi = std::floor((px - ox) / dx + 0.5), fj = std::floor((py - oy) / dy + 0.5);
        if (!(fi >= 0 && fj >= 0 && fi < static_cast<double>(nx) && fj < static_cast<double>(ny)))
            return std::nullopt;
        return index(static_cast<size_t>(fi), static_cast<size_t>(fj));
    }
};

// Bytes per node the solver holds: h, h_prev, ground and the columns' q
// (double), the ground as the sweeps read it and the x and y flows (float),
// the mask (uint8); the per-thread scratch is small by comparison.
inline constexpr size_t kBytesPerCell = 4 * sizeof(double) + 3 * sizeof(float) + sizeof(uint8_t);

}  // namespace fountain::wave
