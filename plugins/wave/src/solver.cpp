#include "solver.hpp"
#include "sweep_vectors.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <type_traits>

namespace fountain::wave {
namespace {

constexpr size_t kFlatValues = 4;  // flat floors read from a shared row, see the constructor

// Lines solved together: the Thomas recurrence is a serial chain per line,
// so several independent lines are interleaved to keep the FPU busy. Rows
// go in groups of kRows; columns in blocks of adjacent columns, so each
// step of the recurrence reads contiguous memory (and vectorises).
constexpr size_t kRows = 16;  // most rows in a group
constexpr size_t kCols = 512;  // columns whose forward recurrence state stays in L1 together
constexpr size_t kBlock = 2048;  // widest column block of the back pass
// Grids whose state passes this (the largest caches of users' machines,
// 64 MiB), or the last-level cache where that is less (stream_bytes()),
// store the columns' q around the caches, see stream_copy().
constexpr size_t kStreamBytes = size_t(64) << 20;
constexpr size_t kAhead = 2;   // rows a column block fetches ahead
// Columns of a row fetched ahead at once; and the nodes of a piece whose
// lifts the sweeps test together: where all are > 0 the piece's faces are
// all open and take the short form of face().
constexpr size_t kPiece = 64;
// Row scratch stride: one cache line more than the padded row, so that the
// sixteen rows of E and R that the forward pass reads together fall in
// different L1 sets (at a multiple of 4 KiB they share one and thrash it).
inline size_t row_stride(size_t nx) { return ((nx + 3) & ~size_t(3)) + 8; }
// Column block width of the back pass: wide blocks visit each row's memory
// in long runs, which the hardware prefetches and memory serves at its
// streaming rate (a 512-column block's row is a 4 KiB run at a new page:
// 11% slower at 4096^2 on one thread than 2048 columns), but an even number
// of blocks (at least two where the grid allows), for two threads, each at
// least 256 columns. Each column's arithmetic is the same for any width,
// so results do not depend on it.
inline size_t column_width(size_t nx) {
    size_t blocks = std::max<size_t>(2, (nx + kBlock - 1) / kBlock);
    blocks += blocks % 2;
    return std::clamp<size_t>(((nx + blocks - 1) / blocks + 7) & ~size_t(7), 256, kBlock);
}
// Rows in a group: 16 (four vectors of four rows in flight hide the
// division's latency), or 8 on wide grids, where sixteen rows of scratch
// (32 bytes a node) would not stay in a core's L2 (2 MiB and less). Each
// row's arithmetic is the same for any group size.
inline size_t group_rows(size_t nx) { return 4 * kRows * row_stride(nx) * sizeof(double) <= (size_t(1) << 20) ? kRows : kRows / 2; }

// The bytes of the last-level cache of cpu0 (Linux: its highest cache
// level in sysfs, a size such as "32768K"), 0 where that is not known.
size_t last_level_cache() {
    size_t top = 0, bytes = 0;
    for (int i = 0; i < 8; ++i) {
        const std::string dir = "/sys/devices/system/cpu/cpu0/cache/index" + std::to_string(i) + "/";
        std::ifstream level(dir + "level"), size(dir + "size");
        size_t l = 0, kib = 0;
        char unit = 0;
        if ((level >> l) && (size >> kib >> unit) && unit == 'K' && l > top) top = l, bytes = kib << 10;
    }
    return bytes;
}
// Where the state passes the last-level cache, the back pass finds q in
// memory whatever the forward pass does, so q goes around the caches (on
// the AMD EPYC of bench/RESULTS.md, 32 MiB: 7% at 1024^2 on one thread).
size_t stream_bytes() {
    static const size_t bytes = [] {
        const size_t llc = last_level_cache();
        return llc > 0 ? std::min(kStreamBytes, llc) : kStreamBytes;
    }();
    return bytes;
}

// Both written without branches so the line loops vectorise.

// Height of the surface over the sweeps' ground, h - bf: the depth where
// it is > 0, and NaN outside the mask, where bf is NaN (the constructor),
// so that the sweeps read no mask: NaN compares false and selects 0.
inline double lift(double h, float b) { return h - static_cast<double>(b); }
inline double wet(double r) { return r > 0 ? r : 0.0; }

// The lifts of a row's nodes [s, e) into d, h - bf; returns whether one is
// not > 0 (dry, or NaN: outside the mask), 64 bits wide as a double's lane
// (no packing in the reduction). flat: the row's ground where it is one
// number (a flat floor, Solver::row_flat_), else NaN: then the row's own
// floats b are read and converted, else that number, the same lifts.
[[gnu::always_inline]] inline int64_t lifts(const double* __restrict h, const float* __restrict b, double flat,
                                            double* __restrict d, size_t s, size_t e) {
    int64_t dry = 0;
    if (flat == flat)
        for (size_t i = s; i < e; ++i) d[i] = h[i] - flat, dry |= !(d[i] > 0);
    else
        for (size_t i = s; i < e; ++i) d[i] = lift(h[i], b[i]), dry |= !(d[i] > 0);
    return dry;
}

// e across the face between nodes a and b from their surfaces and lifts:
// k (d_a + d_b), or 0 if walled (a node outside the mask, a NaN lift) or
// if the upstream node is dry. The upstream node is the one with the
// higher surface (if level, either that is wet). Written as selections
// without branches so the line loops vectorise (GCC needs
// -fno-trapping-math for it, see CMakeLists.txt).
inline double face(double k, double ha, double ra, double hb, double rb) {
    const bool inside = (ra == ra) & (rb == rb);
    const bool up_wet = ((ha >= hb) & (ra > 0)) | ((hb >= ha) & (rb > 0));
    return inside & up_wet ? k * (wet(ra) + wet(rb)) : 0.0;
}

}  // namespace

Solver::Solver(const Grid& grid, std::vector<double> ground, std::vector<uint8_t> mask, double gravity,
               double level)
    : grid_(grid), g_(gravity), ref_(level), b_(ground.begin(), ground.end()), m_(mask.begin(), mask.end()) {
    for (uint8_t& m : m_) m = m ? 1 : 0;  // 0/1, as the line loops assume
    h_.resize(grid_.cells());
    for (size_t c = 0; c < h_.size(); ++c) h_[c] = m_[c] ? std::max(level, b_[c]) : b_[c];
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
    column_state_.resize(4 * grid_.nx);
}

void Solver::set_surface(const double* h) {
    for (size_t c = 0; c < h_.size(); ++c) h_[c] = m_[c] ? h[c] : b_[c];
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

// On x86 the kernels are built for AVX-512, AVX2 and the baseline, and the
// loader picks the widest the CPU has; elsewhere (or with
// FOUNTAIN_PORTABLE_KERNELS) once, for the target. Same bits either way.
#if (defined(__x86_64__) || defined(__i386__)) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_WAVE_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define FOUNTAIN_WAVE_CLONES
#endif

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
            else
                for (size_t i = s; i < e1; ++i) er[i] = kx * (d[i] + d[i + 1]);
        }
        for (size_t i = 0; i < nx; ++i) rr[i] = rhs(i);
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
    // 5. The x flows from the solution: Q' = k Q + e dx/dt (h*_i - h*_{i+1})
    // (the last face of a row stays 0).
    for (size_t r = 0; r < rows; ++r) {
        const double* __restrict er = E + r * ls;
        const double* __restrict p = P + (j0 + r) * nx;
        float* __restrict qx = QX + (j0 + r) * nx;
        for (size_t i = 0; i + 1 < nx; ++i) qx[i] = static_cast<float>(keep * qx[i] + er[i] * ix * (p[i] - p[i + 1]));
    }
}

