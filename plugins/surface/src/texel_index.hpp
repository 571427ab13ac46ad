// Which texel of a res x res layout (FTN_CAP_WETMAP's) holds (u, v) of a
// triangle: texel_index, and the same by table for the step's loop
// (TexelLookup: twice a particle-step, the start's and the end's), whose
// clamps and diagonal fold are read from a table of the (res + 1)^2 cells
// (floor(u res), floor(v res)), u res and v res first clamped to [0, res]
// in floating point. The same texel, column and row as texel_index for
// every (u, v) with |u|, |v| below 2^31 / res and for NaN (column 0 there,
// as texel_index's integer clamp of its conversion gives), in fewer
// instructions than its integer clamps and fold.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#if (defined(__x86_64__) || defined(__i386__)) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_TEXEL_X86 1
#include <emmintrin.h>
#endif

namespace fountain::surface {

// Index of the texel of a res x res layout (FTN_CAP_WETMAP's) holding (u, v)
// of triangle t; (u, v) in the closed triangle.
// Its column a and row b in the triangle are set too (for the film laws'
// gradient: no division to find them again).
inline uint32_t texel_index(uint32_t res, uint32_t t, double u, double v, uint32_t& column, uint32_t& row) {
    int a = int(u * res), b = int(v * res);
    a = a < 0 ? 0 : (a >= int(res) ? int(res) - 1 : a);
    b = b < 0 ? 0 : (b >= int(res) ? int(res) - 1 : b);
    // On the diagonal (a + b >= res): the used texel beside it, a - 1 if
    // a > b, else b - 1. Branch-free (it is hit at random) and in int masks
    // (sign shifts): as booleans, GCC kept one in a byte on the stack and
    // read it back as an int, a load that waits for every store before it.
    const int over = (int(res) - 1 - a - b) >> 31;  // -1 on the diagonal, else 0
    const int a_big = (b - a) >> 31;                 // -1 if a > b, else 0
    a += over & a_big;
    b += over & ~a_big;
    column = uint32_t(a), row = uint32_t(b);
    return (t * res + uint32_t(b)) * res + uint32_t(a);
}
inline uint32_t texel_index(uint32_t res, uint32_t t, double u, double v) {
    uint32_t a, b;
    return texel_index(res, t, u, v, a, b);
}

// Narrow fields: res is at most 64 (wetmap.resolution's range), so an
// offset fits 16 bits and a column or row 8.
struct TexelCell {
    uint16_t offset = 0;  // row res + column
    uint8_t column = 0, row = 0;
};

// Cell (a, b) at a (res + 1) + b: texel_index's texel in triangle 0 of the
// point in that cell (its middle).
inline std::vector<TexelCell> texel_cells(uint32_t res) {
    std::vector<TexelCell> cells(size_t(res + 1) * (res + 1));
    for (uint32_t a = 0; a <= res; ++a)
        for (uint32_t b = 0; b <= res; ++b) {
            uint32_t column, row;
            const uint32_t k = texel_index(res, 0, (a + 0.5) / res, (b + 0.5) / res, column, row);
            cells[a * (res + 1) + b] = TexelCell{uint16_t(k), uint8_t(column), uint8_t(row)};
        }
    return cells;
}

// A view of one resolution's cells (the step copies it into its loop, so
// its fields stay in registers: reached through the wet map they would be
// loaded again after each of the loop's atomic stores).
struct TexelLookup {
    const TexelCell* cells = nullptr;
    double scale = 0;  // res
    uint32_t stride = 0, per_triangle = 0;  // res + 1, res^2

    // The cell's index floor(u res) stride + floor(v res), u res and v res
    // clamped first (NaN goes to 0, 1 to the cell past the last one, whose
    // entry holds the last column or row): on x86 as one pair of lanes,
    // the clamps maxpd/minpd (x > 0 ? x : 0, x < res ? x : res, NaN to the
    // second operand as the scalar form; GCC makes the scalar max a compare
    // and a blend), both truncations one cvttpd2dq and the index one
    // pmaddwd of the two 16-bit values (at most 64) with (stride, 1).
    uint32_t cell_index(double u, double v) const {
#if defined(FOUNTAIN_TEXEL_X86)
        const __m128d s = _mm_set1_pd(scale);
        const __m128d p = _mm_min_pd(_mm_max_pd(_mm_mul_pd(_mm_set_pd(v, u), s), _mm_setzero_pd()), s);
        const __m128i ab = _mm_cvttpd_epi32(p);  // (a, b, 0, 0)
        const __m128i w = _mm_packs_epi32(ab, ab);  // 16-bit a, b, 0, 0, ...
        return uint32_t(_mm_cvtsi128_si32(_mm_madd_epi16(w, _mm_cvtsi32_si128(int(stride | 1u << 16)))));
#else
        double x = u * scale, y = v * scale;
        x = x > 0 ? x : 0.0, y = y > 0 ? y : 0.0;
        x = x < scale ? x : scale, y = y < scale ? y : scale;
        return uint32_t(int(x)) * stride + uint32_t(int(y));
#endif
    }
    const TexelCell& cell(double u, double v) const { return cells[cell_index(u, v)]; }
    uint32_t operator()(uint32_t t, double u, double v, uint32_t& column, uint32_t& row) const {
        const TexelCell& c = cell(u, v);
        column = c.column, row = c.row;
        return t * per_triangle + c.offset;
    }
    uint32_t operator()(uint32_t t, double u, double v) const { return t * per_triangle + cell(u, v).offset; }
};

}  // namespace fountain::surface
