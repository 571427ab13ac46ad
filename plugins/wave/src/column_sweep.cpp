// The columns' sweep: the forward recurrence down each block of columns
// (run right after the rows of a group, solver.cpp's sweep_rows) and the
// back substitution, which also moves the y flows and sets the surface.
#include "sweep_lines.hpp"
#include "sweep_vectors.hpp"

#include <algorithm>
#include <fstream>
#include <string>
#include <type_traits>

namespace fountain::wave::sweep {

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

// The columns' forward recurrence over rows j0..j1-1 of columns c0..c1-1,
// right after the row sweep of those rows (their h* still in the cache):
// row j's face to row j + 1 (none past the last row), q into CQ and d'
// over the RHS in P. The recurrence state of each column (EL, QP, DP and
// DN, the lifts of rows) carries over from the rows before. DN holds two
// rows of lifts: row j's at DN + (j % 2) nx, so that the lifts of row j + 1
// go straight to the other half, which row j + 1 then reads as its own (no
// copy a node). Chunks of kCols columns keep that state in L1 across the rows.
FOUNTAIN_WAVE_CLONES void column_forward(size_t nx, size_t ny, double ky, const double* __restrict H,
                                         const float* const* __restrict B, const double* __restrict F,
                                         double* __restrict P, double* __restrict CQ, double* __restrict EL,
                                         double* __restrict QP, double* __restrict DP, double* __restrict DN,
                                         size_t j0, size_t j1, size_t c0, size_t c1, bool stream) {
    for (size_t a = c0; a < c1; a += kCols) {
        const size_t b = std::min(c1, a + kCols);
        // Per piece: is a lift of row j not > 0? From DN for the first
        // row, then from the row before's lifts of its row j + 1.
        int64_t dry_row[kCols / kPiece];
        const double* __restrict first = DN + (j0 % 2) * nx;
        for (size_t s = a; s < b; s += kPiece) {
            dry_row[(s - a) / kPiece] = 0;
            for (size_t c = s; c < std::min(b, s + kPiece); ++c) dry_row[(s - a) / kPiece] |= !(first[c] > 0);
        }
        for (size_t j = j0; j < j1; ++j) {
            const size_t o0 = j * nx, o1 = j + 1 < ny ? o0 + nx : o0;
            const double open = j + 1 < ny ? 1.0 : 0.0;
            const float* __restrict b1 = B[j + 1 < ny ? j + 1 : j];
            const double f1 = F[j + 1 < ny ? j + 1 : j];
            const double* __restrict dj = DN + (j % 2) * nx;  // lifts of row j
            double* __restrict dn = DN + ((j + 1) % 2) * nx;  // of row j + 1
            for (size_t s = a; s < b; s += kPiece) {
                const size_t e1 = std::min(b, s + kPiece);
                // The piece's lifts of row j + 1 first, and whether both
                // rows' lifts are all > 0 (wet, so inside the mask) below
                // the last row: then every face is open, open face() is
                // ky (d_j + d_{j+1}), without its compares.
                const int64_t dry_next = lifts(H + o1, b1, f1, dn, s, e1);
                const int64_t dry = (j + 1 < ny ? 0 : 1) | dry_next | dry_row[(s - a) / kPiece];
                dry_row[(s - a) / kPiece] = dry_next;
                auto piece = [&](auto wet) {
#pragma GCC unroll 2
                    for (size_t c = s; c < e1; ++c) {
                        const double elc = EL[c], d0 = dj[c], d1 = dn[c];
                        double er;
                        if constexpr (decltype(wet)::value)
                            er = ky * (d0 + d1);
                        else
                            er = open * face(ky, H[o0 + c], d0, H[o1 + c], d1);
                        const double m = 1 / (1 + elc + er - elc * QP[c]);
                        QP[c] = er * m;
                        DP[c] = (P[o0 + c] + elc * DP[c]) * m;
                        P[o0 + c] = DP[c];
                        EL[c] = er;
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
// the same values without face()'s compares and the wall's selection,
// four columns a turn, the flows widened and narrowed four at a time
// (widen4(), sweep_vectors.hpp), and a flat row above (fu its ground, else
// NaN) tested against fu itself, the same number as its floats bu.
template <bool kWet>
[[gnu::always_inline]] inline int64_t back_piece(size_t s, size_t e1, double ky, double keep, double cx, double cy, double iy,
                          const double* __restrict h, const double* __restrict d, const double* __restrict hu,
                          const double* __restrict du, const double* __restrict p, const double* __restrict q,
                          double* __restrict x, float* __restrict qy, const float* __restrict qyu,
                          const float* __restrict qx, const float* __restrict bu, double fu, double* __restrict pu) {
    int64_t below = 0;  // 64 bits, as wide as a lane of doubles: no packing
    size_t c = s;
    if constexpr (kWet) {
        v4l under = {};
        auto run = [&](auto flat) {
#pragma GCC unroll 2
            for (; c + 4 <= e1; c += 4) {
                const v4d e = ky * (load4(d + c) + load4(du + c)), above = load4(x + c);
                const v4d xn = load4(p + c) + load4(q + c) * above;
                store4(x + c, xn);
                const v4f qn = narrow(keep * widen4(qy + c) + e * iy * (xn - above));
                const v4d hn =
                    load4(hu + c) - (cx * (widen4(qx + c) - widen4(qx + c - 1)) + cy * (widen4(qyu + c) - widen(qn)));
                store4(pu + c, hn);
                if constexpr (decltype(flat)::value)
                    under |= hn - fu < 0.0;
                else
                    under |= hn - widen4(bu + c) < 0.0;
                store4f(qy + c, qn);
            }
        };
        if (fu == fu)
            run(std::true_type{});
        else
            run(std::false_type{});
        below = under[0] | under[1] | under[2] | under[3];
    }
    for (; c < e1; ++c) {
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
            if (j >= kAhead) {  // unrolled: the loops' count and jump were as many as the fetches
#pragma GCC unroll 8
                for (size_t c = s; c < e1; c += 8) {
                    __builtin_prefetch(H + f + c), __builtin_prefetch(CQ + f + c);
                    __builtin_prefetch(P + f + c, 1);
                }
#pragma GCC unroll 4
                for (size_t c = s; c < e1; c += 16) {
                    __builtin_prefetch(B[j - kAhead] + i0 + c), __builtin_prefetch(QY + f + c, 1);
                    __builtin_prefetch(QX + f + nx + c);
                }
            }
            const int64_t dry = lifts(H + o, bj, F[j], dn, s, e1);  // the piece's lifts first
            if (!dry && wet_above[s / kPiece])
                negative |= back_piece<true>(s, e1, ky, keep, cx, cy, iy, H + o, dn, H + ou, du, P + o, CQ + o, x,
                                             QY + o, QY + ou, QX + ou, B[j + 1] + i0, F[j + 1], P + ou);
            else
                negative |= back_piece<false>(s, e1, ky, keep, cx, cy, iy, H + o, dn, H + ou, du, P + o, CQ + o, x,
                                              QY + o, QY + ou, QX + ou, B[j + 1] + i0, F[j + 1], P + ou);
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

}  // namespace fountain::wave::sweep
