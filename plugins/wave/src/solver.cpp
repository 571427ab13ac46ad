#include "solver.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace fountain::wave {
namespace {

// Lines solved together: the Thomas recurrence is a serial chain per line,
// so several independent lines are interleaved to keep the FPU busy. Rows
// go in groups of kRows; columns in blocks of kCols adjacent columns, so
// each step of the recurrence reads contiguous memory (and vectorises).
constexpr size_t kRows = 8;
constexpr size_t kCols = 256;

// Both written without branches so the line loops vectorise.
inline double depth_of(double h, double b, uint8_t m) { return static_cast<double>(m) * std::max(h - b, 0.0); }

// e across the face between nodes a and b (0 if walled or upstream dry).
inline double face(double k, double ha, double da, uint8_t ma, double hb, double db, uint8_t mb) {
    // The upstream depth: of the higher surface, the larger of both if level.
    double up = std::max(ha >= hb ? da : 0.0, hb >= ha ? db : 0.0);
    double e = up > 0 ? k * (da + db) : 0.0;
    return e * static_cast<double>(ma & mb);
}

}  // namespace

Solver::Solver(const Grid& grid, std::vector<double> ground, std::vector<uint8_t> mask, double gravity,
               double level)
    : grid_(grid), g_(gravity), b_(ground.begin(), ground.end()), m_(mask.begin(), mask.end()) {
    h_.resize(grid_.cells());
    for (size_t c = 0; c < h_.size(); ++c) h_[c] = m_[c] ? std::max(level, b_[c]) : b_[c];
    hp_ = h_;
    negative_.assign((grid_.nx + kCols - 1) / kCols, 0);
}

void Solver::set_surface(const double* h) {
    for (size_t c = 0; c < h_.size(); ++c) h_[c] = m_[c] ? h[c] : b_[c];
    hp_ = h_;
}

void Solver::step(double dt, double tau) {
    double kx = g_ * dt * dt / (2 * grid_.dx * grid_.dx);
    double ky = g_ * dt * dt / (2 * grid_.dy * grid_.dy);
    sweep_rows(kx, tau);  // hp_ <- h* (rows)
    sweep_columns(ky);    // hp_ <- h(n) (columns, RHS h*)
    std::swap(h_, hp_);   // h_ = h(n), hp_ = h(n-1)
    if (std::any_of(negative_.begin(), negative_.end(), [](uint8_t f) { return f != 0; })) fix_negative_depth();
}

// Rows: RHS from h(n-1), h(n-2); the result h* overwrites h(n-2) in hp_.
void Solver::sweep_rows(double kx, double tau) {
    const size_t nx = grid_.nx, ny = grid_.ny;
    const double* H = h_.data();
    const double* B = b_.data();
    const uint8_t* M = m_.data();
    double* P = hp_.data();
    size_t groups = (ny + kRows - 1) / kRows;
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, groups, 1),
        [&](const tbb::blocked_range<size_t>& range) {
            std::vector<double>& s = scratch_.local();
            s.resize(2 * kRows * nx);
            double* q = s.data();
            double* dp = q + kRows * nx;
            for (size_t g = range.begin(); g != range.end(); ++g) {
                size_t j0 = g * kRows, rows = std::min(kRows, ny - j0);
                double el[kRows], qp[kRows], dpp[kRows], dn[kRows];
                for (size_t r = 0; r < rows; ++r) {
                    size_t o = (j0 + r) * nx;
                    el[r] = 0, qp[r] = 0, dpp[r] = 0;
                    dn[r] = depth_of(H[o], B[o], M[o]);
                }
                for (size_t i = 0; i < nx; ++i) {
                    for (size_t r = 0; r < rows; ++r) {
                        size_t c = (j0 + r) * nx + i;
                        double h = H[c], d = dn[r], er = 0;
                        if (i + 1 < nx) {
                            dn[r] = depth_of(H[c + 1], B[c + 1], M[c + 1]);
                            er = face(kx, h, d, M[c], H[c + 1], dn[r], M[c + 1]);
                        }
                        double rhs = h + (1 - tau) * (h - P[c]);
                        double m = 1 / (1 + el[r] + er - el[r] * qp[r]);
                        qp[r] = er * m;
                        dpp[r] = (rhs + el[r] * dpp[r]) * m;
                        q[i * kRows + r] = qp[r];
                        dp[i * kRows + r] = dpp[r];
                        el[r] = er;
                    }
                }
                for (size_t r = 0; r < rows; ++r) {
                    double x = 0;
                    for (size_t i = nx; i-- > 0;) {
                        x = dp[i * kRows + r] + q[i * kRows + r] * x;
                        P[(j0 + r) * nx + i] = x;
                    }
                }
            }
        },
        tbb::simple_partitioner());
}

