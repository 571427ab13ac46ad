#include "free_flight.hpp"

#include <cstring>

// x86: SSE2 (part of x86-64), AVX2 and AVX-512 kernels, picked at run
// time; elsewhere (or with FOUNTAIN_PORTABLE_KERNELS) a portable one.
#if (defined(__x86_64__) || defined(__i386__)) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_SPRAY_X86 1
#include <immintrin.h>
#endif

namespace fountain::spray {

namespace {

// 3n lane bits to n particle bits (n <= 8): whether any of a particle's 3
// is set.
constexpr unsigned any_of_three(unsigned b, int n = 4) {
    const unsigned t = b | b >> 1 | b >> 2;
    unsigned r = 0;
    for (int p = 0; p < n; ++p) r |= (t >> 3 * p & 1u) << p;
    return r;
}

// Tables for the AVX2 kernel's scalar work, a load each instead of a dozen
// steps: any_of_three of 12 lane bits (4 KiB), and for four particle bits
// the lanes of those particles as blend masks (all bits set: kept).
struct FlagTables {
    uint8_t any_of_three[4096];
    alignas(32) int64_t lanes[16][12];
    constexpr FlagTables() : any_of_three{}, lanes{} {
        for (unsigned b = 0; b < 4096; ++b) any_of_three[b] = uint8_t(fountain::spray::any_of_three(b));
        for (unsigned k = 0; k < 16; ++k)
            for (int j = 0; j < 12; ++j) lanes[k][j] = (k >> j / 3 & 1u) ? -1 : 0;
    }
};
constexpr FlagTables kFlagTables;

// Low nibble: near the colliders (not apart on any axis); high nibble:
// outside the box on some axis, or a non-finite mass.
uint8_t flags(unsigned apart, unsigned outside, unsigned bad_mass) {
    return uint8_t((~kFlagTables.any_of_three[apart & 0xFFFu] & 0xFu) |
                   ((kFlagTables.any_of_three[outside & 0xFFFu] | bad_mass) & 0xFu) << 4);
}

// Of four particles' flags, those that may be kept unmoved: near, inside,
// and not moved to the bit (changed: bit j, lane j differs from its
// previous position or has a velocity not all zero bits).
unsigned may_keep(uint8_t f, unsigned changed) {
    return f & ~(f >> 4) & ~kFlagTables.any_of_three[changed & 0xFFFu] & 0xFu;
}

// Of four particles' contact words (or none), those with every bit of
// `asleep` (0: none), kNoContact (all bits) excepted.
unsigned asleep_words(const uint32_t* c, uint32_t asleep, int n = 4) {
    unsigned r = 0;
    if (c && asleep)
        for (int k = 0; k < n; ++k) r |= unsigned((c[k] & asleep) == asleep && c[k] != ~0u) << k;
    return r;
}

// Whether two doubles have the same bits (-0 is not 0 here: a particle kept
// unwritten must have exactly the bits its undone flight would write).
bool same_bits(double a, double b) {
    uint64_t x, y;
    std::memcpy(&x, &a, sizeof x);
    std::memcpy(&y, &b, sizeof y);
    return x == y;
}

// The kept of four particles (bit k: particle k) whose flight the kernels
// have stored: x back to the old position (now in prev, the same bits as
// before), v to zero (its bits before). What the wide kernel leaves
// unwritten.
void restore(unsigned kept, double* x, double* v, const double* prev) {
    for (; kept; kept &= kept - 1)
        for (int k = 3 * __builtin_ctz(kept), e = k + 3; k < e; ++k) x[k] = prev[k], v[k] = 0.0;
}

// The flags of four particles (flags()) less the kept ones, which it
// restores and writes to kept (if given): those may_keep() allows, asleep
// by their contact words (or none).
uint8_t keep_unmoved(uint8_t f, unsigned changed, const uint32_t* contact, uint32_t asleep, double* x, double* v,
                     const double* prev, uint8_t* kept) {
    unsigned keep = may_keep(f, changed);
    if (keep) keep &= asleep_words(contact, asleep);
    restore(keep, x, v, prev);
    if (kept) *kept = uint8_t(keep);
    return uint8_t(f & ~keep);
}

}  // namespace

FreeFlight::FreeFlight(const Vec3& g, double dt, const Vec3& near_lo, const Vec3& near_hi, const Vec3& box_lo,
                       const Vec3& box_hi, Kernel kernel, uint32_t asleep) {
    for (int j = 0; j < 24; ++j) {
        lanes_.g_half_dt2[j] = g[j % 3] * (0.5 * dt * dt);  // Flight's factors, so the sums round alike
        lanes_.g_dt[j] = g[j % 3] * dt;
        lanes_.near_lo[j] = near_lo[j % 3], lanes_.near_hi[j] = near_hi[j % 3];
        lanes_.box_lo[j] = box_lo[j % 3], lanes_.box_hi[j] = box_hi[j % 3];
    }
    lanes_.dt = dt;
    lanes_.asleep = asleep;
    fly_ = fly_portable;
#if defined(FOUNTAIN_SPRAY_X86)
    if (kernel == Kernel::Portable) return;
    fly_ = fly_sse2;
    if (kernel == Kernel::Baseline) return;
    if (__builtin_cpu_supports("avx2")) fly_ = fly_avx2;
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("bmi2")) fly_ = fly_avx512;
#endif
}