// The columns' forward recurrence over rows j0..j1-1 of columns c0..c1-1,
// right after the row sweep of those rows (their h* still in the cache):
// row j's face to row j + 1 (none past the last row), q into CQ and d'
// over the RHS in P. The recurrence state of each column (EL, QP, DP and
// DN, the lift of the row to come) carries over from the rows before.
// Chunks of kCols columns keep that state in L1 across the rows.
FOUNTAIN_WAVE_CLONES void column_forward(size_t nx, size_t ny, double ky, const double* __restrict H,
                                         const float* const* __restrict B, const double* __restrict F,
                                         double* __restrict P, double* __restrict CQ, double* __restrict EL,
                                         double* __restrict QP, double* __restrict DP, double* __restrict DN,
                                         size_t j0, size_t j1, size_t c0, size_t c1, bool stream) {
    for (size_t a = c0; a < c1; a += kCols) {
        const size_t b = std::min(c1, a + kCols);
        // Per piece: is a lift of row j (DN) not > 0? From DN for the first
        // row, then from the row before's lifts of its row j + 1.
        int64_t dry_row[kCols / kPiece];
        for (size_t s = a; s < b; s += kPiece) {
            dry_row[(s - a) / kPiece] = 0;
            for (size_t c = s; c < std::min(b, s + kPiece); ++c) dry_row[(s - a) / kPiece] |= !(DN[c] > 0);
        }
        for (size_t j = j0; j < j1; ++j) {
            const size_t o0 = j * nx, o1 = j + 1 < ny ? o0 + nx : o0;
            const double open = j + 1 < ny ? 1.0 : 0.0;
            const float* __restrict b1 = B[j + 1 < ny ? j + 1 : j];
            const double f1 = F[j + 1 < ny ? j + 1 : j];
            alignas(64) double dn[kPiece];  // lift of row j + 1 over a piece
            for (size_t s = a; s < b; s += kPiece) {
                const size_t e1 = std::min(b, s + kPiece);
                // The piece's lifts of row j + 1 first, and whether both
                // rows' lifts are all > 0 (wet, so inside the mask) below
                // the last row: then every face is open, open face() is
                // ky (d_j + d_{j+1}), without its compares.
                const int64_t dry_next = lifts(H + o1 + s, b1 + s, f1, dn, 0, e1 - s);
                const int64_t dry = (j + 1 < ny ? 0 : 1) | dry_next | dry_row[(s - a) / kPiece];
                dry_row[(s - a) / kPiece] = dry_next;
                auto piece = [&](auto wet) {
                    for (size_t c = s; c < e1; ++c) {
                        const double elc = EL[c], d0 = DN[c], d1 = dn[c - s];
                        double er;
                        if constexpr (decltype(wet)::value)
                            er = ky * (d0 + d1);
                        else
                            er = open * face(ky, H[o0 + c], d0, H[o1 + c], d1);
                        const double m = 1 / (1 + elc + er - elc * QP[c]);
                        QP[c] = er * m;
                        DP[c] = (P[o0 + c] + elc * DP[c]) * m;
                        P[o0 + c] = DP[c];
                        EL[c] = er, DN[c] = d1;
                    }
                };
                if (dry)
                    piece(std::false_type{});
                else
                    piece(std::true_type{});
            }
            if (stream)
                stream_copy(QP + a, QP + b, CQ + o0 + a);
            else
                std::copy(QP + a, QP + b, CQ + o0 + a);
        }
    }
    stream_fence();
}

