#include "field_spread.hpp"

#include <algorithm>

#if defined(__x86_64__) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_FIELD_WIDE 1
#include <immintrin.h>
#endif

namespace fountain::surface {

namespace {

// One run's terms, one at a time.
inline void run_terms(int64_t* to, const float* w, uint32_t len, double v, double was) {
    for (uint32_t e = 0; e < len; ++e) to[e] += change(v, was, w[e]);
}

// add(t, w, len, room) for each of the row's runs that starts in the
// thread's texels [lo, lo + count): t its first texel's sum, w its weights,
// room the thread's texels from t on. Whether some run started elsewhere.
// (Inlined into each kernel, whose lambda carries its target.)
template <class Add>
__attribute__((always_inline)) inline bool each_own_run(int64_t* to, const RowRun* run, uint32_t runs,
                                                        const float* w, uint32_t lo, uint32_t count, Add&& add) {
    bool outside = false;
    for (uint32_t s = 0; s < runs; w += run[s++].len) {
        const RowRun r = run[s];
        if (r.to - lo >= count) {
            outside = true;
            continue;
        }
        add(to + r.to, w, r.len, lo + count - r.to);
    }
    return outside;
}

}  // namespace

bool spread_row_baseline(int64_t* to, const RowRun* run, uint32_t runs, const float* w, double v, double was,
                         uint32_t lo, uint32_t count) {
    return each_own_run(to, run, runs, w, lo, count,
                        [&](int64_t* t, const float* wt, uint32_t len, uint32_t) { run_terms(t, wt, len, v, was); });
}

#if defined(FOUNTAIN_FIELD_WIDE)
namespace {

// AVX2 has no conversion of doubles to 64-bit integers. For 0 <= x < 2^52,
// x + 2^52 lies in [2^52, 2^53), where the doubles are the integers: the
// add rounds x to an integer in the current mode (to nearest, ties to
// even, as cvtsd2si does) and the sum's bits are 2^52's plus that integer.
// So bits(a + 2^52) - bits(b + 2^52) = round(a) - round(b), exactly the
// baseline's change. to[0..3] += the four terms of weights we; false (and
// nothing written) where a product lies outside that range: 2^52 quanta
// is 4.5e-3 m^3 over the weight (1/m^2), some 12 ml in one texel under a
// 5 cm kernel.
__attribute__((target("avx2"), always_inline)) inline bool add_four(int64_t* to, __m256d we, __m256d now,
                                                                   __m256d then) {
    const __m256d exact = _mm256_set1_pd(0x1p52);
    const __m256d a = _mm256_mul_pd(now, we), b = _mm256_mul_pd(then, we);
    const __m256d in = _mm256_and_pd(_mm256_cmp_pd(_mm256_min_pd(a, b), _mm256_setzero_pd(), _CMP_GE_OQ),
                                     _mm256_cmp_pd(_mm256_max_pd(a, b), exact, _CMP_LT_OQ));
    if (_mm256_movemask_pd(in) != 0xF) return false;
    const __m256i d = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(a, exact)),
                                       _mm256_castpd_si256(_mm256_add_pd(b, exact)));
    auto* p = reinterpret_cast<__m256i*>(to);
    _mm256_storeu_si256(p, _mm256_add_epi64(_mm256_loadu_si256(p), d));
    return true;
}

// Four terms a vector. A run's last 1-3 terms are a vector too where the
// 4 texels from there on are this thread's: the weights past the run are
// masked to 0, so those texels add 0 (a masked store instead was slower
// on AMD's Zen 3), else one at a time.
__attribute__((target("avx2"))) bool spread_row_wide4(int64_t* to, const RowRun* run, uint32_t runs, const float* w,
                                                     double v, double was, uint32_t lo, uint32_t count) {
    const __m256d now = _mm256_set1_pd(v), then = _mm256_set1_pd(was);
    const __m128i lanes = _mm_setr_epi32(0, 1, 2, 3);
    return each_own_run(to, run, runs, w, lo, count,
                        [&](int64_t* t, const float* wt, uint32_t len, uint32_t room) __attribute__((target("avx2"))) {
                            for (uint32_t e = 0; e < len; e += 4) {
                                const uint32_t left = len - e;
                                __m128 w4 = _mm_loadu_ps(wt + e);
                                if (left < 4) {
                                    if (e + 4 > room) {
                                        run_terms(t + e, wt + e, left, v, was);
                                        break;
                                    }
                                    w4 = _mm_and_ps(w4, _mm_castsi128_ps(_mm_cmpgt_epi32(_mm_set1_epi32(int(left)), lanes)));
                                }
                                if (!add_four(t + e, _mm256_cvtps_pd(w4), now, then))
                                    run_terms(t + e, wt + e, std::min(left, 4u), v, was);
                            }
                        });
}

// The products are the same doubles and the conversion rounds in the same
// mode (to nearest) as cvtsd2si, so the bits are those of the baseline.
// Runs under 8 terms one at a time.
__attribute__((target("avx512f,avx512dq"))) bool spread_row_wide8(int64_t* to, const RowRun* run, uint32_t runs,
                                                                 const float* w, double v, double was, uint32_t lo,
                                                                 uint32_t count) {
    const __m512d now = _mm512_set1_pd(v), then = _mm512_set1_pd(was);
    return each_own_run(
        to, run, runs, w, lo, count,
        [&](int64_t* t, const float* wt, uint32_t len, uint32_t) __attribute__((target("avx512f,avx512dq"))) {
            if (len < 8) return run_terms(t, wt, len, v, was);
            for (uint32_t e = 0; e < len; e += 8) {
                const __mmask8 m = len - e >= 8 ? __mmask8(0xff) : __mmask8((1u << (len - e)) - 1);
                const __m512d we = _mm512_cvtps_pd(_mm512_castps512_ps256(_mm512_maskz_loadu_ps(__mmask16(m), wt + e)));
                const __m512i d = _mm512_sub_epi64(_mm512_cvtpd_epi64(_mm512_mul_pd(now, we)),
                                                   _mm512_cvtpd_epi64(_mm512_mul_pd(then, we)));
                _mm512_mask_storeu_epi64(t + e, m, _mm512_add_epi64(_mm512_maskz_loadu_epi64(m, t + e), d));
            }
        });
}

}  // namespace
#endif

SpreadRow spread_row_avx2() {
#if defined(FOUNTAIN_FIELD_WIDE)
    if (__builtin_cpu_supports("avx2")) return &spread_row_wide4;
#endif
    return nullptr;
}

SpreadRow spread_row_avx512() {
#if defined(FOUNTAIN_FIELD_WIDE)
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) return &spread_row_wide8;
#endif
    return nullptr;
}

SpreadRow spread_row_for_cpu() {
    if (const SpreadRow wide = spread_row_avx512()) return wide;
    if (const SpreadRow wide = spread_row_avx2()) return wide;
    return &spread_row_baseline;
}

}  // namespace fountain::surface
