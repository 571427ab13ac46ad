// The step loop and the queries. Loading is scene_binding.cpp, moving
// particles between modules transitions.cpp, the host's services
// host_services.cpp, the counts mass_ledger.cpp, restarts restart.cpp.
#include "sim/simulation.hpp"

#include "sim/simulation_impl.hpp"
#include "scene/emitter_desc.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>

namespace fountain {

// ---------------------------------------------------------------------------
// Module

const void* Module::capability(const char* id) const {
    if (!desc_.get_capability || !instance_) return nullptr;
    return desc_.get_capability(instance_, id);
}

double Module::mass() const {
    if (store_) return store_->total_mass();
    if (!desc_.field_mass) return 0.0;
    ftn_field_mass fm{};
    fm.struct_size = sizeof fm;
    desc_.field_mass(instance_, &fm);
    return fm.held;
}

Simulation::Simulation() : impl_(std::make_unique<Impl>()) {}

Simulation::~Simulation() {
    if (!impl_) return;
    for (auto& m : impl_->modules)
        if (m->instance_) m->desc_.destroy(m->instance_);
}

ftn_step_info Simulation::Impl::step_info() const {
    ftn_step_info s{};
    s.struct_size = sizeof s;
    s.dt = scene.dt;
    s.time = time;
    s.step = step_index;
    s.seed = scene.seed;
    for (int k = 0; k < 3; ++k) {
        s.gravity[k] = scene.gravity[k];
        s.bounds_min[k] = scene.bounds_min[k];
        s.bounds_max[k] = scene.bounds_max[k];
    }
    return s;
}

// ---------------------------------------------------------------------------
// Stepping

bool Simulation::Impl::particles_fit(size_t n) const {
    double held = double(n);
    for (const auto& m : modules)
        if (m->store_) held += double(m->store_->size());
    for (const Batch& b : staged) held += double(b.mass.size());
    return held <= (options.max_particles > 0 ? options.max_particles : max_particles_in_memory());
}

void Simulation::Impl::emit_from_emitters() {
    for (size_t ei = 0; ei < emitters.size(); ++ei) {
        Emitter& e = emitters[ei];
        Module* pool = pools[ei];
        std::function<double(double)> draw;
        if (pool)
            draw = [&](double kg) {
                const auto* api = static_cast<const ftn_heightfield_api*>(pool->capability(FTN_CAP_HEIGHTFIELD));
                double taken = 0;
                char err[512] = "";
                if (api->withdraw(pool->instance_, kg, &taken, err, sizeof err) != FTN_OK)
                    module_failed(*pool, "withdraw", err);
                if (!std::isfinite(taken) || taken < 0 || taken > kg * (1 + 1e-9))
                    throw PluginError(fmt::format("module '{}' ({}): withdraw of {} kg gave {} kg", pool->name_,
                                                  pool->type_, kg, taken));
                return taken;
            };
        e.emit(time, scene.dt, scene.seed, next_id, emitted_batch, draw);
        size_t n = emitted_batch.size();
        if (!n) continue;
        if (!particles_fit(n))
            throw std::runtime_error(fmt::format(
                "emitter '{}': its {} new particles would make the stores hold more than this machine's memory "
                "holds (is nothing draining or culling them, or is particle_mass too small?)",
                e.desc().name, n));
        std::vector<uint64_t> ids(n);
        for (size_t i = 0; i < n; ++i) ids[i] = next_id++;
        ledger.enter(emitted_batch.mass.data(), n, pool != nullptr);
        Module* target = find(e.desc().module);
        // A nozzle's drops: into the target's channels of those names, where it has them.
        std::vector<std::pair<size_t, std::vector<std::byte>>> extras;
        const std::pair<const char*, const std::vector<double>*> drops[] = {
            {"diameter", &emitted_batch.diameter},
            {"drag_scale", &emitted_batch.drag_scale},
            {"breakup_age", &emitted_batch.breakup_age},
            {"white_water", &emitted_batch.white_water}};
        for (const auto& [name, values] : drops) {
            const size_t k = values->size() == n ? target->store_->find(name) : SIZE_MAX;
            if (k == SIZE_MAX || k < ParticleStore::StandardCount) continue;
            const ChannelBuffer& c = target->store_->channel(k);
            if (c.scalar != FTN_F64 || c.components != 1) continue;
            std::vector<std::byte> bytes(n * sizeof(double));
            std::memcpy(bytes.data(), values->data(), bytes.size());
            extras.emplace_back(k, std::move(bytes));
        }
        insert(*target, n, emitted_batch.position.data(), emitted_batch.velocity.data(), emitted_batch.mass.data(),
               nullptr, ids.data(), nullptr, FTN_INSERT_EMITTER, e.desc().name, extras.empty() ? nullptr : &extras);
    }
}

namespace {

// The index of the first particle with a mass that is not positive and
// finite, or a non-finite position or velocity (not checked for particles
// whose `fate` says they leave); size() if none.
//
// The host asks this twice a step of every store, so blocks of particles
// are tested first without a branch a value (on the doubles' bits; the
// compiler makes vectors of it), and only a block where some value is off
// (perhaps a leaving particle's) particle by particle.
size_t first_bad_particle(const ParticleStore& s, const uint32_t* fate = nullptr) {
    const double *x = s.position(), *v = s.velocity(), *m = s.mass();
    auto bits = [](const double* d, size_t j) {
        uint64_t b;
        std::memcpy(&b, d + j, sizeof b);
        return b;
    };
    // Bit 63 of (b & exponent) + 2^52 is set only where every exponent bit
    // is (Inf, NaN); of b | (b - 1) where b is negative or +0.
    constexpr uint64_t kExponent = 0x7FF0000000000000ull, kCarry = uint64_t(1) << 52;
    constexpr size_t kBlock = 64;
    for (size_t begin = 0; begin < s.size(); begin += kBlock) {
        const size_t end = std::min(s.size(), begin + kBlock);
        uint64_t off = 0;
        for (size_t j = 3 * begin; j < 3 * end; ++j)
            off |= ((bits(x, j) & kExponent) + kCarry) | ((bits(v, j) & kExponent) + kCarry);
        for (size_t k = begin; k < end; ++k) {
            const uint64_t b = bits(m, k);
            off |= b | (b - 1) | ((b & kExponent) + kCarry);
        }
        if (!(off >> 63)) continue;
        for (size_t k = begin; k < end; ++k) {
            bool ok = m[k] > 0 && std::isfinite(m[k]);
            if (!fate || fate[k] == FTN_FATE_STAY)
                for (int c = 0; c < 3; ++c) ok = ok && std::isfinite(x[3 * k + c]) && std::isfinite(v[3 * k + c]);
            if (!ok) return k;
        }
    }
    return s.size();
}

std::string describe_particle(const ParticleStore& s, size_t k) {
    const double *x = s.position() + 3 * k, *v = s.velocity() + 3 * k;
    return fmt::format("particle {} (id {}) has mass {} kg, position ({}, {}, {}), velocity ({}, {}, {})", k, s.id()[k],
                       s.mass()[k], x[0], x[1], x[2], v[0], v[1], v[2]);
}

}  // namespace

void Simulation::Impl::check_step_output(const Module& m) const {
    const size_t k = first_bad_particle(*m.store_, m.store_->fate());
    if (k < m.store_->size())
        throw PluginError(fmt::format("module '{}' ({}): after its step {} (a NaN, Inf or non-positive mass is never "
                                      "passed on or written)",
                                      m.name_, m.type_, describe_particle(*m.store_, k)));
}

void Simulation::Impl::account_user_writes() {
    for (size_t i = 0; i < modules.size(); ++i) {
        const ParticleStore* s = modules[i]->store_.get();
        if (!s) continue;
        const size_t k = first_bad_particle(*s);
        if (k < s->size())
            throw std::invalid_argument(fmt::format(
                "module '{}': {}: values written through a view must be finite, masses positive",
                modules[i]->name_, describe_particle(*s, k)));
        ledger.book_user_write(i, s->total_mass());
    }
}

void Simulation::add_injected(double kg) {
    if (!std::isfinite(kg)) throw std::invalid_argument(fmt::format("injected mass {} kg is not finite", kg));
    impl_->ledger.inject(kg);
}

void Simulation::step() { step_with(0u); }

void Simulation::step_with(uint32_t host_flags) {
    Impl& I = *impl_;
    I.account_user_writes();
    for (auto& e : script_emitters) e(*this, I.scene.dt);
    if (on_mark) on_mark(nullptr);
    I.emit_from_emitters();

    ftn_step_info info = I.step_info();
    for (auto& mp : I.modules) {
        Module& m = *mp;
        char err[1024] = {0};
        ftn_status st;
        info.flags = (m.edited_ ? FTN_STEP_PARTICLES_EDITED : 0u) | host_flags;
        m.edited_ = false;
        if (m.store_) {
            ParticleStore& s = *m.store_;
            s.reset_fate();
            if (!(m.desc_.flags & FTN_MODULE_WRITES_PREV) && s.size())
                std::memcpy(s.position_prev(), s.position(), 3 * s.size() * sizeof(double));
            ftn_particles view = s.view();
            st = m.desc_.step(m.instance_, &info, &view, err, sizeof err);
        } else {
            st = m.desc_.step(m.instance_, &info, nullptr, err, sizeof err);
        }
        if (st != FTN_OK) I.module_failed(m, "step", err);
        if (m.store_) I.check_step_output(m);
        if (on_mark) on_mark(&m);
        if (on_module_step) on_module_step(*this, m);
    }
    for (auto& mp : I.modules)
        if (mp->store_) I.route_exits(*mp);
    I.run_claims();
    I.flush_staged();

    I.step_index += 1;
    I.time = static_cast<double>(I.step_index) * I.scene.dt;  // no accumulated rounding
    I.ledger.rest(I.modules);
    if (on_step) on_step(*this);
}

void Simulation::step_frame() {
    Impl& I = *impl_;
    // Only the frame's last step is followed by a read (outputs, views),
    // unless scripts may look in between.
    const bool hooks = on_step || on_module_step || !script_emitters.empty();
    for (int i = 0; i < I.steps_per_frame; ++i)
        step_with(!hooks && i + 1 < I.steps_per_frame ? FTN_STEP_UNREAD : 0u);
    I.frame += 1;
}

double Simulation::time() const { return impl_->time; }
double Simulation::dt() const { return impl_->scene.dt; }
double Simulation::frame_rate() const { return impl_->scene.frame_rate; }
int Simulation::frame() const { return impl_->frame; }
int Simulation::frame_count() const {
    return static_cast<int>(std::lround(impl_->scene.duration * impl_->scene.frame_rate));
}
int Simulation::steps_per_frame() const { return impl_->steps_per_frame; }
uint64_t Simulation::seed() const { return impl_->scene.seed; }
const OutputSettings& Simulation::output() const { return impl_->scene.output; }
const std::string& Simulation::scene_path() const { return impl_->scene.file; }
const std::vector<std::unique_ptr<geometry::Mesh>>& Simulation::geometry() const { return impl_->meshes; }

std::vector<Module*> Simulation::modules() const {
    std::vector<Module*> out;
    for (const auto& m : impl_->modules) out.push_back(m.get());
    return out;
}

Module* Simulation::module(const std::string& name) const { return impl_->find(name); }

Ledger Simulation::ledger() const { return impl_->ledger.totals(impl_->modules); }

nlohmann::ordered_json Simulation::ledger_json() const { return MassLedger::json(ledger()); }

std::vector<TransitionStats> Simulation::transitions() const {
    std::vector<TransitionStats> out;
    for (const auto& t : impl_->transitions) {
        TransitionStats s = t->stats;
        s.name = t->name;
        out.push_back(s);
    }
    return out;
}

nlohmann::ordered_json Simulation::stats() const {
    const Impl& I = *impl_;
    nlohmann::ordered_json j;
    j["frame"] = I.frame;
    j["time"] = I.time;
    nlohmann::ordered_json mods = nlohmann::ordered_json::object();
    for (size_t i = 0; i < I.modules.size(); ++i) {
        const Module& m = *I.modules[i];
        nlohmann::ordered_json r;
        r["type"] = m.type_;
        r["particles"] = m.store_ ? m.store_->size() : 0;
        r["mass"] = m.store_ ? m.store_->total_mass() : I.ledger.held_since_start(i, m.mass());
        mods[m.name_] = r;
    }
    j["modules"] = mods;
    nlohmann::ordered_json tr = nlohmann::ordered_json::object();
    for (const auto& t : I.transitions) tr[t->name] = {{"count", t->stats.count}, {"mass", t->stats.mass}};
    j["transitions"] = tr;
    j["ledger"] = ledger_json();
    return j;
}

void Simulation::emit(const std::string& name, size_t n, const double* position, const double* velocity,
                      const double* mass, const EmitFrom& from) {
    Impl& I = *impl_;
    Module* m = I.find(name);
    if (!m) throw std::invalid_argument("emit: unknown module '" + name + "'");
    if (!m->store_) throw std::invalid_argument("emit: module '" + name + "' (" + m->type_ + ") holds no particles");
    for (size_t i = 0; i < n; ++i) {
        if (!(mass[i] > 0) || !std::isfinite(mass[i]))
            throw std::invalid_argument(fmt::format("emit: mass[{}] = {} must be positive and finite", i, mass[i]));
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(position[3 * i + k]) || !std::isfinite(velocity[3 * i + k]))
                throw std::invalid_argument(fmt::format("emit: particle {} has a non-finite position or velocity", i));
    }
    std::vector<uint64_t> ids(n);
    for (size_t i = 0; i < n; ++i) ids[i] = I.next_id++;
    I.insert(*m, n, position, velocity, mass, nullptr, ids.data(), from.tags, from.origin, from.source);
    for (size_t i = 0; i < I.modules.size(); ++i)
        if (I.modules[i].get() == m) I.ledger.enter_at_rest(i, mass, n);
}

}  // namespace fountain
