#include "sim/mass_ledger.hpp"

#include "sim/simulation.hpp"

#include <algorithm>
#include <cmath>

namespace fountain {

double Ledger::imbalance() const {
    // Recirculated water is in alive and missing from held at once: not a
    // term of the balance, but a scale of it (a closed loop emits no new water).
    return (emitted + injected - alive - held - drained - culled) /
           std::max(emitted + std::abs(injected) + recirculated, 1e-30);
}

void MassLedger::start(const Modules& modules) {
    held0_.assign(modules.size(), 0.0);
    for (size_t i = 0; i < modules.size(); ++i)
        if (!modules[i]->has_particles()) held0_[i] = modules[i]->mass();
}

void MassLedger::rest(const Modules& modules) {
    alive_at_rest_.assign(modules.size(), 0.0);
    for (size_t i = 0; i < modules.size(); ++i)
        if (const ParticleStore* s = modules[i]->particles()) alive_at_rest_[i] = s->total_mass();
}

void MassLedger::enter(const double* mass, size_t n, bool drawn_from_pool) {
    RunningSum& line = drawn_from_pool ? counts_.recirculated : counts_.emitted;
    for (size_t k = 0; k < n; ++k) line.add(mass[k]);
}

void MassLedger::enter_at_rest(size_t i, const double* mass, size_t n) {
    enter(mass, n, false);
    for (size_t k = 0; k < n; ++k) alive_at_rest_[i] += mass[k];
}

Ledger MassLedger::totals(const Modules& modules) const {
    Ledger l;
    l.emitted = counts_.emitted.value();
    l.drained = counts_.drained.value();
    l.culled = counts_.culled.value();
    l.injected = counts_.injected.value();
    l.recirculated = counts_.recirculated.value();
    for (size_t i = 0; i < modules.size(); ++i) {
        const Module& m = *modules[i];
        if (const ParticleStore* s = m.particles()) {
            const double alive = s->total_mass();
            l.alive += alive;
            l.injected += alive - alive_at_rest_[i];  // written since the host last let go
        } else if (m.desc().field_mass) {
            ftn_field_mass fm{};
            fm.struct_size = sizeof fm;
            m.desc().field_mass(m.instance(), &fm);
            l.held += held_since_start(i, fm.held);
            l.drained += fm.drained;
        }
    }
    return l;
}

nlohmann::ordered_json MassLedger::json(const Ledger& l) {
    return {{"emitted", l.emitted}, {"alive", l.alive},     {"held", l.held},
            {"drained", l.drained}, {"culled", l.culled}, {"injected", l.injected},
            {"recirculated", l.recirculated}, {"imbalance", l.imbalance()}};
}

}  // namespace fountain
