// The sweeps' vector and store helpers (solver.cpp, the only includer):
// four doubles as one vector for the row recurrence, and the stores that
// go around the caches for the columns' q.
#pragma once

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace fountain::wave {

// Four doubles per vector for the row recurrence: 256-bit with AVX, pairs
// of SSE2 operations in the default build. Element-wise IEEE operations, so
// every clone gives the same bits.
typedef double v4d __attribute__((vector_size(32)));
inline v4d load4(const double* p) {
    v4d v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline void store4(double* p, v4d v) { std::memcpy(p, &v, sizeof v); }
// 4x4 transpose: rows a..d (four nodes each) to four nodes (four rows each).
inline void transpose4(v4d& a, v4d& b, v4d& c, v4d& d) {
    v4d ab0 = __builtin_shufflevector(a, b, 0, 4, 2, 6), ab1 = __builtin_shufflevector(a, b, 1, 5, 3, 7);
    v4d cd0 = __builtin_shufflevector(c, d, 0, 4, 2, 6), cd1 = __builtin_shufflevector(c, d, 1, 5, 3, 7);
    a = __builtin_shufflevector(ab0, cd0, 0, 1, 4, 5);
    b = __builtin_shufflevector(ab1, cd1, 0, 1, 4, 5);
    c = __builtin_shufflevector(ab0, cd0, 2, 3, 6, 7);
    d = __builtin_shufflevector(ab1, cd1, 2, 3, 6, 7);
}

// q of a row to cq_, which the back pass reads only after the whole grid's
// forward pass: on grids beyond the caches stored around them (x86
// non-temporal stores), so that the lines are not first read from memory
// (write-allocate) and do not push out the rows still to be used.
// stream_fence() orders them before the stores that follow (the pass's end).
inline void stream_copy(const double* from, const double* to, double* out) {
#if defined(__SSE2__)
    if (reinterpret_cast<uintptr_t>(out) % 16 != 0 && from < to) *out++ = *from++;
    for (; from + 2 <= to; from += 2, out += 2) _mm_stream_pd(out, _mm_loadu_pd(from));
#endif
    std::copy(from, to, out);
}
inline void stream_fence() {
#if defined(__SSE2__)
    _mm_sfence();
#endif
}

}  // namespace fountain::wave