// Surface at n of a node: h(n-1) less the net outflow of its four faces
// (qx[-1] of a row's first node is the row before's last face, always 0).
inline double flux(double cx, double cy, double h, const float* qx, double qy_above, double qy_below) {
    return h - (cx * (double(qx[0]) - double(qx[-1])) + cy * (qy_above - qy_below));
}

// One row's piece [s, e1) of the back pass (column_back): x of row j over
// its d' (p) and q, the y flows qy of its faces to the row above, and the
// surface of the row above (pu) from its four flows; returns whether a node
// there went below bf. h, d: h(n-1) and lift of row j; hu, du, qyu, qx,
// bu: of the row above. Where both rows are all wet (kWet) every face is
// open, e = ky (d_j + d_{j+1}) as face() gives it, and no node is walled:
// the same values without face()'s compares and the wall's selection.
template <bool kWet>
[[gnu::always_inline]] inline int64_t back_piece(size_t s, size_t e1, double ky, double keep, double cx, double cy, double iy,
                          const double* __restrict h, const double* __restrict d, const double* __restrict hu,
                          const double* __restrict du, const double* __restrict p, const double* __restrict q,
                          double* __restrict x, float* __restrict qy, const float* __restrict qyu,
                          const float* __restrict qx, const float* __restrict bu, double* __restrict pu) {
    int64_t below = 0;  // 64 bits, as wide as a lane of doubles: no packing
    for (size_t c = s; c < e1; ++c) {
        const double e = kWet ? ky * (d[c] + du[c]) : face(ky, h[c], d[c], hu[c], du[c]);
        const double above = x[c];
        x[c] = p[c] + q[c] * x[c];
        const float qn = static_cast<float>(keep * qy[c] + e * iy * (x[c] - above));
        // The row above is complete: both its y faces are known.
        const double hn = flux(cx, cy, hu[c], qx + c, qyu[c], qn);
        pu[c] = kWet || du[c] == du[c] ? hn : hu[c];  // outside the mask the ground stays, exactly
        below |= lift(pu[c], bu[c]) < 0;  // below bf: perhaps below b (NaN outside: no)
        qy[c] = qn;
    }
    return below;
}

