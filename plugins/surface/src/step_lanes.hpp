// The step's laws for a batch of particles at a time (film_step.cpp): what
// depends on a particle's start state alone is worked out for the whole
// batch in loops over its lanes, whose chains overlap and which the
// compiler runs on vector lanes. The same operations per particle, no FMA,
// nothing reassociated: the same bits as one particle at a time.
#pragma once

#include "film_step.hpp"

#include <algorithm>
#include <cmath>

namespace fountain::surface {

// Momentum flux of Nusselt's half-parabolic profile over rho u^2 h (u the
// mean speed): the mean of (3/2 (2y - y^2))^2 over y in [0, 1] is 6/5.
constexpr double kNusseltMomentum = 6.0 / 5.0;

// (1 - e^{-x}) / x = sum_n (-x)^n / (n + 1)!, n = 0..7: to rounding for
// x < 1/32 (error below x^8 / 9! < 3e-18).
inline double decay_series(double x) {
    return 1 - x * (1.0 / 2 - x * (1.0 / 6 - x * (1.0 / 24 - x * (1.0 / 120 - x * (1.0 / 720 - x * (1.0 / 5040 - x * (1.0 / 40320)))))));
}

// e^{-x} and (1 - e^{-x}) / x (returned in `ratio`) to rounding. The usual
// per-step x = k dt / m is small: there the series replaces the libm call
// and the division.
inline double decay_factors(double x, double& ratio) {
    if (x < 1.0 / 32) {
        ratio = decay_series(x);
        return 1 - x * ratio;
    }
    double em1 = std::expm1(-x);  // e^{-x} = 1 + expm1(-x) is as exact as exp
    ratio = -em1 / x;
    return 1.0 + em1;
}

// decay_factors for the x past the series, kept for the last x: particles
// of one mass on one texel share x, and in texel order they follow each
// other. Same values as working them out afresh.
struct LastDecay {
    double x = -1, decay = 0, ratio = 0;
    double operator()(double x_, double& ratio_) {
        if (x_ != x) decay = decay_factors(x_, ratio), x = x_;
        ratio_ = ratio;
        return decay;
    }
};

// The loop's batches (see step_block).
constexpr size_t kBatch = 8;

// Roughness turns the pull (docs/surface.md, "Model report"): per lane k,
// gravity g less its part along the rough normal np = n + amplitude noise
// (n alone where `rough` is false), then onto the face of normal n.
[[gnu::always_inline]] inline void rough_turn(const double (&n)[3][kBatch], const double (&noise)[3][kBatch],
                                              double amplitude, bool rough, const double (&g)[3],
                                              double (&r)[3][kBatch]) {
    for (size_t k = 0; k < kBatch; ++k) {
        double np[3];
        for (int j = 0; j < 3; ++j) np[j] = rough ? n[j][k] + amplitude * noise[j][k] : n[j][k];
        const double q = (np[0] * g[0] + np[1] * g[1] + np[2] * g[2]) / (np[0] * np[0] + np[1] * np[1] + np[2] * np[2]);
        for (int j = 0; j < 3; ++j) r[j][k] = g[j] - q * np[j];
        const double rn = r[0][k] * n[0][k] + r[1][k] * n[1][k] + r[2][k] * n[2][k];
        for (int j = 0; j < 3; ++j) r[j][k] = r[j][k] - rn * n[j][k];
    }
}

// Model report: the downhill pull of each lane's particle, gravity turned by
// its face's normal n and the roughness noise at its start point, and its
// friction step's factors from its mass and its start texel's trail
// (WetMap::friction_factor's two parts; the pass's trail marks are sign
// bits, which it ignores: any time in the pass gives the same).
struct ReportLanes {
    double n[3][kBatch], noise[3][kBatch];  // set by the loop
    float trail[kBatch];                    // set by the loop: the start texel's trail
    double mass[kBatch];                    // set by the loop
    double acc[3][kBatch];                  // rough_turn's pull
    double x[kBatch], decay[kBatch], gain[kBatch];  // report_friction's
    LastDecay last;  // the factors past the series
};

// The report's friction -k_r v (k_r lowered on wet texels) integrated
// exactly for a constant acceleration a: v' = v decay + a gain, decay =
// e^{-x}, gain = dt (1 - e^{-x}) / x, x = k dt / m. The series' lanes
// (1e-12 < x < 1/32) in one straight loop (no branch in it, so GCC runs it
// on vector lanes), then the others fixed up: past the series decay_factors'
// libm path, with no friction (x <= 1e-12, or NaN) decay 1 and gain dt (v 1
// + a dt is v + a dt, bit for bit). Lanes from `count` on: harmless values.
[[gnu::always_inline]] inline void report_friction(const StepConstants& c, ReportLanes& L, size_t count) {
    const double friction = c.params->friction, dt = c.dt, wet_factor = c.wet->wet_friction_factor();
    // Not unrolled before the loop vectorizer sees it (unrolled, the SLP
    // pass did one lane of it).
#pragma GCC unroll 1
    for (size_t k = 0; k < kBatch; ++k) {
        const double x = friction * WetMap::friction_of_trail(L.trail[k], wet_factor) * dt * (1.0 / L.mass[k]);
        const double ratio = decay_series(x);
        L.x[k] = x, L.decay[k] = 1 - x * ratio, L.gain[k] = ratio * dt;
    }
    for (size_t k = 0; k < count; ++k) {
        const double x = L.x[k];
        if (x > 1e-12 && x < 1.0 / 32) continue;
        if (!(x > 1e-12)) {
            L.decay[k] = 1.0, L.gain[k] = dt;
            continue;
        }
        double ratio;
        L.decay[k] = L.last(x, ratio), L.gain[k] = ratio * dt;
    }
}

// Model film (docs/physics.md): the laws in the film of thickness h around
// a particle. Adhesion holds k_a / (rho h) against the pull off the face;
// the drag is Nusselt's 3 nu / h^2 (steady speed g sin(theta) h^2 /
// (3 nu)); the film pressure adds -grad(g_n h) and, with surface tension,
// the capillary -grad(p) / rho, p = -sigma lap h; roughness only turns the
// downhill pull. They depend on the particle's start state and the field
// alone, so the loop works them out a batch ahead, the divisions and
// square roots for the whole batch at once (FilmLanes: loops over the
// batch, whose chains overlap and which the compiler runs on vector
// lanes; the same operations per particle, no FMA, nothing reassociated,
// so the same bits as one particle at a time).
struct FilmLanes {
    // Per particle, set by the loop: the field's h at the start texel, the
    // particle's own share of it, its drop height (Adhesion), g . n, the
    // face's normal and the roughness noise at the start point.
    double at[kBatch], own[kBatch], height[kBatch], gn[kBatch];
    double n[3][kBatch], noise[3][kBatch];
    // Worked out by film_lanes: the film around the particle h, the hold's
    // thickness and acceleration, the drag's factors, the edge's capillary
    // speed squared, and the pull along the face (gravity, turned by the
    // roughness).
    double h[kBatch], h_hold[kBatch], hold[kBatch], x[kBatch], decay[kBatch], ratio[kBatch];
    double capillary[kBatch], acc[3][kBatch];
    LastDecay last;  // the drag's factors past the series (decay_factors' libm path)
};

[[gnu::always_inline]] inline void film_lanes(const StepConstants& c, FilmLanes& L) {
    const FilmParams& prm = *c.params;
    const double g[3] = {c.gravity.x(), c.gravity.y(), c.gravity.z()};
    for (size_t k = 0; k < kBatch; ++k) {
        // The film around the particle: the field less the particle's own
        // share (it sits on its own kernel's peak; counting it would bias h
        // up by V w_self), and at least that share: a lone drop's floor.
        const double own = L.own[k];
        const double h_texel = std::max(L.at[k], own);
        const double h = std::max(h_texel - own, own);
        // Adhesion holds per unit area of the film around, and the
        // particle's own share as a drop: a lone drop (h_texel = own) is held
        // over its contact disc (height 4r/3), a particle deep in a film by
        // the film's h.
        const double h_hold = (h_texel - own) + L.height[k] * (own / h_texel);
        L.h[k] = h, L.h_hold[k] = h_hold;
        L.hold[k] = prm.adhesion / (prm.density * h_hold);
        // The drag's factors e^{-x} and (1 - e^{-x}) / x (decay_factors; its
        // series here, the rest below).
        const double x = 3.0 * prm.viscosity * c.dt / (h * h);
        const double ratio = decay_series(x);
        L.x[k] = x, L.ratio[k] = ratio, L.decay[k] = 1 - x * ratio;
        // At a convex edge: the film's momentum flux beta rho v^2 h (beta =
        // 6/5, Nusselt's profile) against its surface tension (0 when
        // surface_tension is).
        L.capillary[k] = prm.surface_tension / (kNusseltMomentum * prm.density * h);
        for (int j = 0; j < 3; ++j) L.acc[j][k] = g[j] - L.gn[k] * L.n[j][k];
    }
    for (size_t k = 0; k < kBatch; ++k) {
        if (L.x[k] < 1.0 / 32) continue;
        L.decay[k] = L.last(L.x[k], L.ratio[k]);
    }
    if (!(prm.roughness_amplitude > 0)) return;
    // Roughness turns the pull: gravity less its part along the rough
    // normal, onto the face, with the length of the smooth face's pull
    // (turned, never lengthened: nothing on a level face).
    double r[3][kBatch], len[kBatch], pull[kBatch];
    rough_turn(L.n, L.noise, prm.roughness_amplitude, true, g, r);
    for (size_t k = 0; k < kBatch; ++k) {
        len[k] = r[0][k] * r[0][k] + r[1][k] * r[1][k] + r[2][k] * r[2][k];
        pull[k] = L.acc[0][k] * L.acc[0][k] + L.acc[1][k] * L.acc[1][k] + L.acc[2][k] * L.acc[2][k];
    }
    for (size_t k = 0; k < kBatch; ++k) len[k] = std::sqrt(len[k]), pull[k] = std::sqrt(pull[k]);
    for (size_t k = 0; k < kBatch; ++k) {
        const double t = pull[k] / len[k];
        if (len[k] > 0)
            for (int j = 0; j < 3; ++j) L.acc[j][k] = r[j][k] * t;
    }
}

}  // namespace fountain::surface
