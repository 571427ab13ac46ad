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
    // The host may have written the particles since the last step
    // (FTN_STEP_PARTICLES_EDITED): "not moved" no longer means "still at
    // rest on its face", so no asleep drop is skipped unchecked.
    bool particles_edited = false;
};

struct CollisionParams {
    Drag drag;
    int max_bounces = 8;
    double surface_offset = 1e-6;
    // Query a drop's last contact triangle's region before casting (the
    // same hits, fewer casts; off only to compare the two).
    bool contact_cache = true;
    // A drop resting on a face keeps it as its support from step to step
    // (slides on its plane, or stays at rest under static friction) instead
    // of falling off it and being caught again every step. Off: the model
    // before (for tests and benchmarks that compare the two).
    bool keep_contact = true;
};

// A drop's contact word (its "contact" channel): kNoContact, or the
// triangle of its last hit (ContactRegions numbering, kContactTriangle's
// bits), with kSupported while the drop rests on that triangle's face
// (kBackSide: on the side the region's normal points away from) and
// kAsleep while it is at rest there, held by that face's static friction
// or by the faces of a concave corner, under the module's gravity. The
// triangle alone is a hint for the contact cache (any triangle's region
// gives the cast's answer or none); the flags are the drop's state.
constexpr uint32_t kBackSide = 1u << 29, kAsleep = 1u << 30, kSupported = 1u << 31;
inline bool is_supported(uint32_t c) { return c != kNoContact && (c & kSupported) != 0; }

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
    // Per particle, or null (no contacts kept): its contact word.
    uint32_t* contact = nullptr;
};

struct StepTally {
    static constexpr size_t none = std::numeric_limits<size_t>::max();
    size_t drained = 0;
    size_t culled_bounds = 0;
    size_t culled_age = 0;
    size_t casts = 0;         // Bullet queries: segments that passed a collider's broad phase
    size_t hits = 0;          // collisions resolved (bounces and drains)
    size_t contact_queries = 0;  // segments the contact cache answered (no cast)
    size_t supported = 0;        // steps of drops on their support (no fall, no cast)
    size_t grid_queries = 0;     // segments past the slabs that the grid's lists answered (no cast)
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
    // contact: the particle's contact word (kNoContact: none): its support
    // first, its triangle tried before a cast; updated by every hit; null:
    // no contacts kept. first: the first span's first hit, if the contact
    // cache has already found it (the drop is not supported).
    uint32_t advance(Vec3& x, Vec3& v, double dt, const Vec3& g, const Drag& drag, const Vec3& wind, size_t& casts,
                     size_t& hits, bool broad_phase_passed = false, uint32_t* contact = nullptr,
                     size_t* contact_queries = nullptr, size_t* supported = nullptr,
                     const Hit* first = nullptr) const;

    // Whether a drop at x with velocity v and contact word c stays at rest
    // over the step: asleep, v zero (a kick wakes it), and still just above
    // its face's plane (a check of the state's consistency that reads 40
    // bytes of the face, for a drop the host has moved between steps; the
    // vectorised pass skips it for drops that have not moved, asleep()).
    bool at_rest(uint32_t c, const Vec3& x, const Vec3& v) const {
        if (!is_supported(c) || !(c & kAsleep) || v[0] != 0.0 || v[1] != 0.0 || v[2] != 0.0) return false;
        return above_face(c, x);
    }

private:
    // Whether x lies just above the plane of contact word c's face: beyond
    // the plane test's rounding, within twice the surface offset.
    bool above_face(uint32_t c, const Vec3& x) const {
        const ContactRegions& r = colliders_.regions();
        const uint32_t t = c & kContactTriangle;
        const double above = (c & kBackSide ? -1.0 : 1.0) * (r.normal(t).dot(x) - r.offset(t));
        return above > r.plane_margin(t) && above <= 2.0 * p_.surface_offset;
    }
    // Whether contact word c holds its drop asleep on its face. A drop falls
    // asleep only just above its face (above_face), so one that is asleep
    // and has not moved since the last step left it there (its position
    // still where that step started, in position_prev; velocity zero) is at
    // rest without reading its face again; one the host has moved or kicked
    // between steps is checked (at_rest) or woken.
    static bool asleep(uint32_t c) {
        return ((c & (kSupported | kAsleep)) == (kSupported | kAsleep)) & (c != kNoContact);
    }
    struct Counts {
        size_t drained = 0, bounds = 0, age = 0, casts = 0, hits = 0, contact_queries = 0, supported = 0,
               grid_queries = 0, bad = StepTally::none;
    };
    // The step of a drop (without drag) resting on the face of its contact
    // word c: on that plane, under gravity's part along it and Coulomb
    // friction. False (x, v untouched) where the face cannot tell: it does
    // not press against gravity, the drop is not on it or moves off its
    // plane, or the path leaves the part of the face where nothing else
    // can be hit; the full path takes those.
    bool supported_step(Vec3& x, Vec3& v, double dt, const Vec3& g, uint32_t& c) const;
    // Whether x lies on the face of contact word c: over its triangle,
    // within twice the surface offset above its plane (and beyond the plane
    // test's rounding).
    bool on_face(uint32_t c, const Vec3& x) const;
    // Particles [begin, end): through `fly` (null with drag) where it can,
    // step_one() where not.
    void step_range(const StepParams& sp, const ParticleArrays& a, const FreeFlight* fly, size_t begin, size_t end,
                    Counts& c) const;
    // The full path of particle i: finite check, advance(), fates (first:
    // as for advance()).
    void step_one(const StepParams& sp, const ParticleArrays& a, size_t i, Counts& c,
                  bool broad_phase_passed = false, const Hit* first = nullptr) const;
    // Particle i's contact word, or null when none are kept.
    static uint32_t* contact_slot(const ParticleArrays& a, size_t i) { return a.contact ? a.contact + i : nullptr; }

    const ColliderSet& colliders_;
    CollisionParams p_;
};

}  // namespace fountain::spray
