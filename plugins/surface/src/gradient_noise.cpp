#include "gradient_noise.hpp"

#include <fountain/random.h>

#include <cmath>

#if defined(__x86_64__) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_NOISE_AVX512 1
#include <immintrin.h>
#endif

namespace fountain::surface {

namespace {

constexpr uint64_t kNoiseStream = 0x5355524641434531ull;  // "SURFACE1"

// The 12 cube-edge directions, 4 repeated to fill 16 (Perlin 2002).
constexpr double kGrad[16][3] = {{1, 1, 0},  {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0}, {1, 0, 1},  {-1, 0, 1},
                                 {1, 0, -1}, {-1, 0, -1}, {0, 1, 1}, {0, -1, 1},  {0, 1, -1}, {0, -1, -1},
                                 {1, 1, 0},  {0, -1, 1}, {-1, 1, 0}, {0, -1, -1}};

#if defined(FOUNTAIN_NOISE_AVX512)
// kGrad by axis: kColumns.v[a][i] = kGrad[i][a] (batch()'s register tables).
struct Columns {
    alignas(64) double v[3][16];
};
constexpr Columns columns_of() {
    Columns c{};
    for (int a = 0; a < 3; ++a)
        for (int i = 0; i < 16; ++i) c.v[a][i] = kGrad[i][a];
    return c;
}
constexpr Columns kColumns = columns_of();
#endif

}  // namespace

#if defined(FOUNTAIN_NOISE_AVX512)
// operator()'s operations lane by lane: floor (round down), the cell's low
// 8 bits from the 64-bit integer (vcvttpd2qq: the conversion the scalar
// code compiles to, the same result for any double), the offsets and the
// fade in the same order; the hash chain on 32-bit lanes, each gather
// reading two neighbouring entries at once (4 bytes from index i), its
// first two levels from one table; per corner and component the three gradient entries (+-1, 0)
// picked by the gradient index from kGrad's columns and multiplied as the
// table rows are, summed x + y, then + z; the same 7 lerps. No FMA (the
// file is built with -ffp-contract=off), nothing reassociated.
#define FOUNTAIN_NOISE_TARGET __attribute__((target("avx2,avx512f,avx512dq"), always_inline)) static
struct NoiseLanes {
    using Lanes = double[GradientNoise::kLanes];
    // Entry i (the low byte of w) or i + 1 (its second byte) of the
    // permutation, plus `add`.
    FOUNTAIN_NOISE_TARGET __m256i first(__m256i w, __m256i add) {
        return _mm256_add_epi32(_mm256_and_si256(w, _mm256_set1_epi32(255)), add);
    }
    FOUNTAIN_NOISE_TARGET __m256i second(__m256i w, __m256i add) { return first(_mm256_srli_epi32(w, 8), add); }
    FOUNTAIN_NOISE_TARGET __m512d lerp(__m512d t, __m512d a, __m512d b) {
        return _mm512_add_pd(a, _mm512_mul_pd(t, _mm512_sub_pd(b, a)));
    }
    // Corner k's component c (gradient index at bit `shift` of `pair`): the
    // gradient's entries dotted with the corner's offsets (x + y, then + z).
    FOUNTAIN_NOISE_TARGET __m512d corner(const __m512d (&column)[3][2], __m512i pair, int shift, __m512d ox,
                                         __m512d oy, __m512d oz) {
        const __m512i i = _mm512_srli_epi64(pair, shift);  // permutex2var reads the index's low 4 bits only
        const __m512d gx = _mm512_permutex2var_pd(column[0][0], i, column[0][1]);
        const __m512d gy = _mm512_permutex2var_pd(column[1][0], i, column[1][1]);
        const __m512d gz = _mm512_permutex2var_pd(column[2][0], i, column[2][1]);
        return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(gx, ox), _mm512_mul_pd(gy, oy)), _mm512_mul_pd(gz, oz));
    }

    __attribute__((target("avx2,avx512f,avx512dq"))) static void avx512(const GradientNoise& g, const Lanes (&q)[3],
                                                                       Lanes (&n)[3]) {
        static_assert(GradientNoise::kLanes == 8);
        const __m512d one = _mm512_set1_pd(1.0);
        __m512d o0[3], o1[3], f[3];  // per axis: offset from the cell's low and high corner, fade
        __m256i cell[3];
        for (int a = 0; a < 3; ++a) {
            const __m512d p = _mm512_loadu_pd(q[a]);
            const __m512d fl = _mm512_roundscale_pd(p, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
            cell[a] = _mm512_cvtepi64_epi32(_mm512_and_si512(_mm512_cvttpd_epi64(fl), _mm512_set1_epi64(255)));
            const __m512d t = _mm512_sub_pd(p, fl);
            o0[a] = t, o1[a] = _mm512_sub_pd(t, one);
            // t * t * t * (t * (t * 6 - 15) + 10)
            const __m512d t3 = _mm512_mul_pd(_mm512_mul_pd(t, t), t);
            const __m512d in = _mm512_mul_pd(t, _mm512_sub_pd(_mm512_mul_pd(t, _mm512_set1_pd(6)), _mm512_set1_pd(15)));
            f[a] = _mm512_mul_pd(t3, _mm512_add_pd(in, _mm512_set1_pd(10)));
        }
        // The hash: P[A] and P[A + 1] (A = P[X] + Y) from one 4-byte gather
        // in levels_, P[B] and P[B + 1] (B = P[X + 1] + Y) from the next row.
        const int* levels = reinterpret_cast<const int*>(g.levels_.data());
        static_assert(GradientNoise::kRow == 256 + 4);
        const __m256i at = _mm256_add_epi32(
            _mm256_add_epi32(_mm256_slli_epi32(cell[0], 8), _mm256_slli_epi32(cell[0], 2)), cell[1]);
        const __m256i pa = _mm256_i32gather_epi32(levels, at, 1);
        const __m256i pb = _mm256_i32gather_epi32(levels + GradientNoise::kRow / 4, at, 1);
        // Corners k and k + 4 (z low, z high) from one entry of pairs_: k = 0
        // at AA, 1 at BA, 2 at AB, 3 at BB.
        const long long* pairs = reinterpret_cast<const long long*>(g.pairs_.data());
        const __m512i pair[4] = {_mm512_i32gather_epi64(first(pa, cell[2]), pairs, 8),
                                 _mm512_i32gather_epi64(first(pb, cell[2]), pairs, 8),
                                 _mm512_i32gather_epi64(second(pa, cell[2]), pairs, 8),
                                 _mm512_i32gather_epi64(second(pb, cell[2]), pairs, 8)};
        // kGrad's columns as two registers each (indices 0-7 and 8-15).
        __m512d column[3][2];
        for (int a = 0; a < 3; ++a)
            column[a][0] = _mm512_load_pd(kColumns.v[a]), column[a][1] = _mm512_load_pd(kColumns.v[a] + 8);
        for (int c = 0; c < 3; ++c) {
            __m512d v[8];
            for (int k = 0; k < 8; ++k)
                v[k] = corner(column, pair[k & 3], (k & 4 ? 12 : 0) + 4 * c, k & 1 ? o1[0] : o0[0], k & 2 ? o1[1] : o0[1],
                              k & 4 ? o1[2] : o0[2]);
            const __m512d z0 = lerp(f[1], lerp(f[0], v[0], v[1]), lerp(f[0], v[2], v[3]));
            const __m512d z1 = lerp(f[1], lerp(f[0], v[4], v[5]), lerp(f[0], v[6], v[7]));
            _mm512_storeu_pd(n[c], lerp(f[2], z0, z1));
        }
    }
};
#undef FOUNTAIN_NOISE_TARGET
#endif

