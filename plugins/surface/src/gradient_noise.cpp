#include "gradient_noise.hpp"

#include <fountain/random.h>

#include <cmath>

#if defined(__x86_64__) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_NOISE_AVX512 1
#define FOUNTAIN_NOISE_TARGETS "avx2,avx512f,avx512vl,avx512dq"
#include <immintrin.h>
#endif

namespace fountain::surface {

namespace {

constexpr uint64_t kNoiseStream = 0x5355524641434531ull;  // "SURFACE1"

// The 12 cube-edge directions, 4 repeated to fill 16 (Perlin 2002).
constexpr double kGrad[16][3] = {{1, 1, 0},  {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0}, {1, 0, 1},  {-1, 0, 1},
                                 {1, 0, -1}, {-1, 0, -1}, {0, 1, 1}, {0, -1, 1},  {0, 1, -1}, {0, -1, -1},
                                 {1, 1, 0},  {0, -1, 1}, {-1, 1, 0}, {0, -1, -1}};


}  // namespace

#if defined(FOUNTAIN_NOISE_AVX512)
// operator()'s operations lane by lane, on 256-bit registers (4 points a
// register, the batch's two halves side by side; 512-bit arithmetic would
// lower the core's clock for the whole step): floor (round down), the
// cell's low 8 bits from the 64-bit integer (vcvttpd2qq: the conversion the
// scalar code compiles to, the same result for any double), the offsets and
// the fade in the same order; the hash chain on 32-bit lanes, each gather
// reading two neighbouring entries at once (4 bytes from index i), its
// first two levels from one table; per corner, component and axis the
// gradient entry (+1, -1, 0) picked by its 2-bit code from a 4-entry
// register table and multiplied with the offset as the table rows are,
// summed x + y, then + z; the same 7 lerps. No FMA (the file is built
// with -ffp-contract=off), nothing reassociated.
#define FOUNTAIN_NOISE_TARGET __attribute__((target(FOUNTAIN_NOISE_TARGETS), always_inline)) static
struct NoiseLanes {
    using Lanes = double[GradientNoise::kLanes];
    static constexpr int kHalf = GradientNoise::kLanes / 2;  // points a register
    // Entry i (the low byte of w) or i + 1 (its second byte) of a byte
    // table read 4 bytes at a time, plus `add`.
    FOUNTAIN_NOISE_TARGET __m128i first(__m128i w, __m128i add) {
        return _mm_add_epi32(_mm_and_si128(w, _mm_set1_epi32(255)), add);
    }
    FOUNTAIN_NOISE_TARGET __m128i second(__m128i w, __m128i add) { return first(_mm_srli_epi32(w, 8), add); }
    FOUNTAIN_NOISE_TARGET __m256d lerp(__m256d t, __m256d a, __m256d b) {
        return _mm256_add_pd(a, _mm256_mul_pd(t, _mm256_sub_pd(b, a)));
    }
    // The gradient entry whose 2-bit code sits at bit `shift` of `codes`.
    FOUNTAIN_NOISE_TARGET __m256d entry(__m256i codes, int shift) {
        const __m256d values = _mm256_setr_pd(1.0, -1.0, 0.0, 0.0);
        return _mm256_permutexvar_pd(_mm256_srli_epi64(codes, shift), values);  // reads the low 2 bits only
    }
    // Corner k's component c: its gradient dotted with the corner's offsets.
    FOUNTAIN_NOISE_TARGET __m256d corner(__m256i codes, int shift, __m256d ox, __m256d oy, __m256d oz) {
        const __m256d x = _mm256_mul_pd(entry(codes, shift), ox), y = _mm256_mul_pd(entry(codes, shift + 2), oy);
        return _mm256_add_pd(_mm256_add_pd(x, y), _mm256_mul_pd(entry(codes, shift + 4), oz));
    }

