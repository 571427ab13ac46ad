// When a drop's flight crosses the plane of the face it hits: the time of
// the crossing (Newton's method in a bisection bracket) and its first
// guess. Used by the bounce in spray_step.cpp (the only includer).
#pragma once

#include "ballistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fountain::spray {

// Time at which the flight crosses the plane through `p` with normal `n`
// (facing the start), given that it starts in front (s(0) >= 0) and ends
// behind (s(T) < 0). Newton's method, kept inside the bracket by bisection;
// it stops when the step is below 1e-15 T or the distance is down to the
// rounding of the positions (no step can improve on that).
inline double crossing_time(const Flight& f, const Vec3& n, const Vec3& p, double T, double guess) {
    const double noise = 8.0 * std::numeric_limits<double>::epsilon() * p.cwiseAbs().maxCoeff();
    double lo = 0.0, hi = T, t = guess;
    for (int it = 0; it < 60; ++it) {
        const double s = n.dot(f.position(t) - p);
        if (std::abs(s) <= noise) return t;
        (s > 0.0 ? lo : hi) = t;
        const double ds = n.dot(f.velocity(t));
        double next = ds != 0.0 ? t - s / ds : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::abs(next - t) <= 1e-15 * T) return next;
        t = next;
    }
    return t;
}

// A first guess for crossing_time: the first root in [0, T] of the plane
// distance without drag, s0 + ds0 t + a t^2 / 2 (the exact answer when drag
// is off), or `fallback` if it has none there. From the chord's fraction
// Newton needs ~14 steps for a particle resting on a face (its distance is
// flat at t = 0); from here one or two.
inline double quadratic_guess(double s0, double ds0, double a, double T, double fallback) {
    double best = INFINITY;
    auto take = [&](double t) {
        if (t >= 0.0 && t <= T && t < best) best = t;
    };
    if (a == 0.0) {
        if (ds0 != 0.0) take(-s0 / ds0);
    } else {
        const double disc = ds0 * ds0 - 2.0 * a * s0;
        if (disc >= 0.0) {
            const double q = -0.5 * (ds0 + std::copysign(std::sqrt(disc), ds0));  // no cancellation
            take(q / (0.5 * a));
            if (q != 0.0) take(s0 / q);
        }
    }
    return best <= T ? best : fallback;
}

}  // namespace fountain::spray
