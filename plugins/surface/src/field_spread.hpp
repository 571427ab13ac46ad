// The thickness field's fixed-point terms (thickness_field.cpp): a value
// rounded to whole quanta, and a stored row's runs of spread terms added a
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

// A stretch of a stored row: consecutive texels [to, to + len) of one
// triangle, their weights one after another (0 in the stretch's gaps).
struct RowRun {
    uint32_t to, len;
};

// Adds a stored row's terms: for each of its `runs` runs that starts in
// [lo, lo + count) (the texels this thread writes), to[r.to + e] +=
// change(v, was, w[e]), each term rounded on its own; w holds the runs'
// weights one after another, and 3 more floats must be readable after them
// (a run's last vector is read whole). Returns whether some run started
// elsewhere: the caller adds those itself.
using SpreadRow = bool (*)(int64_t* to, const RowRun* run, uint32_t runs, const float* w, double v, double was,
                           uint32_t lo, uint32_t count);

// One term at a time (any CPU).
bool spread_row_baseline(int64_t* to, const RowRun* run, uint32_t runs, const float* w, double v, double was,
                         uint32_t lo, uint32_t count);
// 4 terms a vector (AVX2), or nullptr where this build or CPU has none.
SpreadRow spread_row_avx2();
// Runs of 8 or more 8 terms a vector (AVX-512F/DQ), or nullptr.
SpreadRow spread_row_avx512();
// The build for this CPU: AVX-512, else AVX2, else the baseline.
SpreadRow spread_row_for_cpu();

}  // namespace fountain::surface
