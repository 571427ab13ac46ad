#include "output/adler32.hpp"

#include <algorithm>
#if defined(__SSE2__) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#include <emmintrin.h>
#define FOUNTAIN_ADLER_SSE2 1
#endif

namespace fountain::output {

namespace {

constexpr uint32_t kBase = 65521;
// The most bytes whose sums cannot overflow 32 bits before the modulo
// (zlib's NMAX).
constexpr size_t kMost = 5552;

#ifdef FOUNTAIN_ADLER_SSE2
// The same, a whole number of 16-byte blocks.
constexpr size_t kRun = kMost / 16 * 16;

uint32_t horizontal_sum(__m128i v) {
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, 0x4e));
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, 0xb1));
    return uint32_t(_mm_cvtsi128_si32(v));
}
#endif

}  // namespace

uint32_t adler32(uint32_t adler, const uint8_t* data, size_t bytes) {
    uint32_t a = adler & 0xffff, b = adler >> 16;
#ifdef FOUNTAIN_ADLER_SSE2
    const __m128i zero = _mm_setzero_si128(), high = _mm_setr_epi16(16, 15, 14, 13, 12, 11, 10, 9),
                  low = _mm_setr_epi16(8, 7, 6, 5, 4, 3, 2, 1);
    while (bytes >= 16) {
        const size_t run = bytes < kRun ? bytes / 16 * 16 : kRun;
        // Over a block of 16, b gains 16 a and the bytes weighted 16 .. 1,
        // a the bytes' sum: the a before each block summed in `before`.
        __m128i sum = zero, before = zero, weighted = zero;
        for (size_t i = 0; i < run; i += 16) {
            const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(data + i));
            before = _mm_add_epi32(before, sum);
            sum = _mm_add_epi32(sum, _mm_sad_epu8(v, zero));
            weighted = _mm_add_epi32(weighted, _mm_madd_epi16(_mm_unpacklo_epi8(v, zero), high));
            weighted = _mm_add_epi32(weighted, _mm_madd_epi16(_mm_unpackhi_epi8(v, zero), low));
        }
        const uint64_t n = run;
        b = uint32_t((b + n * a + 16 * uint64_t(horizontal_sum(before)) + horizontal_sum(weighted)) % kBase);
        a = (a + horizontal_sum(sum)) % kBase;
        data += run;
        bytes -= run;
    }
#endif
    // The rest (without SSE2, all of it) a byte at a time, as zlib does.
    while (bytes > 0) {
        const size_t run = std::min(bytes, kMost);
        for (size_t i = 0; i < run; ++i) a += data[i], b += a;
        a %= kBase;
        b %= kBase;
        data += run;
        bytes -= run;
    }
    return (b << 16) | a;
}

}  // namespace fountain::output