    FOUNTAIN_NOISE_TARGET void half(const GradientNoise& g, const Lanes (&q)[3], Lanes (&n)[3], int at) {
        const __m256d one = _mm256_set1_pd(1.0);
        __m256d o0[3], o1[3], f[3];  // per axis: offset from the cell's low and high corner, fade
        __m128i cell[3];
        for (int a = 0; a < 3; ++a) {
            const __m256d p = _mm256_loadu_pd(q[a] + at);
            const __m256d fl = _mm256_round_pd(p, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
            cell[a] = _mm256_cvtepi64_epi32(_mm256_and_si256(_mm256_cvttpd_epi64(fl), _mm256_set1_epi64x(255)));
            const __m256d t = _mm256_sub_pd(p, fl);
            o0[a] = t, o1[a] = _mm256_sub_pd(t, one);
            // t * t * t * (t * (t * 6 - 15) + 10)
            const __m256d t3 = _mm256_mul_pd(_mm256_mul_pd(t, t), t);
            const __m256d in = _mm256_mul_pd(t, _mm256_sub_pd(_mm256_mul_pd(t, _mm256_set1_pd(6)), _mm256_set1_pd(15)));
            f[a] = _mm256_mul_pd(t3, _mm256_add_pd(in, _mm256_set1_pd(10)));
        }
        // The hash: P[A] and P[A + 1] (A = P[X] + Y) from one 4-byte gather
        // in levels_, P[B] and P[B + 1] (B = P[X + 1] + Y) from the next row.
        const int* levels = reinterpret_cast<const int*>(g.levels_.data());
        static_assert(GradientNoise::kRow == 256 + 4);
        const __m128i at_xy = _mm_add_epi32(_mm_add_epi32(_mm_slli_epi32(cell[0], 8), _mm_slli_epi32(cell[0], 2)), cell[1]);
        const __m128i pa = _mm_i32gather_epi32(levels, at_xy, 1);
        const __m128i pb = _mm_i32gather_epi32(levels + GradientNoise::kRow / 4, at_xy, 1);
        // Corners k and k + 4 (z low, z high) from one entry of codes_: k = 0
        // at AA, 1 at BA, 2 at AB, 3 at BB.
        const long long* codes = reinterpret_cast<const long long*>(g.codes_.data());
        const __m256i pair[4] = {_mm256_i32gather_epi64(codes, first(pa, cell[2]), 8),
                                 _mm256_i32gather_epi64(codes, first(pb, cell[2]), 8),
                                 _mm256_i32gather_epi64(codes, second(pa, cell[2]), 8),
                                 _mm256_i32gather_epi64(codes, second(pb, cell[2]), 8)};
        for (int c = 0; c < 3; ++c) {
            __m256d v[8];
            for (int k = 0; k < 8; ++k)
                v[k] = corner(pair[k & 3], (k & 4 ? 18 : 0) + 6 * c, k & 1 ? o1[0] : o0[0], k & 2 ? o1[1] : o0[1],
                              k & 4 ? o1[2] : o0[2]);
            const __m256d z0 = lerp(f[1], lerp(f[0], v[0], v[1]), lerp(f[0], v[2], v[3]));
            const __m256d z1 = lerp(f[1], lerp(f[0], v[4], v[5]), lerp(f[0], v[6], v[7]));
            _mm256_storeu_pd(n[c] + at, lerp(f[2], z0, z1));
        }
    }

    // The batch: GradientNoise::batch's q and n.
    __attribute__((target(FOUNTAIN_NOISE_TARGETS))) static void run(const GradientNoise& g, const Lanes (&q)[3], Lanes (&n)[3]) {
        static_assert(GradientNoise::kLanes == 2 * kHalf && kHalf == 4);
        half(g, q, n, 0);
        half(g, q, n, kHalf);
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
    // Gradient entry +1, -1, 0 as code 0, 1, 2 (batch()'s register table).
    auto code = [&](int h, int c, int a) {
        const double e = kGrad[perm_[(h + 85 * c) & 255] & 15][a];
        return uint64_t(e > 0 ? 0 : e < 0 ? 1 : 2);
    };
    for (int i = 0; i < 511; ++i) {
        codes_[i] = 0;
        for (int c = 0; c < 3; ++c)
            for (int a = 0; a < 3; ++a)
                codes_[i] |= code(perm_[i], c, a) << (6 * c + 2 * a) | code(perm_[i + 1], c, a) << (18 + 6 * c + 2 * a);
    }
    codes_[511] = 0;  // never read (a hash input is at most 510)
#if defined(FOUNTAIN_NOISE_AVX512)
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq"))
        batch_ = &NoiseLanes::run;
#endif
}

void GradientNoise::batch(const double (&q)[3][kLanes], double (&n)[3][kLanes]) const {
    if (batch_) return batch_(*this, q, n);
    for (size_t k = 0; k < kLanes; ++k) {
        const Eigen::Vector3d v = (*this)(Eigen::Vector3d(q[0][k], q[1][k], q[2][k]));
        for (int c = 0; c < 3; ++c) n[c][k] = v[c];
    }
}

}  // namespace fountain::surface
