// The spray module (org.fountain.spray): free-flying water particles that
// bounce off, or drain into, the scene's meshes. Entry into the surface film
// or the wave field is claimed by those modules; spray only makes sure its
// particles cross their meshes instead of bouncing off them.
#pragma once

#include "collider_set.hpp"
#include "spray_params.hpp"
#include "spray_step.hpp"

#include <fountain/module.hpp>

#include <memory>
#include <optional>
#include <string>

namespace fountain::spray {

class SprayModule {
public:
    static sdk::ModuleInfo info();

    SprayModule(const sdk::Host& host, const ftn_create_info& info);

    void step(const ftn_step_info& info, sdk::Particles& particles);
    void insert(const ftn_insert_info& info, sdk::Particles& particles, size_t first, size_t count);
    // Restarts: everything the spray has is in its particles (the host's)
    // and its scene; the colliders are rebuilt from the scene.
    void save_state(sdk::StateWriter&) const {}
    void load_state(sdk::StateReader&) {}
    // "fountain.drops/1" (fountain/ext/drops.h): draw these particles as drops.
    const void* capability(const char* id) const;

    // For tests and benchmarks.
    const ColliderSet& colliders() const { return *colliders_; }
    const StepTally& last_tally() const { return tally_; }
    // Off: every segment near a collider is cast (the same results; for
    // tests and benchmarks that compare the two).
    void set_contact_cache(bool on);
    // Off: a resting drop falls off its face and is caught again every
    // step (the model before kept contacts; for tests and benchmarks).
    void set_keep_contact(bool on);

private:
    std::string error_prefix() const { return "spray '" + name_ + "': "; }

    std::string name_;
    SprayParams params_;
    std::unique_ptr<ColliderSet> colliders_;
    std::unique_ptr<Stepper> stepper_;
    StepTally tally_;
    bool cache_ = true, keep_contact_ = true;
    std::optional<Vec3> gravity_;  // of the last step
    ftn_wind_field wind_{};
    bool windy_ = false;
};

}  // namespace fountain::spray