// Columns: e from h(n-1) (in h_), RHS h* (in hp_), result h(n) into hp_.
// The forward sweep overwrites the RHS with d' in place, so only q (one
// double per node of the block) lives in scratch; wide blocks make each
// visit of a row's memory page do kCols nodes of work.
void Solver::sweep_columns(double ky) {
    const size_t nx = grid_.nx, ny = grid_.ny;
    const double* __restrict H = h_.data();
    const double* __restrict B = b_.data();
    const uint8_t* __restrict M = m_.data();
    double* __restrict P = hp_.data();
    size_t blocks = negative_.size();
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, blocks, 1),
        [&, H, B, M, P](const tbb::blocked_range<size_t>& range) {
            std::vector<double>& s = scratch_.local();
            s.resize(std::max(s.size(), kCols * ny));
            double* q = s.data();
            for (size_t blk = range.begin(); blk != range.end(); ++blk) {
                size_t i0 = blk * kCols, w = std::min(kCols, nx - i0);
                double el[kCols], qp[kCols], dpp[kCols], dn[kCols];
                for (size_t c = 0; c < w; ++c) {
                    el[c] = 0, qp[c] = 0, dpp[c] = 0;
                    dn[c] = depth_of(H[i0 + c], B[i0 + c], M[i0 + c]);
                }
                for (size_t j = 0; j < ny; ++j) {
                    const size_t o = j * nx + i0, on = j + 1 < ny ? o + nx : o;  // last row: no face above
                    const double open = j + 1 < ny ? 1.0 : 0.0;
                    double* qj = q + j * kCols;
                    for (size_t c = 0; c < w; ++c) {
                        double h = H[o + c], d = dn[c];
                        dn[c] = depth_of(H[on + c], B[on + c], M[on + c]);
                        double er = open * face(ky, h, d, M[o + c], H[on + c], dn[c], M[on + c]);
                        double m = 1 / (1 + el[c] + er - el[c] * qp[c]);
                        qp[c] = er * m;
                        dpp[c] = (P[o + c] + el[c] * dpp[c]) * m;
                        qj[c] = qp[c];
                        P[o + c] = dpp[c];
                        el[c] = er;
                    }
                }
                double x[kCols] = {}, lowest[kCols] = {};  // least depth per column (masked: 0)
                for (size_t j = ny; j-- > 0;) {
                    const size_t o = j * nx + i0;
                    const double* qj = q + j * kCols;
                    for (size_t c = 0; c < w; ++c) {
                        x[c] = P[o + c] + qj[c] * x[c];
                        P[o + c] = x[c];
                        double d = (x[c] - B[o + c]) * static_cast<double>(M[o + c]);
                        lowest[c] = d < lowest[c] ? d : lowest[c];
                    }
                }
                negative_[blk] = std::any_of(lowest, lowest + w, [](double d) { return d < 0; });
            }
        },
        tbb::simple_partitioner());
}

