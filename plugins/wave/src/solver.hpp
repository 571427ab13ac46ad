// The implicit Kass & Miller (1990) heightfield step: linearised shallow
// water, one tridiagonal system per grid line, rows then columns.
//
//   -e_{i-1/2} h_{i-1} + (1 + e_{i-1/2} + e_{i+1/2}) h_i - e_{i+1/2} h_{i+1}
//        = h_i(n-1) + (1 - tau) (h_i(n-1) - h_i(n-2))
//   e_{i+1/2} = g dt^2 (d_i + d_{i+1}) / (2 dx^2),   d = max(h - b, 0)
//
// The row sweep's solution is the column sweep's right-hand side. Every
// column of each matrix sums to 1, so sum(h) over the grid is conserved
// exactly in exact arithmetic (double storage keeps the rounding far
// below 1e-9 relative over 10^4 steps).
//
// Walls and wet/dry: e = 0 across a face with a masked-out node (no flux,
// waves reflect), and across a face whose upstream node (the higher
// surface at n-1) is dry, so water never flows out of a dry node. What
// the implicit step still overshoots below the ground (a thin layer
// draining fast) is refilled from the wet neighbours of that node, volume
// for volume (`fix_negative_depth`), so depth stays >= 0.
//
// Sources and sinks (absorbed particles, drain, splashes) change both time
// levels by the same amount: volume moves, the wave motion does not.
#pragma once

#include "grid.hpp"
#include "huge_pages.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace fountain::wave {

class Solver {
public:
    // ground: nx * ny; mask: 1 where water may be. Nodes outside the mask
    // keep h = ground. The surface starts at rest at max(level, ground).
    Solver(const Grid& grid, std::vector<double> ground, std::vector<uint8_t> mask, double gravity, double level);

    const Grid& grid() const { return grid_; }
    const double* height() const { return h_.data(); }
    const double* height_prev() const { return hp_.data(); }
    const double* ground() const { return b_.data(); }
    const uint8_t* mask() const { return m_.data(); }
    double depth(size_t c) const { return m_[c] ? std::max(h_[c] - b_[c], 0.0) : 0.0; }

    // Set the surface at rest (both time levels); outside the mask h = ground.
    // The caller has checked h >= ground inside the mask.
    void set_surface(const double* h);

    // One step of dt with per-step damping tau in [0, 1).
    void step(double dt, double tau);

    // Water volume now, sum of (h - b) dx dy over the mask (m^3).
    double volume() const;

    // Add dh of depth at node c to both time levels (a source if > 0).
    void add_depth(size_t c, double dh) {
        h_[c] += dh;
        hp_[c] += dh;
    }
    // Give node c a surface velocity: the next step moves it by ~dh more.
    void add_motion(size_t c, double dh) { hp_[c] -= dh; }

    // Nodes refilled by the negative-depth fix so far (diagnostics).
    uint64_t refilled() const { return refilled_; }

    // Both time levels exactly as saved (restarts).
    void restore(const double* h, const double* hp, uint64_t refilled) {
        std::copy(h, h + h_.size(), h_.begin());
        std::copy(hp, hp + hp_.size(), hp_.begin());
        refilled_ = refilled;
    }

private:
    void sweep_rows(double kx, double tau);
    void sweep_columns(double ky);
    void fix_negative_depth();

    Grid grid_;
    double g_;
    HugeVector<double> h_, hp_, b_;  // current, previous (then scratch of the sweeps), ground
    HugeVector<uint8_t> m_;
    std::vector<uint8_t> negative_;   // per column block: a node went below ground
    tbb::enumerable_thread_specific<std::vector<double>> scratch_;
    uint64_t refilled_ = 0;
};

}  // namespace fountain::wave
