#include "field_spread.hpp"

#if defined(__x86_64__) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_FIELD_AVX512 1
#include <immintrin.h>
#endif

namespace fountain::surface {

void spread_run_baseline(int64_t* to, const float* w, uint32_t len, double v, double was) {
    for (uint32_t e = 0; e < len; ++e) to[e] += change(v, was, w[e]);
}

#if defined(FOUNTAIN_FIELD_AVX512)
namespace {

// The products are the same doubles and the conversion rounds in the same
// mode (to nearest) as cvtsd2si, so the bits are those of the baseline.
__attribute__((target("avx512f,avx512dq"))) void spread_run_wide(int64_t* to, const float* w, uint32_t len, double v,
                                                                double was) {
    const __m512d now = _mm512_set1_pd(v), then = _mm512_set1_pd(was);
    for (uint32_t e = 0; e < len; e += 8) {
        const __mmask8 m = len - e >= 8 ? __mmask8(0xff) : __mmask8((1u << (len - e)) - 1);
        const __m512d we = _mm512_cvtps_pd(_mm512_castps512_ps256(_mm512_maskz_loadu_ps(__mmask16(m), w + e)));
        const __m512i d = _mm512_sub_epi64(_mm512_cvtpd_epi64(_mm512_mul_pd(now, we)),
                                           _mm512_cvtpd_epi64(_mm512_mul_pd(then, we)));
        _mm512_mask_storeu_epi64(to + e, m, _mm512_add_epi64(_mm512_maskz_loadu_epi64(m, to + e), d));
    }
}

}  // namespace
#endif

SpreadRun spread_run_avx512() {
#if defined(FOUNTAIN_FIELD_AVX512)
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) return &spread_run_wide;
#endif
    return nullptr;
}

SpreadRun spread_run_for_cpu() {
    const SpreadRun wide = spread_run_avx512();
    return wide ? wide : &spread_run_baseline;
}

}  // namespace fountain::surface