void FreeFlight::fly(size_t count, double* x, double* v, double* prev, double* v_old, const double* mass,
                     uint8_t* flag, uint8_t* still, const uint32_t* contact, uint8_t* kept) const {
    fly_(lanes_, count, Arrays{x, v, prev, v_old, mass, flag, still, kept, contact});
}

// One lane (particle p / 3, axis p % 3) at a time, the operations of the
// vector kernels in their order (min/max as minpd/maxpd pick), for CPUs
// without them.
void FreeFlight::fly_portable(const Lanes& l, size_t count, const Arrays& a) {
    double *x = a.x, *v = a.v, *prev = a.prev, *v_old = a.v_old;
    for (size_t p = 0; p < count; p += 4, x += 12, v += 12, prev += 12, v_old += 12) {
        unsigned apart = 0, outside = 0, bad = 0, moved = 0, changed = 0;  // bit j: lane j
        for (int j = 0; j < 12; ++j) {
            const double x0 = x[j], v0 = v[j];
            const double x1 = (x0 + v0 * l.dt) + l.g_half_dt2[j];
            moved |= unsigned(!(x0 == prev[j] && v0 == 0.0)) << j;
            changed |= unsigned(!(same_bits(x0, prev[j]) && same_bits(v0, 0.0))) << j;
            prev[j] = x0, v_old[j] = v0, x[j] = x1, v[j] = v0 + l.g_dt[j];
            const double lo = x0 < x1 ? x0 : x1, hi = x0 > x1 ? x0 : x1;
            apart |= unsigned(hi < l.near_lo[j] || lo > l.near_hi[j]) << j;
            outside |= unsigned(!(x1 >= l.box_lo[j] && x1 <= l.box_hi[j])) << j;  // NaN: outside
        }
        for (int k = 0; k < 4; ++k) {
            const double d = a.mass[p + k] - a.mass[p + k];  // NaN unless finite
            bad |= unsigned(d != d) << k;
        }
        a.still[p / 4] = uint8_t(~any_of_three(moved) & 0xFu);
        a.flag[p / 4] = keep_unmoved(flags(apart, outside, bad), changed, a.contact ? a.contact + p : nullptr,
                                     l.asleep, x, v, prev, a.kept ? a.kept + p / 4 : nullptr);
    }
}

