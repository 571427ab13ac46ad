// The thickness field's fixed-point terms (thickness_field.cpp): a value
// rounded to whole quanta, and a stored row's run of spread terms added a
// vector at a time where the CPU allows, with the same bits as one term at
// a time.
#pragma once

#include <cmath>
#include <cstdint>
#if defined(__SSE2__) && defined(__x86_64__)
#include <emmintrin.h>
#endif

namespace fountain::surface {

// std::llrint (round to nearest in the current mode) without the library
// call: the same instruction the C library uses on x86-64.
inline int64_t to_quanta(double x) {
#if defined(__SSE2__) && defined(__x86_64__)
    return _mm_cvtsd_si64(_mm_set_sd(x));
#else
    return std::llrint(x);
#endif
}

// round(v w) - round(was w): the change of one spread term.
inline int64_t change(double v, double was, float w) { return to_quanta(v * double(w)) - to_quanta(was * double(w)); }

// to[e] += change(v, was, w[e]) for e < len, each term rounded on its own
// (w = 0 adds 0).
using SpreadRun = void (*)(int64_t* to, const float* w, uint32_t len, double v, double was);

// One term at a time (any CPU).
void spread_run_baseline(int64_t* to, const float* w, uint32_t len, double v, double was);
// 8 terms a vector (AVX-512F/DQ), or nullptr where this build or CPU has none.
SpreadRun spread_run_avx512();
// The build for this CPU: AVX-512 where it has it, else the baseline.
SpreadRun spread_run_for_cpu();

}  // namespace fountain::surface
