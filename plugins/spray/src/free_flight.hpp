// Drag-free flight of many particles at once: the step's fast path.
//
// Without drag a span is a polynomial, x + v dt + g dt^2/2 and v + g dt. It
// is computed here on the interleaved xyz doubles, four particles (12 lanes)
// at a time, without branches: as SSE2 vectors (part of x86-64 itself), or
// AVX2 or AVX-512 vectors where the CPU has them (checked once); on other
// CPUs one lane at a time, in the same order. All do the
// same operations in the same order as Flight::position / velocity with
// c = 0, without contraction (the file is built with -ffp-contract=off, so
// no FMA even where AVX-512 has one), so the bits are the same.
//
// A particle whose segment's bounds meet the colliders' bounds is flagged
// for the broad phase, and one whose new position is not inside the scene
// bounds for the full path (Stepper::advance: broad phase, Bullet, bounces,
// fates). A non-finite position or velocity makes the new position
// non-finite, which is never inside, so the full path also catches those
// (and reports them).
#pragma once

#include "ballistics.hpp"

#include <cstddef>
#include <cstdint>

namespace fountain::spray {

class FreeFlight {
public:
    static constexpr size_t kChunk = 64;  // particles per call of fly()

    // Widest: the widest the CPU has; Baseline: SSE2 on x86 (the portable
    // one elsewhere); Portable: one lane at a time. The same bits (tests).
    enum class Kernel { Widest, Baseline, Portable };

    // near_lo/near_hi: the colliders' union bounds; box_lo/box_hi: the
    // scene bounds.
    // asleep: the contact word's bits of a particle asleep on its face
    // (Stepper's kSupported | kAsleep; 0: none is kept).
    FreeFlight(const Vec3& g, double dt, const Vec3& near_lo, const Vec3& near_hi, const Vec3& box_lo,
               const Vec3& box_hi, Kernel kernel = Kernel::Widest, uint32_t asleep = 0);

    // Flies `count` particles (a multiple of 4, at most kChunk) of the
    // arrays (x, v: 3 doubles each; mass: 1), writes the old x to prev and
    // the old v to v_old, and sets in flag[p / 4], for particle p: bit p % 4
    // if its segment's bounds meet the colliders' bounds (it needs the broad
    // phase), bit 4 + p % 4 if it is outside the scene bounds or not finite.
    // The full path starts again from x in prev and v in v_old. still[p / 4]
    // bit p % 4: the particle had not moved (x was equal to prev before the
    // call, every axis) and its velocity was zero.
    // contact (the particles' contact words, or null): a particle whose word
    // has every bit of `asleep` (not kNoContact), that has not moved to the
    // bit (x the same bits as prev, v all zero bits), is near the colliders
    // and inside the box, is kept: x, v and prev are left as they are (what
    // its flight undone would give), its near bit is cleared and kept[p / 4]
    // bit p % 4 set (kept may be null where contact is).
    void fly(size_t count, double* x, double* v, double* prev, double* v_old, const double* mass, uint8_t* flag,
             uint8_t* still, const uint32_t* contact = nullptr, uint8_t* kept = nullptr) const;

private:
    // The 12-lane patterns (lane j: particle j / 3, axis j % 3).
    struct Lanes {
        // 24 lanes (8 particles) for AVX-512; the first 12 for the others.
        alignas(64) double g_half_dt2[24], g_dt[24], near_lo[24], near_hi[24], box_lo[24], box_hi[24];
        double dt;
        uint32_t asleep;
    };
    // The arrays of one call.
    struct Arrays {
        double *x, *v, *prev, *v_old;
        const double* mass;
        uint8_t *flag, *still, *kept;
        const uint32_t* contact;
    };
    static void fly_portable(const Lanes& l, size_t count, const Arrays& a);
    static void fly_sse2(const Lanes& l, size_t count, const Arrays& a);
    static void fly_avx2(const Lanes& l, size_t count, const Arrays& a);
    static void fly_avx512(const Lanes& l, size_t count, const Arrays& a);

    Lanes lanes_;
    void (*fly_)(const Lanes&, size_t, const Arrays&) = fly_portable;
};

}  // namespace fountain::spray
