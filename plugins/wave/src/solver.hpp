// The implicit Kass & Miller (1990) heightfield step: linearised shallow
// water, one tridiagonal system per grid line, rows then columns, written
// in flux form (docs/wave.md, "The step").
//
//   flow across face i+1/2 (m^2/s):  Q' = k Q - g dt (d_i + d_{i+1}) / 2 (h'_{i+1} - h'_i) / dx
//   surface:                          h' = h - dt/dx (Q'_{i+1/2} - Q'_{i-1/2})
//   k = exp(-rate dt)                 (damping_rate, 1/s)
//
// Eliminating Q' gives Kass & Miller's tridiagonal system per line,
//   -e_{i-1/2} h'_{i-1} + (1 + e_{i-1/2} + e_{i+1/2}) h'_i - e_{i+1/2} h'_{i+1} = r_i,
//   e_{i+1/2} = g dt^2 (d_i + d_{i+1}) / (2 dx^2),   d = max(h - b, 0),
//   r_i = h_i - k dt/dx (Q_{i+1/2} - Q_{i-1/2}) (both directions' old flows),
// whose matrix has unit column sums: sum(h) is kept exactly (up to rounding,
// ~1e-16 of the pool per step). The flows are the state's momentum (they
// replace Kass & Miller's h(n-2)); with Q = 0 and k = 1 - tau the step is
// theirs. Rows first (x flows, right-hand side from both old flows), then
// columns (y flows, right-hand side the row result). The sweeps solve for
// the surface's departure from the still level (the same matrix, as its
// rows sum to 1), so rounding scales with the waves, not with the height:
// still water stays exactly still.
//
// Walls and wet/dry: e = 0 across a face with a masked-out node, so no flow
// crosses it, and across a face whose upstream node (the higher surface at
// n-1) is dry. A node whose outflows would take more than it holds keeps
// them scaled to what it holds (`limit_outflow`): each flow moves the same
// volume out of one node and into the other, so depth stays >= 0 and volume
// is conserved without any correction.
//
// Sources and sinks (absorbed particles, drain, splashes) change the depth
// only; the flows (momentum) stay.
#pragma once

#include "grid.hpp"

#include <fountain/huge_pages.hpp>

#include <tbb/enumerable_thread_specific.h>

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

#include <algorithm>
#include <cstdint>
#include <vector>

namespace fountain::wave {

// Subnormal numbers flushed to zero while in scope (x86 MXCSR FTZ and DAZ;
// elsewhere nothing). The sweeps solve for the departure from the still
// level, which far from a disturbance decays through the subnormal range,
// where x86 arithmetic is ~100 times slower. Every sweep task sets it
// itself, so the bits do not depend on which thread runs what.
struct FlushSubnormals {
#if defined(__SSE2__)
    unsigned saved = _mm_getcsr();
    FlushSubnormals() { _mm_setcsr(saved | 0x8040u); }
    ~FlushSubnormals() { _mm_setcsr(saved); }
#else
    FlushSubnormals() = default;
#endif
    FlushSubnormals(const FlushSubnormals&) = delete;
    FlushSubnormals& operator=(const FlushSubnormals&) = delete;
};

class Solver {
public:
    // ground: nx * ny; mask: 1 where water may be. Nodes outside the mask
    // keep h = ground. The surface starts at rest at max(level, ground).
    // Heights (ground, level, surface) are z in metres here; inside, and in
    // what height(), height_prev() and ground() point to, they are stored
    // above datum(), the still level's whole metres: a double's rounding
    // is then that of the water's own few metres, not of its elevation, so
    // a pool at z = 1000 m keeps its volume as well as one at z = 0 (and
    // for |level| < 1 m the datum is 0: the stored numbers are the z's).
    Solver(const Grid& grid, std::vector<double> ground, std::vector<uint8_t> mask, double gravity, double level);
    Solver(const Solver&) = delete;  // row_ground_ points into the solver's own arrays
    Solver& operator=(const Solver&) = delete;

    const Grid& grid() const { return grid_; }
    double datum() const { return z0_; }
    double above_datum(double z) const { return z - z0_; }  // a z as the stored heights are
    const double* height() const { return h_.data(); }  // above datum()
    const double* height_prev() const { return hp_.data(); }  // surface before the last step, above datum()
    // Flow across the face to node c + 1 (x) and c + nx (y), m^2/s (depth
    // times velocity); 0 across walls and the grid's edge. Stored as float:
    // the flows are momentum, and volume moves through the surface's solve
    // (double), so their rounding changes no volume.
    const float* flow_x() const { return qx_.data() + grid_.nx; }
    const float* flow_y() const { return qy_.data() + grid_.nx; }
    const double* ground() const { return b_.data(); }  // above datum()
    const uint8_t* mask() const { return m_.data(); }
    double depth(size_t c) const { return m_[c] ? std::max(h_[c] - b_[c], 0.0) : 0.0; }

