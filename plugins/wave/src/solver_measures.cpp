// What the solver's state holds: the volume of water (compensated sums, in
// a fixed order) and the mechanical energy of the surface and the flows.
#include "solver.hpp"

#include <fountain/running_sum.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <vector>

namespace fountain::wave {

// Compensated (Neumaier) sums per row and over the rows, in a fixed order:
// the ledger takes held = rho * volume relative to the start, and a pool
// holds thousands of times what has been emitted in the first steps, so the
// sum must be good to about one rounding of the total.

double Solver::volume() const {
    const size_t nx = grid_.nx, ny = grid_.ny;
    std::vector<RunningSum> rows(ny);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, ny, 16), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t j = range.begin(); j != range.end(); ++j) {
            RunningSum s;
            for (size_t i = 0, c = j * nx; i < nx; ++i, ++c)
                if (m_[c]) s.add(h_[c] - b_[c]);
            rows[j] = s;
        }
    });
    RunningSum total;  // fixed order: independent of threads
    for (const RunningSum& r : rows) total.add(r.sum), total.add(r.carry);
    return total.value() * grid_.cell_area();
}

// Kinetic energy per area of the face flows: rho Q^2 / (2 d) over the face's
// mean depth (a face with no water carries none).
namespace {
double kinetic(const Grid& g, const double* h, const double* b, const uint8_t* m, const float* qx, const float* qy,
               double rho) {
    double ke = 0;
    auto d = [&](size_t c) { return m[c] ? std::max(h[c] - b[c], 0.0) : 0.0; };
    for (size_t j = 0; j < g.ny; ++j)
        for (size_t i = 0; i < g.nx; ++i) {
            const size_t c = g.index(i, j);
            if (i + 1 < g.nx && qx[c] != 0) {
                double df = 0.5 * (d(c) + d(c + 1));
                if (df > 0) ke += double(qx[c]) * qx[c] / df;
            }
            if (j + 1 < g.ny && qy[c] != 0) {
                double df = 0.5 * (d(c) + d(c + g.nx));
                if (df > 0) ke += double(qy[c]) * qy[c] / df;
            }
        }
    return 0.5 * rho * ke * g.cell_area();
}
}  // namespace

double Solver::energy(double rho) const {
    double pe = 0;
    for (size_t c = 0; c < h_.size(); ++c)
        if (m_[c]) pe += 0.5 * (h_[c] * h_[c] - b_[c] * b_[c]) + z0_ * (h_[c] - b_[c]);  // heights from z = 0
    return rho * g_ * pe * grid_.cell_area() + kinetic(grid_, h_.data(), b_.data(), m_.data(), flow_x(), flow_y(), rho);
}

double Solver::wave_energy(double rho) const {
    double sum = 0, wet = 0;
    for (size_t c = 0; c < h_.size(); ++c)
        if (depth(c) > 0) sum += h_[c], wet += 1;
    if (!(wet > 0)) return 0;
    const double mean = sum / wet;
    double pe = 0;
    for (size_t c = 0; c < h_.size(); ++c)
        if (depth(c) > 0) pe += 0.5 * (h_[c] - mean) * (h_[c] - mean);
    return rho * g_ * pe * grid_.cell_area() + kinetic(grid_, h_.data(), b_.data(), m_.data(), flow_x(), flow_y(), rho);
}

}  // namespace fountain::wave
