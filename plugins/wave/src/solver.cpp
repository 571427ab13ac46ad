#include "solver.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>


namespace fountain::wave {
namespace {

// Lines solved together: the Thomas recurrence is a serial chain per line,
// so several independent lines are interleaved to keep the FPU busy. Rows
// go in groups of kRows; columns in blocks of kCols adjacent columns, so
// each step of the recurrence reads contiguous memory (and vectorises).
constexpr size_t kRows = 16;
constexpr size_t kCols = 512;  // widest column block
// Column block width: wide blocks visit each row's memory in long runs (the
// step is memory-bound there), but at least two blocks where the grid
// allows, for two threads. Each column's arithmetic is the same for any
// width, so results do not depend on it.
// Row scratch stride: one cache line more than the padded row, so that the
// sixteen rows of E and R that the forward pass reads together fall in
// different L1 sets (at a multiple of 4 KiB they share one and thrash it).
inline size_t row_stride(size_t nx) { return ((nx + 3) & ~size_t(3)) + 8; }
inline size_t column_width(size_t nx) { return std::clamp<size_t>(((nx + 1) / 2 + 7) / 8 * 8, 256, kCols); }
static_assert(kRows % 4 == 0);

// Both written without branches so the line loops vectorise.

// Depth of water at a node as the faces use it: max(h - b, 0), without the
// mask. face() multiplies by both nodes' masks, so a masked-out node's depth
// never reaches a nonzero e (e * 0 = 0 for finite values), and for two
// masked-in nodes this is their depth: the same e as with masked depths.
inline double raw_depth(double h, double b) { return std::max(h - b, 0.0); }

// e across the face between nodes a and b: k (d_a + d_b), or 0 if walled
// (a node outside the mask) or if the upstream node is dry. The upstream
// node is the one with the higher surface (if level, the deeper). The
// selections are 0/1 multipliers of finite values >= 0, so the products are
// exactly the selected values; without branches the line loops vectorise
// (GCC needs -fno-trapping-math for it, see CMakeLists.txt).
inline double face(double k, double ha, double da, uint8_t ma, double hb, double db, uint8_t mb) {
    double up = std::max(da * static_cast<double>(ha >= hb), db * static_cast<double>(hb >= ha));
    double e = k * (da + db) * static_cast<double>(up > 0);
    return e * static_cast<double>(ma & mb);
}

}  // namespace

Solver::Solver(const Grid& grid, std::vector<double> ground, std::vector<uint8_t> mask, double gravity,
               double level)
    : grid_(grid), g_(gravity), b_(ground.begin(), ground.end()), m_(mask.begin(), mask.end()) {
    for (uint8_t& m : m_) m = m ? 1 : 0;  // 0/1, as the line loops assume
    h_.resize(grid_.cells());
    for (size_t c = 0; c < h_.size(); ++c) h_[c] = m_[c] ? std::max(level, b_[c]) : b_[c];
    hp_ = h_;
    negative_.assign((grid_.nx + column_width(grid_.nx) - 1) / column_width(grid_.nx), 0);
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
// Per group of kRows rows, three tight passes over a scratch laid out
// node-major (`i * kRows + r`), so that every pass vectorises:
//   1. per row, contiguous in i: depth, the face coefficients e and the RHS;
//   2. the forward Thomas recurrence, across the kRows rows at once;
//   3. the back substitution, across the rows at once.
// Same operations in the same order as a plain per-row Thomas solve, so the
// result is bit-identical to it.
namespace {

// On x86 the kernels are built for AVX-512, AVX2 and the baseline, and the
// loader picks the widest the CPU has; elsewhere (or with
// FOUNTAIN_PORTABLE_KERNELS) once, for the target. Same bits either way.
#if (defined(__x86_64__) || defined(__i386__)) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_WAVE_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define FOUNTAIN_WAVE_CLONES
#endif

// Four doubles per vector for the row recurrence: 256-bit with AVX, pairs
// of SSE2 operations in the default build. Element-wise IEEE operations, so
// every clone gives the same bits.
typedef double v4d __attribute__((vector_size(32)));
inline v4d load4(const double* p) {
    v4d v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline void store4(double* p, v4d v) { std::memcpy(p, &v, sizeof v); }
// 4x4 transpose: rows a..d (four nodes each) to four nodes (four rows each).
inline void transpose4(v4d& a, v4d& b, v4d& c, v4d& d) {
    v4d ab0 = __builtin_shufflevector(a, b, 0, 4, 2, 6), ab1 = __builtin_shufflevector(a, b, 1, 5, 3, 7);
    v4d cd0 = __builtin_shufflevector(c, d, 0, 4, 2, 6), cd1 = __builtin_shufflevector(c, d, 1, 5, 3, 7);
    a = __builtin_shufflevector(ab0, cd0, 0, 1, 4, 5);
    b = __builtin_shufflevector(ab1, cd1, 0, 1, 4, 5);
    c = __builtin_shufflevector(ab0, cd0, 2, 3, 6, 7);
    d = __builtin_shufflevector(ab1, cd1, 2, 3, 6, 7);
}

// Restrict-qualified parameters (not locals): GCC then proves the line
// loops free of aliasing and vectorises them without runtime checks.
// Cloned for AVX-512 and AVX2 (chosen at load time): wider vectors, more
// registers, same results.
FOUNTAIN_WAVE_CLONES void row_group(
    size_t nx, size_t ny, double kx, double keep, const double* __restrict H, const double* __restrict B,
    const uint8_t* __restrict M, double* __restrict P, double* __restrict scratch, size_t g) {
    constexpr size_t kV = kRows / 4;             // vectors of four rows
    const size_t nxp = (nx + 3) & ~size_t(3);  // rows padded to a multiple of four nodes
    const size_t ls = row_stride(nx);          // scratch row stride, see row_stride()
    double* __restrict E = scratch;         // e_{i+1/2} of row r at r * ls + i
    double* __restrict R = E + kRows * ls;    // RHS of row r at r * ls + i
    double* __restrict Q = R + kRows * ls;    // Thomas q at i * kRows + r
    double* __restrict D = Q + kRows * nxp;   // Thomas d' at i * kRows + r, then the solution x
    const size_t j0 = g * kRows, rows = std::min(kRows, ny - j0);
    // 1. Per row, contiguous: faces and RHS. Padding nodes and the padding
    // rows of a short group are identity systems (e = 0, RHS 0).
    for (size_t r = 0; r < kRows; ++r) {
        double* __restrict er = E + r * ls;
        double* __restrict rr = R + r * ls;
        if (r >= rows) {
            for (size_t i = 0; i < nxp; ++i) er[i] = 0, rr[i] = 0;
            continue;
        }
        const double* __restrict h = H + (j0 + r) * nx;
        const double* __restrict b = B + (j0 + r) * nx;
        const uint8_t* __restrict m = M + (j0 + r) * nx;
        const double* __restrict p = P + (j0 + r) * nx;
        for (size_t i = 0; i + 1 < nx; ++i) {
            er[i] = face(kx, h[i], raw_depth(h[i], b[i]), m[i], h[i + 1], raw_depth(h[i + 1], b[i + 1]), m[i + 1]);
            rr[i] = h[i] + keep * (h[i] - p[i]);
        }
        rr[nx - 1] = h[nx - 1] + keep * (h[nx - 1] - p[nx - 1]);
        for (size_t i = nx - 1; i < nxp; ++i) er[i] = 0;
        for (size_t i = nx; i < nxp; ++i) rr[i] = 0;
    }
    // 2. Forward recurrence on four rows per vector: a 4x4 transpose of four
    // nodes of four rows gives the four rows at each of the four nodes.
    v4d qp[kV] = {}, dpp[kV] = {}, el[kV] = {};
    for (size_t i = 0; i < nxp; i += 4) {
        for (size_t v = 0; v < kV; ++v) {
            const size_t r0 = 4 * v;
            v4d e[4] = {load4(E + r0 * ls + i), load4(E + (r0 + 1) * ls + i), load4(E + (r0 + 2) * ls + i),
                        load4(E + (r0 + 3) * ls + i)};
            v4d rh[4] = {load4(R + r0 * ls + i), load4(R + (r0 + 1) * ls + i), load4(R + (r0 + 2) * ls + i),
                         load4(R + (r0 + 3) * ls + i)};
            transpose4(e[0], e[1], e[2], e[3]);
            transpose4(rh[0], rh[1], rh[2], rh[3]);
            for (size_t k = 0; k < 4; ++k) {
                v4d mm = 1 / (1 + el[v] + e[k] - el[v] * qp[v]);
                qp[v] = e[k] * mm;
                dpp[v] = (rh[k] + el[v] * dpp[v]) * mm;
                store4(Q + (i + k) * kRows + r0, qp[v]);
                store4(D + (i + k) * kRows + r0, dpp[v]);
                el[v] = e[k];
            }
        }
    }
    // 3. Back substitution across the rows at once, the solution over d'
    // (from the padding: x = 0 past the last node, as in a plain solve).
    v4d x[kV] = {};
    for (size_t i = nxp; i-- > 0;)
        for (size_t v = 0; v < kV; ++v) {
            x[v] = load4(D + i * kRows + 4 * v) + load4(Q + i * kRows + 4 * v) * x[v];
            store4(D + i * kRows + 4 * v, x[v]);
        }
    // 4. Out to the rows, four at a time (four write streams, not sixteen
    // lines of one cache set), transposed back to contiguous stores.
    for (size_t v = 0; v < kV; ++v) {
        const size_t r0 = 4 * v;
        if (r0 >= rows) break;
        for (size_t i = 0; i < nxp; i += 4) {
            v4d xs[4] = {load4(D + i * kRows + r0), load4(D + (i + 1) * kRows + r0), load4(D + (i + 2) * kRows + r0),
                         load4(D + (i + 3) * kRows + r0)};
            transpose4(xs[0], xs[1], xs[2], xs[3]);  // xs[t] = row r0 + t at nodes i..i+3
            if (r0 + 4 <= rows && i + 4 <= nx) {
                for (size_t t = 0; t < 4; ++t) store4(P + (j0 + r0 + t) * nx + i, xs[t]);
                continue;
            }
            for (size_t t = 0; t < 4; ++t)
                for (size_t k = 0; k < 4; ++k)
                    if (r0 + t < rows && i + k < nx) P[(j0 + r0 + t) * nx + i + k] = xs[t][k];
        }
    }
}

// One block of up to column_width(nx) adjacent columns, top to bottom and back; returns
// whether a node of the block went below the ground.
FOUNTAIN_WAVE_CLONES bool column_block(size_t nx, size_t ny, double ky, const double* __restrict H, const double* __restrict B,
                  const uint8_t* __restrict M, double* __restrict P, double* __restrict q, size_t blk) {
    const size_t cw = column_width(nx), i0 = blk * cw, w = std::min(cw, nx - i0);
    double el[kCols], qp[kCols], dpp[kCols], dn[kCols];
    for (size_t c = 0; c < w; ++c) {
        el[c] = 0, qp[c] = 0, dpp[c] = 0;
        dn[c] = raw_depth(H[i0 + c], B[i0 + c]);
    }
    // Forward recurrence, two rows per pass over the block so the state
    // stays in registers between them: row j's face to row j + 1 (none past
    // the last row), q, and d' over the RHS in P.
    for (size_t j = 0; j < ny; j += 2) {
        const size_t o0 = j * nx + i0, o1 = o0 + nx;
        const bool two = j + 1 < ny;                              // rows j and j + 1
        const size_t o2 = j + 2 < ny ? o1 + nx : (two ? o1 : o0);  // row above the last one done
        const double open0 = two ? 1.0 : 0.0, open1 = j + 2 < ny ? 1.0 : 0.0;
        double* __restrict q0 = q + j * cw;
        double* __restrict q1 = q0 + cw;
        if (two)
            for (size_t c = 0; c < w; ++c) {
                double elc = el[c], qpc = qp[c], dppc = dpp[c];
                double h0 = H[o0 + c], d0 = dn[c];
                double h1 = H[o1 + c], d1 = raw_depth(h1, B[o1 + c]);
                double er = open0 * face(ky, h0, d0, M[o0 + c], h1, d1, M[o1 + c]);
                double m = 1 / (1 + elc + er - elc * qpc);
                qpc = er * m;
                dppc = (P[o0 + c] + elc * dppc) * m;
                q0[c] = qpc;
                P[o0 + c] = dppc;
                elc = er;
                double h2 = H[o2 + c], d2 = raw_depth(h2, B[o2 + c]);
                er = open1 * face(ky, h1, d1, M[o1 + c], h2, d2, M[o2 + c]);
                m = 1 / (1 + elc + er - elc * qpc);
                qpc = er * m;
                dppc = (P[o1 + c] + elc * dppc) * m;
                q1[c] = qpc;
                P[o1 + c] = dppc;
                el[c] = er, qp[c] = qpc, dpp[c] = dppc, dn[c] = d2;
            }
        else
            for (size_t c = 0; c < w; ++c) {  // the last row alone: no face above
                double h0 = H[o0 + c], d0 = dn[c];
                double er = open0 * face(ky, h0, d0, M[o0 + c], h0, d0, M[o0 + c]);
                double m = 1 / (1 + el[c] + er - el[c] * qp[c]);
                qp[c] = er * m;
                dpp[c] = (P[o0 + c] + el[c] * dpp[c]) * m;
                q0[c] = qp[c];
                P[o0 + c] = dpp[c];
                el[c] = er;
            }
    }
    alignas(64) double x[kCols] = {}, lowest[kCols] = {};  // least depth per column (masked: 0)
    for (size_t j = ny; j-- > 0;) {
        const size_t o = j * nx + i0;
        const double* __restrict qj = q + j * cw;
        for (size_t c = 0; c < w; ++c) {
            x[c] = P[o + c] + qj[c] * x[c];
            P[o + c] = x[c];
            double d = (x[c] - B[o + c]) * static_cast<double>(M[o + c]);
            lowest[c] = d < lowest[c] ? d : lowest[c];
        }
    }
    return std::any_of(lowest, lowest + w, [](double d) { return d < 0; });
}

}  // namespace

void Solver::sweep_rows(double kx, double tau) {
    const size_t nx = grid_.nx, ny = grid_.ny;
    const double* H = h_.data();
    const double* B = b_.data();
    const uint8_t* M = m_.data();
    double* P = hp_.data();
    const double keep = 1 - tau;
    size_t groups = (ny + kRows - 1) / kRows;
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, groups, 1),
        [this, nx, ny, kx, keep, H, B, M, P](const tbb::blocked_range<size_t>& range) {
            std::vector<double>& s = scratch_.local();
            s.resize(std::max(s.size(), 4 * kRows * row_stride(nx)));
            for (size_t g = range.begin(); g != range.end(); ++g) row_group(nx, ny, kx, keep, H, B, M, P, s.data(), g);
        },
        tbb::simple_partitioner());
}

// Columns: e from h(n-1) (in h_), RHS h* (in hp_), result h(n) into hp_.
// The forward sweep overwrites the RHS with d' in place, so only q (one
// double per node of the block) lives in scratch; wide blocks make each
// visit of a row's memory page do up to kCols nodes of work. Each block's loops
// run over contiguous columns and vectorise.
void Solver::sweep_columns(double ky) {
    const size_t nx = grid_.nx, ny = grid_.ny;
    const double* H = h_.data();
    const double* B = b_.data();
    const uint8_t* M = m_.data();
    double* P = hp_.data();
    size_t blocks = negative_.size();
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, blocks, 1),
        [this, nx, ny, ky, H, B, M, P](const tbb::blocked_range<size_t>& range) {
            std::vector<double>& s = scratch_.local();
            s.resize(std::max(s.size(), column_width(nx) * ny));
            for (size_t blk = range.begin(); blk != range.end(); ++blk)
                negative_[blk] = column_block(nx, ny, ky, H, B, M, P, s.data(), blk);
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
