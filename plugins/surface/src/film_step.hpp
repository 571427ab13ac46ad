// One surface particle's step: adhesion test (§2.5), velocity update
// (§2.1 with roughness §2.4 and wetness §2.6), then the walk (§2.3).
#pragma once

#include "edge_walk.hpp"
#include "film_params.hpp"
#include "gradient_noise.hpp"
#include "wet_map.hpp"

namespace fountain::surface {

// Particle radius r = cbrt(3 m / (4 pi rho)) and the adhesion limit
// k_a pi r^2 / m (m/s^2) that pull-off accelerations are compared with.
struct Adhesion {
    double radius = 0;
    double accel = 0;
    double inv_mass = 0;
    static Adhesion of(double mass, double k_a, double density);
};

// The friction step's two factors e^{-x} and dt (1 - e^{-x}) / x for the
// last (mass, friction factor) seen: most texels are fully dry or fully wet,
// so consecutive particles of one mass mostly share them. Same values as
// computing them afresh.
struct FrictionCache {
    double mass = -1, factor = -1;
    double decay = 1, gain = 0;
    bool frictionless = true;
};

struct StepConstants {
    const FilmMesh* mesh = nullptr;
    const FilmParams* params = nullptr;
    const GradientNoise* noise = nullptr;
    const WetMap* wet = nullptr;
    Vec3 gravity = Vec3::Zero();
    double dt = 0;
    double sharp_cos = 0;
    double inv_roughness_scale = 0;  // 1 / roughness.scale (a product in the hot loop, not a division)
};

enum class FilmFate { Stay, Detach };

struct StepResult {
    FilmFate fate = FilmFate::Stay;
    uint32_t crossings = 0;
};

// Advances `s` (mass m) by one step. On Detach the state holds where and with
// which velocity the particle leaves. `adh` is Adhesion::of(m, ...), passed
// in so callers can reuse it for equal masses; `fc` is the caller's (per thread);
// `texel` is c.wet->texel of the particle's start.
StepResult step_particle(const StepConstants& c, const Adhesion& adh, FilmState& s, FrictionCache& fc, uint32_t texel);

// The roughness-perturbed normal of §2.4 at p (unit normal n when off).
Vec3 rough_normal(const StepConstants& c, const Vec3& n, const Vec3& p);

}  // namespace fountain::surface
