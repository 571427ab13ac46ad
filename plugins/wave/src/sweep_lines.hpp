// The grid lines' layout and arithmetic that the two sweeps share: the
// rows' kernel (solver.cpp) and the columns' (column_sweep.cpp). Both files
// are built with -fno-trapping-math and -ffp-contract=off (CMakeLists.txt),
// so these inline functions give the same values in either.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace fountain::wave::sweep {

// On x86 the kernels are built for AVX-512, AVX2 and the baseline, and the
// loader picks the widest the CPU has; elsewhere (or with
// FOUNTAIN_PORTABLE_KERNELS) once, for the target. Same bits either way.
#if (defined(__x86_64__) || defined(__i386__)) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_WAVE_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define FOUNTAIN_WAVE_CLONES
#endif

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

// Both written without branches so the line loops vectorise.

// Height of the surface over the sweeps' ground, h - bf: the depth where
// it is > 0, and NaN outside the mask, where bf is NaN (the constructor),
// so that the sweeps read no mask: NaN compares false and selects 0.
inline double lift(double h, float b) { return h - static_cast<double>(b); }
inline double wet(double r) { return r > 0 ? r : 0.0; }

// The lifts of a row's nodes [s, e) into d, h - bf; returns whether one is
// not > 0 (dry, or NaN: outside the mask), 64 bits wide as a double's lane
// (no packing in the reduction; -1 where one is). flat: the row's ground
// where it is one number (a flat floor, Solver::row_flat_), else NaN: then
// the row's own floats b are read and converted, else that number, the
// same lifts.
[[gnu::always_inline]] inline int64_t lifts(const double* __restrict h, const float* __restrict b, double flat,
                                            double* __restrict d, size_t s, size_t e) {
    // dry as 0 or -1, a compare's own lanes (0 or 1 would take an AND a
    // vector); two vectors a turn (#pragma GCC unroll 2: the loop's count
    // and jump were a third of its instructions).
    int64_t dry = 0;
    if (flat == flat) {
#pragma GCC unroll 2
        for (size_t i = s; i < e; ++i) d[i] = h[i] - flat, dry |= -int64_t(!(d[i] > 0));
    } else {
#pragma GCC unroll 2
        for (size_t i = s; i < e; ++i) d[i] = lift(h[i], b[i]), dry |= -int64_t(!(d[i] > 0));
    }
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

// The columns' kernels (column_sweep.cpp).

// State bytes past which q goes around the caches (stream_copy()).
size_t stream_bytes();
void column_forward(size_t nx, size_t ny, double ky, const double* __restrict H, const float* const* __restrict B,
                    const double* __restrict F, double* __restrict P, double* __restrict CQ, double* __restrict EL,
                    double* __restrict QP, double* __restrict DP, double* __restrict DN, size_t j0, size_t j1,
                    size_t c0, size_t c1, bool stream);
bool column_back(size_t nx, size_t ny, double ky, double keep, double cx, double cy, double iy, const double* __restrict H,
                 const float* const* __restrict B, const double* __restrict F, const double* __restrict CQ,
                 const float* __restrict QX, float* __restrict QY, double* __restrict P, size_t blk);

}  // namespace fountain::wave::sweep