GradientNoise::GradientNoise(uint64_t seed) {
    std::array<uint8_t, 256> p;
    for (int i = 0; i < 256; ++i) p[i] = uint8_t(i);
    for (int i = 255; i > 0; --i) {  // Fisher-Yates with the counter RNG
        int j = int(ftn_random_u64(seed, kNoiseStream, 0, 0, uint64_t(i)) % uint64_t(i + 1));
        std::swap(p[i], p[j]);
    }
    for (int i = 0; i < 512; ++i) perm_[i] = p[i & 255];
    // Component c of corner hash h uses gradient kGrad[perm[(h + 85 c) & 255] & 15].
    for (int h = 0; h < 256; ++h)
        for (int a = 0; a < 3; ++a) {
            rows_[h][a] = {0, 0, 0, 0};
            for (int c = 0; c < 3; ++c) rows_[h][a][c] = kGrad[perm_[(h + 85 * c) & 255] & 15][a];
        }
    for (int x = 0; x <= 256; ++x)
        for (int y = 0; y < kRow; ++y) levels_[x * kRow + y] = y <= 256 ? perm_[perm_[x] + y] : 0;
    auto index = [&](int h, int c) { return uint64_t(perm_[(h + 85 * c) & 255] & 15); };
    for (int i = 0; i < 511; ++i) {
        pairs_[i] = 0;
        for (int c = 0; c < 3; ++c) pairs_[i] |= index(perm_[i], c) << (4 * c) | index(perm_[i + 1], c) << (12 + 4 * c);
    }
    pairs_[511] = 0;  // never read (a hash input is at most 510)
#if defined(FOUNTAIN_NOISE_AVX512)
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) batch_ = &NoiseLanes::avx512;
#endif
}

}  // namespace fountain::surface
