#include "film_step.hpp"

#include <cmath>
#include <numbers>

namespace fountain::surface {

Adhesion Adhesion::of(double mass, double k_a, double density) {
    Adhesion a;
    a.radius = std::cbrt(3.0 * mass / (4.0 * std::numbers::pi * density));
    a.accel = k_a * std::numbers::pi * a.radius * a.radius / mass;
    a.inv_mass = 1.0 / mass;
    return a;
}

namespace {

// e^{-x} and (1 - e^{-x}) / x (returned in `ratio`) to rounding. The usual
// per-step x = k dt / m is small: there a Taylor series of the ratio (error
// below x^8 / 9! < 3e-18 for x < 1/32) replaces the libm call and the division.
inline double decay_factors(double x, double& ratio) {
    if (x < 1.0 / 32) {
        // (1 - e^{-x}) / x = sum_n (-x)^n / (n + 1)!, n = 0..7
        ratio = 1 - x * (1.0 / 2 - x * (1.0 / 6 - x * (1.0 / 24 - x * (1.0 / 120 - x * (1.0 / 720 - x * (1.0 / 5040 - x * (1.0 / 40320)))))));
        return 1 - x * ratio;
    }
    double em1 = std::expm1(-x);  // e^{-x} = 1 + expm1(-x) is as exact as exp
    ratio = -em1 / x;
    return 1.0 + em1;
}

}  // namespace

Vec3 rough_normal(const StepConstants& c, const Vec3& n, const Vec3& p) {
    const FilmParams& prm = *c.params;
    if (prm.roughness_amplitude <= 0) return n;
    return n + prm.roughness_amplitude * (*c.noise)(p * c.inv_roughness_scale);
}

StepResult step_particle(const StepConstants& c, const Adhesion& adh, FilmState& s, FrictionCache& fc, uint32_t texel) {
    const FilmMesh& mesh = *c.mesh;
    const FilmTriangle& f = mesh.tri(s.tri);
    const Vec3& n = f.n;
    StepResult out;

    // §2.5: gravity pulling away from the outer side beyond what adhesion holds.
    s.vel -= s.vel.dot(n) * n;  // keep the velocity tangential against rounding
    if (c.gravity.dot(n) > adh.accel) {
        out.fate = FilmFate::Detach;
        return out;
    }

    // §2.1: tangential gravity for the (rough) normal, then onto the true plane.
    Vec3 np = rough_normal(c, n, mesh.point(s.tri, s.u, s.v));
    Vec3 acc = c.gravity - (np.dot(c.gravity) / np.dot(np)) * np;
    acc -= acc.dot(n) * n;

    // Friction -k_r v, lowered on wet texels, integrated exactly for a
    // constant acceleration: v' = v e^{-x} + a dt (1 - e^{-x}) / x, x = k dt / m.
    const double factor = c.wet->friction_factor(texel);
    if (factor != fc.factor || adh.inv_mass != fc.mass) {
        double k = c.params->friction * factor;
        double x = k * c.dt * adh.inv_mass;
        fc.factor = factor, fc.mass = adh.inv_mass;
        if (x > 1e-12) {
            fc.decay = decay_factors(x, fc.gain);
            fc.gain *= c.dt;
            fc.frictionless = false;
        } else {
            fc.frictionless = true;  // v' = v + a dt
        }
    }
    if (!fc.frictionless) s.vel = s.vel * fc.decay + acc * fc.gain;
    else s.vel += acc * c.dt;

    EdgeHold hold{adh.accel, adh.radius, c.gravity, c.sharp_cos};
    WalkEnd end = walk(mesh, hold, c.params->max_crossings, c.dt, s, &out.crossings);
    if (end != WalkEnd::Stay) out.fate = FilmFate::Detach;
    return out;
}

}  // namespace fountain::surface