// The back substitution of one block of up to column_width(nx) adjacent
// columns, top row down, over q (CQ) and d' (P); returns whether a node of
// the block went below (the float) ground. The y flows of the block's faces
// are updated in place from the solution: Q' = k Q + e dy/dt (x_j - x_{j+1}).
// The surface then comes from the stored flows, h(n) = h(n-1) - dt div Q'
// (the solve's own h(n) up to the flows' rounding to float), so that what
// the flows say moved is what moved: volume goes from node to node exactly
// and the outflow limit works on the same numbers. A row is done once the
// face below it is known, one row after its own.
FOUNTAIN_WAVE_CLONES bool column_back(size_t nx, size_t ny, double ky, double keep, double cx, double cy, double iy,
                                      const double* __restrict H, const float* const* __restrict B,
                                      const double* __restrict F,
                                      const double* __restrict CQ,
                                      const float* __restrict QX, float* __restrict QY, double* __restrict P,
                                      size_t blk) {
    const size_t cw = column_width(nx), i0 = blk * cw, w = std::min(cw, nx - i0);
    // The face to the row above is worked out again from h(n-1) (the same e
    // as the forward pass: the same operations on the same values), cheaper
    // than storing it. The lifts of the row at hand (dn) and of the row
    // above (du), two buffers that swap roles from row to row.
    alignas(64) double x[kBlock], row_lifts[2][kBlock];
    double *dn = row_lifts[0], *du = row_lifts[1];
    // Per piece of kPiece columns: were all lifts of the row above > 0?
    // (Wet, so also inside the mask: NaN is not > 0.)
    bool wet_above[kBlock / kPiece];
    int64_t negative = 0;  // a node went below bf (NaN outside the mask never counts)
    {  // the top row: no face above
        const size_t o = (ny - 1) * nx + i0;
        for (size_t c = 0; c < w; ++c) {
            du[c] = lift(H[o + c], B[ny - 1][i0 + c]);
            x[c] = P[o + c];
            QY[o + c] = static_cast<float>(keep * QY[o + c]);
        }
        for (size_t s = 0; s < w; s += kPiece)
            wet_above[s / kPiece] = std::all_of(du + s, du + std::min(w, s + kPiece), [](double d) { return d > 0; });
    }
    for (size_t j = ny - 1; j-- > 0;) {
        const size_t o = j * nx + i0, ou = o + nx;
        const float* __restrict bj = B[j] + i0;
        // The rows kAhead down are fetched ahead: each row of the block is a
        // short run at a new page, where the hardware's prefetch has not yet
        // seen a stream (grids beyond the cache). A piece of kPiece columns
        // at a time, between the pieces' arithmetic: a whole row's lines at
        // once would fill the core's miss buffers and stall it.
        const size_t f = o - kAhead * nx;
        for (size_t s = 0; s < w; s += kPiece) {
            const size_t e1 = std::min(w, s + kPiece);
            if (j >= kAhead) {
                for (size_t c = s; c < e1; c += 8) {
                    __builtin_prefetch(H + f + c), __builtin_prefetch(CQ + f + c);
                    __builtin_prefetch(P + f + c, 1);
                }
                for (size_t c = s; c < e1; c += 16) {
                    __builtin_prefetch(B[j - kAhead] + i0 + c), __builtin_prefetch(QY + f + c, 1);
                    __builtin_prefetch(QX + f + nx + c);
                }
            }
            const int64_t dry = lifts(H + o, bj, F[j], dn, s, e1);  // the piece's lifts first
            if (!dry && wet_above[s / kPiece])
                negative |= back_piece<true>(s, e1, ky, keep, cx, cy, iy, H + o, dn, H + ou, du, P + o, CQ + o, x,
                                             QY + o, QY + ou, QX + ou, B[j + 1] + i0, P + ou);
            else
                negative |= back_piece<false>(s, e1, ky, keep, cx, cy, iy, H + o, dn, H + ou, du, P + o, CQ + o, x,
                                              QY + o, QY + ou, QX + ou, B[j + 1] + i0, P + ou);
            wet_above[s / kPiece] = !dry;
        }
        std::swap(dn, du);
    }
    for (size_t c = 0; c < w; ++c) {  // row 0: the face below is the grid's edge
        const double hn = du[c] == du[c] ? flux(cx, cy, H[i0 + c], QX + i0 + c, QY[i0 + c], 0.0) : H[i0 + c];
        P[i0 + c] = hn;
        negative |= lift(hn, B[0][i0 + c]) < 0;
    }
    return negative != 0;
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
    for (size_t c = 0; c < nx; ++c) DN[c] = lift(H[c], B[0][c]);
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
