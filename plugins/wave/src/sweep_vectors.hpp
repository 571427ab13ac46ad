// The sweeps' vector and store helpers (solver.cpp and column_sweep.cpp):
// four doubles as one vector for the row recurrence and the flows' float
// conversions, and the stores that go around the caches for the columns' q.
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
// Four floats (the flows, the ground) to four doubles and back, exact one
// way and rounded to nearest the other, as the scalar casts. Written lane
// by lane: GCC 12 makes that one vcvtps2pd / vcvtpd2ps with a memory
// operand in the AVX clones, where its vectoriser, at eight floats a
// vector, loads eight, extracts the upper four and converts each half
// (three instructions for four floats), and __builtin_convertvector splits
// the vector into halves.
typedef float v4f __attribute__((vector_size(16)));
typedef int64_t v4l __attribute__((vector_size(32)));  // a compare's lanes: 0 or -1
inline v4d widen4(const float* p) {
    v4f f;
    std::memcpy(&f, p, sizeof f);
    v4d d;
    for (int k = 0; k < 4; ++k) d[k] = f[k];
    return d;
}
// The empty asm makes the rounded floats a value of their own: without it
// GCC 12 folds widen(narrow(d)) back into d in the back pass's loop (the
// flux then used the unrounded flow: other bits than the scalar code).
inline v4f narrow(v4d d) {
    v4f f;
    for (int k = 0; k < 4; ++k) f[k] = static_cast<float>(d[k]);
#if defined(__SSE2__)
    asm("" : "+x"(f));
#else
    asm("" : "+m"(f));
#endif
    return f;
}
inline v4d widen(v4f f) {
    v4d d;
    for (int k = 0; k < 4; ++k) d[k] = f[k];
    return d;
}
inline void store4f(float* p, v4f f) { std::memcpy(p, &f, sizeof f); }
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
    // Eight doubles a turn: the loop's own count and jump were a third of
    // its instructions at two a turn.
    for (; from + 8 <= to; from += 8, out += 8)
        for (int k = 0; k < 8; k += 2) _mm_stream_pd(out + k, _mm_loadu_pd(from + k));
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