#if defined(FOUNTAIN_SPRAY_X86)
void FreeFlight::fly_sse2(const Lanes& l, size_t count, const Arrays& a) {
    const __m128d dt = _mm_set1_pd(l.dt), zero = _mm_setzero_pd();
    double *x = a.x, *v = a.v, *prev = a.prev, *v_old = a.v_old;
    for (size_t p = 0; p < count; p += 4, x += 12, v += 12, prev += 12, v_old += 12) {
        unsigned apart = 0, outside = 0, kept = 0, same = 0;  // bit j: lane j
        for (int q = 0; q < 6; ++q) {
            const __m128d x0 = _mm_loadu_pd(x + 2 * q), v0 = _mm_loadu_pd(v + 2 * q), p0 = _mm_loadu_pd(prev + 2 * q);
            kept |= unsigned(_mm_movemask_pd(_mm_and_pd(_mm_cmpeq_pd(x0, p0), _mm_cmpeq_pd(v0, zero)))) << 2 * q;
            // The same bits: both 32-bit halves of x0 and prev equal, of v0 zero.
            const __m128i ex = _mm_cmpeq_epi32(_mm_castpd_si128(x0), _mm_castpd_si128(p0)),
                          ev = _mm_cmpeq_epi32(_mm_castpd_si128(v0), _mm_setzero_si128());
            const __m128i e = _mm_and_si128(ex, ev);
            same |= unsigned(_mm_movemask_pd(_mm_castsi128_pd(_mm_and_si128(e, _mm_shuffle_epi32(e, 0xB1))))) << 2 * q;
            const __m128d x1 = _mm_add_pd(_mm_add_pd(x0, _mm_mul_pd(v0, dt)), _mm_load_pd(l.g_half_dt2 + 2 * q));
            _mm_storeu_pd(prev + 2 * q, x0);
            _mm_storeu_pd(v_old + 2 * q, v0);
            _mm_storeu_pd(x + 2 * q, x1);
            _mm_storeu_pd(v + 2 * q, _mm_add_pd(v0, _mm_load_pd(l.g_dt + 2 * q)));
            const __m128d lo = _mm_min_pd(x0, x1), hi = _mm_max_pd(x0, x1);
            const __m128d sep = _mm_or_pd(_mm_cmplt_pd(hi, _mm_load_pd(l.near_lo + 2 * q)),
                                          _mm_cmpgt_pd(lo, _mm_load_pd(l.near_hi + 2 * q)));
            // Inside: lo <= x1 <= hi, false for NaN (ordered comparisons).
            const __m128d in = _mm_and_pd(_mm_cmpge_pd(x1, _mm_load_pd(l.box_lo + 2 * q)),
                                          _mm_cmple_pd(x1, _mm_load_pd(l.box_hi + 2 * q)));
            apart |= unsigned(_mm_movemask_pd(sep)) << 2 * q;
            outside |= unsigned(_mm_movemask_pd(in) ^ 3) << 2 * q;
        }
        // A non-finite mass: m - m is NaN.
        const __m128d m01 = _mm_loadu_pd(a.mass + p), m23 = _mm_loadu_pd(a.mass + p + 2);
        const __m128d d01 = _mm_sub_pd(m01, m01), d23 = _mm_sub_pd(m23, m23);
        const unsigned bad = unsigned(_mm_movemask_pd(_mm_cmpunord_pd(d01, d01))) |
                             unsigned(_mm_movemask_pd(_mm_cmpunord_pd(d23, d23))) << 2;
        const uint8_t f = flags(apart, outside, bad);
        a.still[p / 4] = uint8_t(~any_of_three(~kept & 0xFFFu) & 0xFu);
        a.flag[p / 4] = keep_unmoved(f, ~same & 0xFFFu, a.contact ? a.contact + p : nullptr, l.asleep, x, v, prev,
                                     a.kept ? a.kept + p / 4 : nullptr);
    }
}

