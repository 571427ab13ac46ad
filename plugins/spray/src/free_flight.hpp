// Drag-free flight of four particles at once: the step's fast path.
//
// Without drag a span is a polynomial, x + v dt + g dt^2/2 and v + g dt. It
// is computed here on the interleaved xyz doubles of four particles (12
// lanes, six SSE2 vectors of two) without branches. The arithmetic is the
// same as Flight::position / velocity with c = 0 (same operations, same
// order, no contraction), so the bits are the same.
//
// A particle whose segment's bounds meet the colliders' bounds goes on to
// the broad phase, and to the full path (Stepper::advance) if that cannot
// rule a hit out; one whose new position is not inside the scene bounds
// takes the full path too. A non-finite position or velocity makes the new
// position non-finite, which is never inside, so the full path also catches
// those (and reports them).
#pragma once

#include "ballistics.hpp"

#include <emmintrin.h>  // SSE2: part of x86-64 itself

namespace fountain::spray {

class FreeFlight4 {
public:
    // near_lo/near_hi: the colliders' union bounds; box_lo/box_hi: the
    // scene bounds.
    FreeFlight4(const Vec3& g, double dt, const Vec3& near_lo, const Vec3& near_hi, const Vec3& box_lo,
                const Vec3& box_hi) {
        dt_ = _mm_set1_pd(dt);
        double gh[12], gd[12], nl[12], nh[12], bl[12], bh[12];
        for (int j = 0; j < 12; ++j) {
            gh[j] = g[j % 3] * (0.5 * dt * dt);  // Flight's factors, so the sums round alike
            gd[j] = g[j % 3] * dt;
            nl[j] = near_lo[j % 3], nh[j] = near_hi[j % 3];
            bl[j] = box_lo[j % 3], bh[j] = box_hi[j % 3];
        }
        for (int q = 0; q < 6; ++q) {
            g_half_dt2_[q] = _mm_loadu_pd(gh + 2 * q);
            g_dt_[q] = _mm_loadu_pd(gd + 2 * q);
            near_lo_[q] = _mm_loadu_pd(nl + 2 * q), near_hi_[q] = _mm_loadu_pd(nh + 2 * q);
            box_lo_[q] = _mm_loadu_pd(bl + 2 * q), box_hi_[q] = _mm_loadu_pd(bh + 2 * q);
        }
    }

    // Flies particles 0..3 of the arrays (x, v: 12 doubles each; mass: 4),
    // writes the old x to prev and the old v to v_old, and returns a mask:
    // bit p: particle p's segment meets the colliders' bounds (it needs the
    // broad phase); bit 4 + p: it is outside the scene bounds or not finite.
    // Either way, the full path starts from x in prev and v in v_old.
    unsigned operator()(double* x, double* v, double* prev, double* v_old, const double* mass) const {
        unsigned apart = 0, outside = 0;  // bit j: lane j (particle j / 3, axis j % 3)
        for (int q = 0; q < 6; ++q) {
            const __m128d x0 = _mm_loadu_pd(x + 2 * q), v0 = _mm_loadu_pd(v + 2 * q);
            const __m128d x1 = _mm_add_pd(_mm_add_pd(x0, _mm_mul_pd(v0, dt_)), g_half_dt2_[q]);
            _mm_storeu_pd(prev + 2 * q, x0);
            _mm_storeu_pd(v_old + 2 * q, v0);
            _mm_storeu_pd(x + 2 * q, x1);
            _mm_storeu_pd(v + 2 * q, _mm_add_pd(v0, g_dt_[q]));
            const __m128d lo = _mm_min_pd(x0, x1), hi = _mm_max_pd(x0, x1);
            const __m128d sep = _mm_or_pd(_mm_cmplt_pd(hi, near_lo_[q]), _mm_cmpgt_pd(lo, near_hi_[q]));
            // Not (lo <= x1 <= hi): false for NaN, so NaN counts as outside.
            const __m128d in = _mm_and_pd(_mm_cmpge_pd(x1, box_lo_[q]), _mm_cmple_pd(x1, box_hi_[q]));
            apart |= unsigned(_mm_movemask_pd(sep)) << 2 * q;
            outside |= unsigned(_mm_movemask_pd(in) ^ 3) << 2 * q;
        }
        // Near unless apart on some axis; outside if outside on some axis.
        const unsigned near = ~any_of_three(apart) & 0xFu;
        // A non-finite mass: m - m is NaN, never equal to itself.
        const __m128d m01 = _mm_loadu_pd(mass), m23 = _mm_loadu_pd(mass + 2);
        const __m128d d01 = _mm_sub_pd(m01, m01), d23 = _mm_sub_pd(m23, m23);
        const unsigned bad = unsigned(_mm_movemask_pd(_mm_cmpunord_pd(d01, d01))) |
                             unsigned(_mm_movemask_pd(_mm_cmpunord_pd(d23, d23))) << 2;
        return near | (any_of_three(outside) | bad) << 4;
    }

private:
    // 12 lane bits to 4 particle bits: whether any of a particle's 3 is set.
    static unsigned any_of_three(unsigned b) {
        const unsigned t = b | b >> 1 | b >> 2;
        return (t & 1u) | (t >> 2 & 2u) | (t >> 4 & 4u) | (t >> 6 & 8u);
    }

    __m128d dt_;
    __m128d g_half_dt2_[6], g_dt_[6];
    __m128d near_lo_[6], near_hi_[6], box_lo_[6], box_hi_[6];
};

}  // namespace fountain::spray