// Refill nodes that went below the ground from their wet neighbours, in
// proportion to the neighbours' depth; each wet neighbour gives at most its
// depth shared among the nodes it feeds, so no giver goes negative. The
// refilled node comes to rest at the ground and its downward motion passes
// to its givers (in proportion to their gifts), so sum(h - h_prev) stays 0
// and the next step conserves volume too. What no neighbour can give (all
// dry around) comes from all wet nodes in proportion to depth. Serial, in
// index order: deterministic, and only runs at wet/dry fronts.
void Solver::fix_negative_depth() {
    std::fill(negative_.begin(), negative_.end(), 0);
    const size_t nx = grid_.nx, ny = grid_.ny, n = grid_.cells();
    std::vector<size_t> below;
    for (size_t c = 0; c < n; ++c)
        if (m_[c] && h_[c] < b_[c]) below.push_back(c);
    if (below.empty()) return;
    refilled_ += below.size();
    auto neighbours = [&](size_t c, size_t out[4]) {
        size_t k = 0, i = c % nx, j = c / nx;
        if (i > 0) out[k++] = c - 1;
        if (i + 1 < nx) out[k++] = c + 1;
        if (j > 0) out[k++] = c - nx;
        if (j + 1 < ny) out[k++] = c + nx;
        return k;
    };
    // How many refilled nodes each wet neighbour feeds, and its share,
    // fixed before anything moves.
    std::vector<uint8_t> feeds(n, 0);
    for (size_t c : below) {
        size_t nb[4], k = neighbours(c, nb);
        for (size_t a = 0; a < k; ++a)
            if (m_[nb[a]] && h_[nb[a]] > b_[nb[a]]) ++feeds[nb[a]];
    }
    auto share = [&](size_t j) { return (h_[j] - b_[j]) / feeds[j]; };
    struct Gift {
        size_t giver;
        double volume, motion;
    };
    std::vector<Gift> gifts;
    double unpaid = 0, unpaid_motion = 0;
    for (size_t c : below) {
        size_t nb[4], k = neighbours(c, nb);
        double deficit = b_[c] - h_[c], motion = h_[c] - hp_[c], offered = 0;
        for (size_t t = 0; t < k; ++t)
            if (feeds[nb[t]]) offered += share(nb[t]);
        double frac = offered > 0 ? std::min(1.0, deficit / offered) : 0.0;
        double given = offered * frac;
        for (size_t t = 0; t < k; ++t)
            if (feeds[nb[t]]) {
                double v = share(nb[t]) * frac;
                gifts.push_back({nb[t], v, given > 0 ? motion * (v / given) : 0.0});
            }
        unpaid += std::max(deficit - given, 0.0);
        if (!(given > 0)) unpaid_motion += motion;
    }
    for (const Gift& gf : gifts) {
        h_[gf.giver] -= gf.volume;
        hp_[gf.giver] -= gf.volume + gf.motion;
    }
    for (size_t c : below) h_[c] = hp_[c] = b_[c];
    if (unpaid <= 0 && unpaid_motion == 0) return;
    double wet = 0;
    for (size_t c = 0; c < n; ++c)
        if (m_[c]) wet += std::max(h_[c] - b_[c], 0.0);
    if (!(wet > 0)) return;  // no water left anywhere to take it from
    double f = std::min(1.0, unpaid / wet);
    for (size_t c = 0; c < n; ++c)
        if (m_[c] && h_[c] > b_[c]) {
            double d = h_[c] - b_[c];
            h_[c] -= d * f;
            hp_[c] -= d * f + unpaid_motion * (d / wet);
        }
}

double Solver::volume() const {
    const size_t nx = grid_.nx, ny = grid_.ny;
    std::vector<double> rows(ny, 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, ny, 16), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t j = range.begin(); j != range.end(); ++j) {
            double s = 0;
            for (size_t i = 0, c = j * nx; i < nx; ++i, ++c)
                if (m_[c]) s += h_[c] - b_[c];
            rows[j] = s;
        }
    });
    double total = 0;
    for (double r : rows) total += r;  // fixed order: independent of threads
    return total * grid_.cell_area();
}

}  // namespace fountain::wave
