#include "solver.hpp"
#include "sweep_lines.hpp"
#include "sweep_vectors.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace fountain::wave {
using namespace sweep;
namespace {

constexpr size_t kFlatValues = 4;  // flat floors read from a shared row, see the constructor

}  // namespace

Solver::Solver(const Grid& grid, std::vector<double> ground, std::vector<uint8_t> mask, double gravity,
               double level)
    : grid_(grid), g_(gravity), z0_(std::trunc(level)), ref_(level - z0_), m_(mask.begin(), mask.end()) {
    for (uint8_t& m : m_) m = m ? 1 : 0;  // 0/1, as the line loops assume
    b_.resize(grid_.cells());
    for (size_t c = 0; c < b_.size(); ++c) b_[c] = ground[c] - z0_;
    h_.resize(grid_.cells());
    for (size_t c = 0; c < h_.size(); ++c) h_[c] = m_[c] ? std::max(ref_, b_[c]) : b_[c];
    hp_ = h_;
    bf_.resize(grid_.cells());
    for (size_t c = 0; c < b_.size(); ++c) {
        float f = static_cast<float>(b_[c]);
        bf_[c] = static_cast<double>(f) < b_[c] ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
        if (!m_[c]) bf_[c] = std::numeric_limits<float>::quiet_NaN();  // walls, see lift()
    }
    // Rows whose sweeps' ground is one number, all inside the mask (a flat
    // floor), read it from one short row shared by all of them, which stays
    // in the cache, instead of from the grid: 4 bytes a node less from
    // memory in each of the two passes. The same numbers, so the same bits.
    // At most kFlatValues distinct floors; other rows read their own.
    // Compared as bits (-0 and 0 are not the same floor).
    const size_t nx = grid_.nx;
    auto bits = [](float f) { return std::bit_cast<uint32_t>(f); };
    std::vector<size_t> shared(grid_.ny, kFlatValues);  // the flat row a row reads, if any
    for (size_t j = 0; j < grid_.ny; ++j) {
        const float* row = bf_.data() + j * nx;
        const uint32_t v = bits(row[0]);
        if (!(row[0] == row[0]) || !std::all_of(row, row + nx, [&](float b) { return bits(b) == v; })) continue;
        size_t k = 0;
        while (k < flat_.size() / nx && bits(flat_[k * nx]) != v) ++k;
        if (k == flat_.size() / nx && k < kFlatValues) flat_.resize((k + 1) * nx, row[0]);
        shared[j] = k;
    }
    row_ground_.resize(grid_.ny);
    row_flat_.assign(grid_.ny, std::numeric_limits<double>::quiet_NaN());
    for (size_t j = 0; j < grid_.ny; ++j) {
        row_ground_[j] = shared[j] < kFlatValues ? flat_.data() + shared[j] * nx : bf_.data() + j * nx;
        if (shared[j] < kFlatValues) row_flat_[j] = row_ground_[j][0];
    }
    qx_.assign(grid_.cells() + grid_.nx, 0.0f);
    qy_.assign(grid_.cells() + grid_.nx, 0.0f);
    negative_.assign((grid_.nx + column_width(grid_.nx) - 1) / column_width(grid_.nx), 0);
    cq_.resize(grid_.cells());
    column_state_.resize(5 * grid_.nx);
}

void Solver::set_surface(const double* h) {
    for (size_t c = 0; c < h_.size(); ++c) h_[c] = m_[c] ? h[c] - z0_ : b_[c];
    hp_ = h_;
    std::fill(qx_.begin(), qx_.end(), 0.0f);
    std::fill(qy_.begin(), qy_.end(), 0.0f);
}

void Solver::step(double dt, double rate) {
    // The flows' own decay over dt, exact for any dt: exp(-rate dt).
    const double keep = std::exp(-rate * dt);
    sweep_rows(dt, keep);     // hp_ <- d' of the columns over h* (rows), cq_ <- q; x flows
    sweep_columns(dt, keep);  // hp_ <- h(n) (columns' back substitution), y flows
    std::swap(h_, hp_);       // h_ = h(n), hp_ = h(n-1)
    if (std::any_of(negative_.begin(), negative_.end(), [](uint8_t f) { return f != 0; })) limit_outflow(dt);
}