    // Set the surface at rest (both time levels) from z's; outside the mask
    // h = ground. The caller has checked h - datum() >= ground() inside the mask.
    void set_surface(const double* h);

    // One step of dt; the flows decay as exp(-rate t) (rate in 1/s).
    void step(double dt, double rate);

    // Water volume now, sum of (h - b) dx dy over the mask (m^3).
    double volume() const;
    // Mechanical energy (J) for density rho: potential rho g (h^2 - b^2)/2
    // per area (height from z = 0) plus kinetic rho Q^2 / (2 d) per face,
    // d the mean depth of the face's two nodes.
    double energy(double rho) const;
    // The same with the potential energy taken about the mean surface of the
    // wet nodes: the waves' energy alone.
    double wave_energy(double rho) const;

    // Add dh of depth at node c to both time levels (a source if > 0).
    void add_depth(size_t c, double dh) {
        h_[c] += dh;
        hp_[c] += dh;
    }
    // Add flow (m^2/s) across the face from c to c + 1 (x) or c + nx (y).
    void add_flow_x(size_t c, double q) { qx_[grid_.nx + c] = static_cast<float>(qx_[grid_.nx + c] + q); }
    void add_flow_y(size_t c, double q) { qy_[grid_.nx + c] = static_cast<float>(qy_[grid_.nx + c] + q); }
    void set_flow_x(size_t c, double q) { qx_[grid_.nx + c] = static_cast<float>(q); }
    void set_flow_y(size_t c, double q) { qy_[grid_.nx + c] = static_cast<float>(q); }

    // Nodes whose outflow was limited to what they held, so far (diagnostics).
    uint64_t limited() const { return limited_; }

    // The state exactly as saved (restarts: the heights above datum(); the
    // flows saved as doubles hold floats, so they come back exactly).
    void restore(const double* h, const double* hp, const double* qx, const double* qy, uint64_t limited) {
        std::copy(h, h + h_.size(), h_.begin());
        std::copy(hp, hp + hp_.size(), hp_.begin());
        for (size_t c = 0; c < h_.size(); ++c)
            qx_[grid_.nx + c] = static_cast<float>(qx[c]), qy_[grid_.nx + c] = static_cast<float>(qy[c]);
        limited_ = limited;
    }

private:
    void sweep_rows(double dt, double keep);
    void sweep_columns(double dt, double keep);
    void limit_outflow(double dt);

    Grid grid_;
    double g_, z0_, ref_;  // gravity; the heights' datum; the still level the sweeps solve about (above z0_)
    sdk::HugeVector<double> h_, hp_, b_;  // current, previous (then scratch of the sweeps), ground
    // The ground as the sweeps read it: the least float >= b, so their
    // depth max(h - bf, 0) is never more than the water there is, and
    // h < bf catches every node below b (limit_outflow then checks b);
    // NaN outside the mask, so the sweeps need not read the mask.
    sdk::HugeVector<float> bf_;
    // The row of bf_ the sweeps read for each row: its own, or for a row
    // that is all one floor inside the mask a shared row of that value in
    // flat_ (a few rows' worth, in the cache).
    std::vector<float> flat_;
    std::vector<const float*> row_ground_;
    // That shared row's value as a double for each row that reads one, NaN
    // for the others: the sweeps' lifts of such a row, h - bf, then need no
    // conversion of bf a node (the same numbers).
    std::vector<double> row_flat_;
    // Flows, one row of zeros in front (face c at [nx + c]) so that the
    // faces before row 0 and before node 0 read as 0.
    sdk::HugeVector<float> qx_, qy_;
    sdk::HugeVector<uint8_t> m_;
    sdk::HugeVector<double> cq_;      // the columns' Thomas q, one a node (scratch of the step)
    std::vector<double> column_state_;  // the columns' recurrence between row groups: 5 nx
    std::vector<uint8_t> negative_;   // per column block: a node went below ground
    tbb::enumerable_thread_specific<std::vector<double>> scratch_;
    uint64_t limited_ = 0;
};

}  // namespace fountain::wave
