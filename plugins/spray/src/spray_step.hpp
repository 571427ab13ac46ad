// One step of the spray particles: flight (ballistics.hpp), segment casts
// against the colliders, bounces, drains, bounds and lifetime culling.
// Particles are independent, so the TBB loop gives the same bits for any
// thread count; the tallies are integer sums.
#pragma once

#include "ballistics.hpp"
#include "collider_set.hpp"

#include <fountain/wind.h>

#include <cstddef>
#include <cstdint>
#include <limits>

namespace fountain::spray {

struct StepParams {
    double dt = 0.0;
    Vec3 gravity = Vec3::Zero();
    Vec3 bounds_min = Vec3::Zero(), bounds_max = Vec3::Zero();
    double max_age = 0.0;  // 0: unlimited
    double time = 0.0;     // at the start of the step, for the wind's gusts
    const ftn_wind_field* wind = nullptr;  // null: still air
};

struct CollisionParams {
    Drag drag;
    int max_bounces = 8;
    double surface_offset = 1e-6;
    // Query a drop's last contact triangle's region before casting (the
    // same hits, fewer casts; off only to compare the two).
    bool contact_cache = true;
};

// A drop's contact cache: the triangle of its last hit, for the particle id
// it was recorded for. Only a hint: any triangle's region gives the cast's
// answer or none, so a stale or foreign entry changes no result.
struct Contact {
    uint64_t id = ~uint64_t(0);
    uint32_t triangle = kNoContact;
};

// Host-owned storage for one call (xyz interleaved, as in ftn_particles).
struct ParticleArrays {
    size_t count = 0;
    double* position = nullptr;
    double* velocity = nullptr;
    const double* mass = nullptr;
    double* position_prev = nullptr;
    double* age = nullptr;
    // Per particle, or null: drag times this (1); no drag while age is
    // below breakup_age (a jet's coherent column; 0).
    const double* drag_scale = nullptr;
    const double* breakup_age = nullptr;
    uint32_t* fate = nullptr;  // zeroed by the host; only non-zero fates are written
    // Per particle, or null (no contact cache): its id, and its cache entry.
    const uint64_t* id = nullptr;
    Contact* contact = nullptr;
};

struct StepTally {
    static constexpr size_t none = std::numeric_limits<size_t>::max();
    size_t drained = 0;
    size_t culled_bounds = 0;
    size_t culled_age = 0;
    size_t casts = 0;         // Bullet queries: segments that passed a collider's broad phase
    size_t hits = 0;          // collisions resolved (bounces and drains)
    size_t contact_queries = 0;  // segments the contact cache answered (no cast)
    size_t first_bad = none;  // lowest index with a non-finite state (left unchanged)
    size_t fates() const { return drained + culled_bounds + culled_age; }
};

class FreeFlight;

class Stepper {
public:
    Stepper(const ColliderSet& colliders, const CollisionParams& params) : colliders_(colliders), p_(params) {}

    StepTally step(const StepParams& sp, const ParticleArrays& a) const;

    // Moves one particle over dt; returns its fate (0 or FTN_FATE_DRAINED).
    // broad_phase_passed: ColliderSet::may_hit has just passed the first
    // span, so first_hit need not run the grids on it again.
    uint32_t advance(Vec3& x, Vec3& v, double dt, const Vec3& g, size_t& casts, size_t& hits,
                     bool broad_phase_passed = false) const {
        return advance(x, v, dt, g, p_.drag, Vec3::Zero(), casts, hits, broad_phase_passed);
    }
    // The same with this particle's drag and the wind at its start.
    // contact: the particle's last contact triangle (kNoContact: none),
    // tried before a cast and updated by every hit; null: no cache.
    uint32_t advance(Vec3& x, Vec3& v, double dt, const Vec3& g, const Drag& drag, const Vec3& wind, size_t& casts,
                     size_t& hits, bool broad_phase_passed = false, uint32_t* contact = nullptr,
                     size_t* contact_queries = nullptr) const;

private:
    struct Counts {
        size_t drained = 0, bounds = 0, age = 0, casts = 0, hits = 0, contact_queries = 0, bad = StepTally::none;
    };
    // Particles [begin, end): through `fly` (null with drag) where it can,
    // step_one() where not.
    void step_range(const StepParams& sp, const ParticleArrays& a, const FreeFlight* fly, size_t begin, size_t end,
                    Counts& c) const;
    // The full path of particle i: finite check, advance(), fates.
    void step_one(const StepParams& sp, const ParticleArrays& a, size_t i, Counts& c,
                  bool broad_phase_passed = false) const;
    // Particle i's contact triangle slot (reset if recorded for another
    // particle), or null without a cache.
    uint32_t* contact_slot(const ParticleArrays& a, size_t i) const {
        if (!a.contact || !p_.contact_cache) return nullptr;
        Contact& c = a.contact[i];
        if (c.id != a.id[i]) c = {a.id[i], kNoContact};
        return &c.triangle;
    }

    const ColliderSet& colliders_;
    CollisionParams p_;
};

}  // namespace fountain::spray