// The same with 4-wide vectors. target("avx2") enables no FMA, so nothing is
// contracted. The flight is computed first and stored after the flags, the
// kept particles' lanes with their old bits (the same as unwritten): no
// restore reads back a lane just stored, which stalls on CPUs that cannot
// forward part of a wide store to a narrow load.
__attribute__((target("avx2"))) void FreeFlight::fly_avx2(const Lanes& l, size_t count, const Arrays& a) {
    const __m256d dt = _mm256_set1_pd(l.dt), zero = _mm256_setzero_pd();
    const __m128i asleep = _mm_set1_epi32(int(l.asleep)), none = _mm_set1_epi32(-1);
    const bool keeps = a.contact && l.asleep;
    double *x = a.x, *v = a.v, *prev = a.prev, *v_old = a.v_old;
    for (size_t p = 0; p < count; p += 4, x += 12, v += 12, prev += 12, v_old += 12) {
        unsigned apart = 0, outside = 0, kept = 0, same = 0;
        __m256d x0[3], v0[3], x1[3], v1[3];
        for (int q = 0; q < 3; ++q) {
            x0[q] = _mm256_loadu_pd(x + 4 * q), v0[q] = _mm256_loadu_pd(v + 4 * q);
            const __m256d p0 = _mm256_loadu_pd(prev + 4 * q);
            kept |= unsigned(_mm256_movemask_pd(_mm256_and_pd(_mm256_cmp_pd(x0[q], p0, _CMP_EQ_OQ),
                                                              _mm256_cmp_pd(v0[q], zero, _CMP_EQ_OQ))))
                    << 4 * q;
            const __m256i e = _mm256_and_si256(_mm256_cmpeq_epi64(_mm256_castpd_si256(x0[q]), _mm256_castpd_si256(p0)),
                                               _mm256_cmpeq_epi64(_mm256_castpd_si256(v0[q]), _mm256_setzero_si256()));
            same |= unsigned(_mm256_movemask_pd(_mm256_castsi256_pd(e))) << 4 * q;
            x1[q] = _mm256_add_pd(_mm256_add_pd(x0[q], _mm256_mul_pd(v0[q], dt)), _mm256_load_pd(l.g_half_dt2 + 4 * q));
            v1[q] = _mm256_add_pd(v0[q], _mm256_load_pd(l.g_dt + 4 * q));
            _mm256_storeu_pd(prev + 4 * q, x0[q]);
            _mm256_storeu_pd(v_old + 4 * q, v0[q]);
            const __m256d lo = _mm256_min_pd(x0[q], x1[q]), hi = _mm256_max_pd(x0[q], x1[q]);
            const __m256d sep = _mm256_or_pd(_mm256_cmp_pd(hi, _mm256_load_pd(l.near_lo + 4 * q), _CMP_LT_OQ),
                                             _mm256_cmp_pd(lo, _mm256_load_pd(l.near_hi + 4 * q), _CMP_GT_OQ));
            const __m256d in = _mm256_and_pd(_mm256_cmp_pd(x1[q], _mm256_load_pd(l.box_lo + 4 * q), _CMP_GE_OQ),
                                             _mm256_cmp_pd(x1[q], _mm256_load_pd(l.box_hi + 4 * q), _CMP_LE_OQ));
            apart |= unsigned(_mm256_movemask_pd(sep)) << 4 * q;
            outside |= unsigned(_mm256_movemask_pd(in) ^ 15) << 4 * q;
        }
        const __m256d m = _mm256_loadu_pd(a.mass + p), d = _mm256_sub_pd(m, m);
        const unsigned bad = unsigned(_mm256_movemask_pd(_mm256_cmp_pd(d, d, _CMP_UNORD_Q)));
        uint8_t f = flags(apart, outside, bad);
        // The contact words only where some of the four may be kept.
        unsigned keep = keeps ? may_keep(f, ~same & 0xFFFu) : 0u;
        if (keep) {
            const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a.contact + p));
            const __m128i s = _mm_andnot_si128(_mm_cmpeq_epi32(c, none), _mm_cmpeq_epi32(_mm_and_si128(c, asleep), asleep));
            keep &= unsigned(_mm_movemask_ps(_mm_castsi128_ps(s)));
            f = uint8_t(f & ~keep);
        }
        if (a.kept) a.kept[p / 4] = uint8_t(keep);
        for (int q = 0; q < 3; ++q) {
            const __m256d k = _mm256_load_pd(reinterpret_cast<const double*>(kFlagTables.lanes[keep] + 4 * q));
            _mm256_storeu_pd(x + 4 * q, _mm256_blendv_pd(x1[q], x0[q], k));
            _mm256_storeu_pd(v + 4 * q, _mm256_blendv_pd(v1[q], v0[q], k));
        }
        a.flag[p / 4] = f;
        a.still[p / 4] = uint8_t(~kFlagTables.any_of_three[~kept & 0xFFFu] & 0xFu);
    }
}

// 24 lane bits to 8 particle bits: whether any of a particle's three is
// set (BMI2's bit gather; every AVX-512 CPU has it).
__attribute__((target("bmi2"))) inline unsigned any_of_three_8(unsigned b) {
    return _pext_u32(b | b >> 1 | b >> 2, 0x249249u);
}