// Rows: RHS from h(n-1) and both old flows; h* overwrites h(n-2) in hp_.
// Per group of kRows rows, three tight passes over a scratch laid out
// node-major (`i * kRows + r`), so that every pass vectorises:
//   1. per row, contiguous in i: depth, the face coefficients e and the RHS;
//   2. the forward Thomas recurrence, across the kRows rows at once;
//   3. the back substitution, across the rows at once.
// Same operations in the same order as a plain per-row Thomas solve, so the
// result is bit-identical to it.
namespace {

// Restrict-qualified parameters (not locals): GCC then proves the line
// loops free of aliasing and vectorises them without runtime checks.
// Cloned for AVX-512 and AVX2 (chosen at load time): wider vectors, more
// registers, same results.
// QX, QY: the flows of face 0 (QX[-1] and QY[-nx..-1] read as 0); the
// x flows are updated in place. cx = dt/dx, cy = dt/dy, ix = dx/dt.
template <size_t kRows>
FOUNTAIN_WAVE_CLONES void row_group(
    size_t nx, size_t ny, double kx, double keep, double cx, double cy, double ix, double ref, const double* __restrict H,
    const float* const* __restrict B, const double* __restrict F, const float* __restrict QY, float* __restrict QX,
    double* __restrict P, double* __restrict scratch, size_t g) {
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
        const float* __restrict b = B[j0 + r];
        const float* __restrict qx = QX + (j0 + r) * nx;
        const float* __restrict qy = QY + (j0 + r) * nx;
        const float* __restrict qs = qy - nx;  // the faces below the row
        // The flows' differences in double (exact for two floats).
        auto rhs = [&](size_t i) {
            return (h[i] - ref) - keep * (cx * (double(qx[i]) - double(qx[i - 1])) + cy * (double(qy[i]) - double(qs[i])));
        };
        // The row's lifts (into D, which step 2 fills only later), then
        // its faces a piece of kPiece at a time: where the piece's lifts
        // and the next one are all > 0 (wet, so inside the mask), every
        // face is open and face() is kx (d_i + d_{i+1}), without its
        // compares.
        double* __restrict d = D;
        d[0] = lift(h[0], b[0]);
        for (size_t s = 0; s + 1 < nx; s += kPiece) {
            const size_t e1 = std::min(nx - 1, s + kPiece);
            const int64_t dry = !(d[s] > 0) | lifts(h, b, F[j0 + r], d, s + 1, e1 + 1);
            if (dry)
                for (size_t i = s; i < e1; ++i) er[i] = face(kx, h[i], d[i], h[i + 1], d[i + 1]);
            else {
#pragma GCC unroll 2
                for (size_t i = s; i < e1; ++i) er[i] = kx * (d[i] + d[i + 1]);
            }
        }
        // Four nodes a turn, the flows widened by widen4() (sweep_vectors.hpp).
        size_t i = 0;
#pragma GCC unroll 2
        for (; i + 4 <= nx; i += 4)
            store4(rr + i, (load4(h + i) - ref) - keep * (cx * (widen4(qx + i) - widen4(qx + i - 1)) +
                                                          cy * (widen4(qy + i) - widen4(qs + i))));
        for (; i < nx; ++i) rr[i] = rhs(i);
        for (size_t i = nx - 1; i < nxp; ++i) er[i] = 0;
        for (size_t i = nx; i < nxp; ++i) rr[i] = 0;
    }
    // 2. Forward recurrence on four rows per vector: a 4x4 transpose of four
    // nodes of four rows gives the four rows at each of the four nodes.
    // The lines of P that step 4 will write (h(n-2), never read) are fetched
    // meanwhile, so that their write-allocate reads overlap this
    // arithmetic instead of stalling the stores (grids beyond the cache).
    v4d qp[kV] = {}, dpp[kV] = {}, el[kV] = {};
    for (size_t i = 0; i < nxp; i += 4) {
        if (i % 8 == 0 && i < nx)
            for (size_t r = 0; r < rows; ++r) __builtin_prefetch(P + (j0 + r) * nx + i, 1);
        v4d e[kV][4], rh[kV][4];  // e[v][k]: rows 4v..4v+3 at node i + k
        for (size_t v = 0; v < kV; ++v) {
            const size_t r0 = 4 * v;
            for (size_t k = 0; k < 4; ++k) e[v][k] = load4(E + (r0 + k) * ls + i), rh[v][k] = load4(R + (r0 + k) * ls + i);
            transpose4(e[v][0], e[v][1], e[v][2], e[v][3]);
            transpose4(rh[v][0], rh[v][1], rh[v][2], rh[v][3]);
        }
        // Node by node, the kV chains interleaved: each step's division
        // waits on the one before in its own chain only (a chain's step is
        // about 22 cycles, mostly the division's latency), so the divider
        // works on the other chains meanwhile.
        for (size_t k = 0; k < 4; ++k)
            for (size_t v = 0; v < kV; ++v) {
                v4d mm = 1 / (1 + el[v] + e[v][k] - el[v] * qp[v]);
                qp[v] = e[v][k] * mm;
                dpp[v] = (rh[v][k] + el[v] * dpp[v]) * mm;
                store4(Q + (i + k) * kRows + 4 * v, qp[v]);
                store4(D + (i + k) * kRows + 4 * v, dpp[v]);
                el[v] = e[v][k];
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
    // Four whole rows take a loop of their own (the rows' pointers in
    // registers, no test a block); the rest of the rows and a row's last
    // partial block, element by element.
    for (size_t v = 0; v < kV; ++v) {
        const size_t r0 = 4 * v;
        if (r0 >= rows) break;
        auto block = [&](size_t i) {
            v4d xs[4] = {load4(D + i * kRows + r0), load4(D + (i + 1) * kRows + r0), load4(D + (i + 2) * kRows + r0),
                         load4(D + (i + 3) * kRows + r0)};
            transpose4(xs[0], xs[1], xs[2], xs[3]);  // xs[t] = row r0 + t at nodes i..i+3
            return std::to_array(xs);
        };
        size_t i = 0;
        if (r0 + 4 <= rows) {
            double *__restrict p0 = P + (j0 + r0) * nx, *__restrict p1 = p0 + nx, *__restrict p2 = p1 + nx,
                   *__restrict p3 = p2 + nx;
            for (; i + 4 <= nx; i += 4) {
                const auto xs = block(i);
                store4(p0 + i, xs[0]), store4(p1 + i, xs[1]), store4(p2 + i, xs[2]), store4(p3 + i, xs[3]);
            }
        }
        for (; i < nxp; i += 4) {
            const auto xs = block(i);
            for (size_t t = 0; t < 4; ++t)
                for (size_t k = 0; k < 4; ++k)
                    if (r0 + t < rows && i + k < nx) P[(j0 + r0 + t) * nx + i + k] = xs[t][k];
        }
    }
    // 5. The x flows from the solution: Q' = k Q + e dx/dt (h*_i - h*_{i+1})
    // (the last face of a row stays 0).
    for (size_t r = 0; r < rows; ++r) {
        const double* __restrict er = E + r * ls;
        const double* __restrict p = P + (j0 + r) * nx;
        float* __restrict qx = QX + (j0 + r) * nx;
        auto flow = [&](size_t i) { return keep * qx[i] + er[i] * ix * (p[i] - p[i + 1]); };
        size_t i = 0;
#pragma GCC unroll 2
        for (; i + 4 < nx; i += 4)
            store4f(qx + i, narrow(keep * widen4(qx + i) + load4(er + i) * ix * (load4(p + i) - load4(p + i + 1))));
        for (; i + 1 < nx; ++i) qx[i] = static_cast<float>(flow(i));
    }
}

}  // namespace

// Rows and the columns' forward recurrence in one pass over the grid: each
// group of kRows rows is solved along x (in parallel with other groups),
// and the columns' recurrence then runs over the same rows while their h*
// is still in the cache, in row order (it is a chain down each column), on
// the left and the right half of the columns as two stages, so that two
// groups can be at it at once. q goes to cq_ (one double a node), d'
// over h* in hp_.
void Solver::sweep_rows(double dt, double keep) {
    const size_t nx = grid_.nx, ny = grid_.ny;
    const double kx = g_ * dt * dt / (2 * grid_.dx * grid_.dx), ky = g_ * dt * dt / (2 * grid_.dy * grid_.dy),
                 cx = dt / grid_.dx, cy = dt / grid_.dy, ix = grid_.dx / dt;
    const double* H = h_.data();
    const float* const* B = row_ground_.data();
    const double* F = row_flat_.data();
    const float* QY = qy_.data() + nx;
    float* QX = qx_.data() + nx;
    double* P = hp_.data();
    double* CQ = cq_.data();
    double *EL = column_state_.data(), *QP = EL + nx, *DP = QP + nx, *DN = DP + nx;
    std::fill(column_state_.begin(), column_state_.begin() + 3 * nx, 0.0);
    for (size_t c = 0; c < nx; ++c) DN[c] = lift(H[c], B[0][c]);  // row 0's lifts, in DN's first half
    const size_t gr = group_rows(nx), groups = (ny + gr - 1) / gr, half = std::min(nx, (nx / 2 + 7) / 8 * 8);
    size_t next = 0;
    // q by non-temporal stores only where the grid is beyond the caches
    // (stream_bytes()): in the cache the back pass would find it there.
    const bool stream = grid_.cells() * kBytesPerCell > stream_bytes();
    auto forward = [=](size_t g, size_t c0, size_t c1) {
        FlushSubnormals flush;
        column_forward(nx, ny, ky, H, B, F, P, CQ, EL, QP, DP, DN, g * gr, std::min(ny, (g + 1) * gr), c0, c1, stream);
    };
    tbb::parallel_pipeline(
        8,
        tbb::make_filter<void, size_t>(tbb::filter_mode::serial_in_order,
                                       [&](tbb::flow_control& fc) {
                                           if (next == groups) fc.stop();
                                           return next++;
                                       }) &
            tbb::make_filter<size_t, size_t>(tbb::filter_mode::parallel,
                                             [=, this](size_t g) {
                                                 FlushSubnormals flush;
                                                 std::vector<double>& s = scratch_.local();
                                                 s.resize(std::max(s.size(), 4 * kRows * row_stride(nx)));
                                                 (gr == kRows ? row_group<kRows> : row_group<kRows / 2>)(
                                                     nx, ny, kx, keep, cx, cy, ix, ref_, H, B, F, QY, QX, P, s.data(), g);
                                                 return g;
                                             }) &
            tbb::make_filter<size_t, size_t>(tbb::filter_mode::serial_in_order,
                                             [=](size_t g) {
                                                 forward(g, 0, half);
                                                 return g;
                                             }) &
            tbb::make_filter<size_t, void>(tbb::filter_mode::serial_in_order, [=](size_t g) { forward(g, half, nx); }));
}

// The columns' back substitution: e again from h(n-1) (in h_), d' from
// hp_, q from cq_; h(n) into hp_. Blocks of adjacent columns, in parallel;
// each block's loops run over contiguous columns and vectorise.
void Solver::sweep_columns(double dt, double keep) {
    const size_t nx = grid_.nx, ny = grid_.ny;
    const double ky = g_ * dt * dt / (2 * grid_.dy * grid_.dy), iy = grid_.dy / dt, cx = dt / grid_.dx,
                 cy = dt / grid_.dy;
    const double* H = h_.data();
    const float* const* B = row_ground_.data();
    const double* F = row_flat_.data();
    const double* CQ = cq_.data();
    const float* QX = qx_.data() + nx;
    float* QY = qy_.data() + nx;
    double* P = hp_.data();
    size_t blocks = negative_.size();
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, blocks, 1),
        [=, this](const tbb::blocked_range<size_t>& range) {
            FlushSubnormals flush;
            for (size_t blk = range.begin(); blk != range.end(); ++blk)
                negative_[blk] = column_back(nx, ny, ky, keep, cx, cy, iy, H, B, F, CQ, QX, QY, P, blk);
        },
        tbb::simple_partitioner());
}

}  // namespace fountain::wave
