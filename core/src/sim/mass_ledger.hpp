// Every kilogram of water: what came in (emitted, injected), where it is
// (alive in particle stores, held by fields) and what left (drained,
// culled). The host books each movement here, in one place per kind.
#pragma once

#include <fountain/running_sum.hpp>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <memory>
#include <vector>

namespace fountain {

class Module;

struct Ledger {
    // injected: water a user added (or removed, < 0) outside the physics:
    // Python writes to particle masses or a pool's height.
    double emitted = 0, alive = 0, held = 0, drained = 0, culled = 0, injected = 0;
    // recirculated: water emitters drew from a pool (`source`), cumulative.
    // It is not new water: it left held and is in alive (or further on), so
    // emitted + injected = alive + held + drained + culled still holds.
    double recirculated = 0;
    double imbalance() const;
};

class MassLedger {
public:
    using Modules = std::vector<std::unique_ptr<Module>>;

    // The counts the host keeps itself (the rest it asks the modules), each
    // with its rounding carried: a long run adds millions of masses.
    struct Counts {
        RunningSum emitted, drained, culled, injected, recirculated;
    };

    // After create: what each field holds at the start is not emitted water,
    // so held counts from there.
    void start(const Modules& modules);
    // The stores' masses now, when the host lets go of them (end of a step,
    // an emit, a load): a change since then is a user's write.
    void rest(const Modules& modules);
    // Books the change of module i's particle mass since rest() as injected.
    void book_user_write(size_t i, double mass_now) {
        counts_.injected.add(mass_now - alive_at_rest_[i]);
        alive_at_rest_[i] = mass_now;
    }

    // Water that entered through an emitter or emit(): new, or drawn from a
    // pool (moved: held drops, alive rises). The one place `emitted` grows.
    void enter(const double* mass, size_t n, bool drawn_from_pool);
    // The same into module i's store at rest (emit() between steps).
    void enter_at_rest(size_t i, const double* mass, size_t n);
    void drain(double kg) { counts_.drained.add(kg); }
    void cull(double kg) { counts_.culled.add(kg); }
    void inject(double kg) { counts_.injected.add(kg); }

    // A field's mass counted from its start: the one route for "held".
    double held_since_start(size_t i, double held_now) const { return held_now - held0_[i]; }

    // The balance now: the host's counts plus what the modules hold.
    Ledger totals(const Modules& modules) const;
    // The `ledger` record of stats.jsonl.
    static nlohmann::ordered_json json(const Ledger& l);

    // Restarts.
    const Counts& counts() const { return counts_; }
    double held0(size_t i) const { return held0_[i]; }
    void restore(const Counts& c, std::vector<double> held0) {
        counts_ = c;
        held0_ = std::move(held0);
    }

private:
    Counts counts_;
    std::vector<double> held0_;          // per module (fields)
    std::vector<double> alive_at_rest_;  // per module (particles)
};

}  // namespace fountain