// Eight particles (24 lanes, three 8-wide vectors) at a time; a last four
// go through the AVX2 path. The flight is computed first and stored after
// the flags, so that the kept particles' lanes are not written at all.
__attribute__((target("avx512f,bmi2"))) void FreeFlight::fly_avx512(const Lanes& l, size_t count,
                                                                    const Arrays& a) {
    const __m512d dt = _mm512_set1_pd(l.dt), zero = _mm512_setzero_pd();
    const __m256i asleep = _mm256_set1_epi32(int(l.asleep)), none = _mm256_set1_epi32(-1);
    const bool keeps = a.contact && l.asleep;
    double *x = a.x, *v = a.v, *prev = a.prev, *v_old = a.v_old;
    size_t p = 0;
    for (; p + 8 <= count; p += 8, x += 24, v += 24, prev += 24, v_old += 24) {
        unsigned apart = 0, outside = 0, kept = 0, same = 0;  // bit j: lane j
        __m512d x0[3], x1[3], v1[3];
        for (int q = 0; q < 3; ++q) {
            x0[q] = _mm512_loadu_pd(x + 8 * q);
            const __m512d v0 = _mm512_loadu_pd(v + 8 * q), p0 = _mm512_loadu_pd(prev + 8 * q);
            kept |= unsigned(_mm512_cmp_pd_mask(x0[q], p0, _CMP_EQ_OQ) & _mm512_cmp_pd_mask(v0, zero, _CMP_EQ_OQ))
                    << 8 * q;
            same |= unsigned(_mm512_cmpeq_epi64_mask(_mm512_castpd_si512(x0[q]), _mm512_castpd_si512(p0)) &
                             _mm512_cmpeq_epi64_mask(_mm512_castpd_si512(v0), _mm512_setzero_si512()))
                    << 8 * q;
            x1[q] = _mm512_add_pd(_mm512_add_pd(x0[q], _mm512_mul_pd(v0, dt)), _mm512_load_pd(l.g_half_dt2 + 8 * q));
            v1[q] = _mm512_add_pd(v0, _mm512_load_pd(l.g_dt + 8 * q));
            _mm512_storeu_pd(v_old + 8 * q, v0);
            const __m512d lo = _mm512_min_pd(x0[q], x1[q]), hi = _mm512_max_pd(x0[q], x1[q]);
            const unsigned sep = _mm512_cmp_pd_mask(hi, _mm512_load_pd(l.near_lo + 8 * q), _CMP_LT_OQ) |
                                 _mm512_cmp_pd_mask(lo, _mm512_load_pd(l.near_hi + 8 * q), _CMP_GT_OQ);
            const unsigned in = _mm512_cmp_pd_mask(x1[q], _mm512_load_pd(l.box_lo + 8 * q), _CMP_GE_OQ) &
                                _mm512_cmp_pd_mask(x1[q], _mm512_load_pd(l.box_hi + 8 * q), _CMP_LE_OQ);
            apart |= sep << 8 * q;
            outside |= (in ^ 0xFFu) << 8 * q;
        }
        const __m512d m = _mm512_loadu_pd(a.mass + p), d = _mm512_sub_pd(m, m);
        const unsigned bad = _mm512_cmp_pd_mask(d, d, _CMP_UNORD_Q);
        unsigned near = ~any_of_three_8(apart) & 0xFFu;
        const unsigned other = (any_of_three_8(outside) | bad) & 0xFFu;
        unsigned keep = 0;
        // The contact words only where some of the eight may be kept (not
        // for eight in free flight).
        const unsigned may_keep = keeps ? near & ~other & ~any_of_three_8(~same & 0xFFFFFFu) : 0u;
        if (may_keep) {
            const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a.contact + p));
            const __m256i s = _mm256_andnot_si256(_mm256_cmpeq_epi32(c, none),
                                                  _mm256_cmpeq_epi32(_mm256_and_si256(c, asleep), asleep));
            keep = may_keep & unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(s)));
            near &= ~keep;
        }
        if (a.kept) a.kept[p / 4] = uint8_t(keep & 0xFu), a.kept[p / 4 + 1] = uint8_t(keep >> 4);
        // The kept particles' lanes (three a particle) are left unwritten.
        const unsigned write = ~(_pdep_u32(keep, 0x249249u) * 7u);
        for (int q = 0; q < 3; ++q) {
            const __mmask8 w = __mmask8(write >> 8 * q);
            _mm512_mask_storeu_pd(prev + 8 * q, w, x0[q]);
            _mm512_mask_storeu_pd(x + 8 * q, w, x1[q]);
            _mm512_mask_storeu_pd(v + 8 * q, w, v1[q]);
        }
        a.flag[p / 4] = uint8_t((near & 0xFu) | (other & 0xFu) << 4);
        a.flag[p / 4 + 1] = uint8_t(near >> 4 | (other >> 4) << 4);
        const unsigned stays = ~any_of_three_8(~kept & 0xFFFFFFu) & 0xFFu;
        a.still[p / 4] = uint8_t(stays & 0xFu);
        a.still[p / 4 + 1] = uint8_t(stays >> 4);
    }
    if (p < count) {
        Arrays rest = a;
        rest.x = x, rest.v = v, rest.prev = prev, rest.v_old = v_old, rest.mass = a.mass + p;
        rest.flag = a.flag + p / 4, rest.still = a.still + p / 4;
        rest.kept = a.kept ? a.kept + p / 4 : nullptr, rest.contact = a.contact ? a.contact + p : nullptr;
        fly_avx2(l, count - p, rest);
    }
}
#endif

}  // namespace fountain::spray
