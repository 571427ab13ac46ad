// Restarts: the whole state of a simulation between steps to a state file
// (state_file.hpp: sections, sizes, checksums) and back.
#include "sim/simulation_impl.hpp"
#include "sim/state_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>

namespace fountain {

namespace {

// What must match between the saving and the loading simulation: the scene
// as validated (defaults and --set applied) without its duration and output
// section, the seed, and the meshes' welded geometry.
uint64_t state_fingerprint(const Simulation::Impl& I) {
    uint64_t h = 1469598103934665603ull;  // FNV-1a
    auto mix = [&h](const void* data, size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    };
    YAML::Node root = YAML::Clone(I.scene.root);
    // Emitters are checked without merging their defaults (parse_emitters);
    // the fingerprint is of the scene with them, as state files always had.
    if (root["emitters"].IsMap())
        for (auto it = root["emitters"].begin(); it != root["emitters"].end(); ++it) {
            YAML::Node em = it->second;
            emitter_schema().validate(em, I.scene.file, "emitters." + it->first.Scalar());
        }
    root.remove("output");
    if (root["simulation"].IsMap()) root["simulation"].remove("duration");
    YAML::Emitter e;
    e << root;
    mix(e.c_str(), e.size());
    mix(&I.scene.seed, sizeof I.scene.seed);
    for (const auto& m : I.meshes) {
        mix(m->name.data(), m->name.size());
        mix(m->vertices.data(), m->vertices.size() * sizeof(double));
        mix(m->triangles.data(), m->triangles.size() * sizeof(uint32_t));
    }
    return h;
}

}  // namespace

void Simulation::check_restartable() const {
    for (const auto& m : impl_->modules)
        if (!m->desc_.save_state || !m->desc_.load_state)
            throw PluginError(fmt::format("module '{}' ({}) cannot save its state for a restart: its plugin has no "
                                          "save_state/load_state (built against plugin ABI 1.0, or not written yet)",
                                          m->name_, m->type_));
}

void Simulation::save_state(const std::string& path) const {
    const Impl& I = *impl_;
    check_restartable();
    StateWriter w;
    StateBytes& clock = w.section("clock");
    clock.value(I.step_index);
    clock.value(static_cast<int64_t>(I.frame));
    const MassLedger::Counts& counts = I.ledger.counts();
    // The sums; their carries follow in the emitters' section (appended).
    // Injected with what users wrote since the host last let go of the stores.
    const double pending = ledger().injected - counts.injected.value();
    clock.value(counts.emitted.sum), clock.value(counts.drained.sum), clock.value(counts.culled.sum),
        clock.value(counts.injected.sum + pending);
    clock.value(I.next_id);
    clock.value(static_cast<uint64_t>(I.modules.size()));
    for (size_t i = 0; i < I.modules.size(); ++i) {
        const Module& m = *I.modules[i];
        StateBytes& b = w.section("module " + m.name_);
        b.value(I.ledger.held0(i));
        const ParticleStore* st = m.store_.get();
        b.value(static_cast<uint64_t>(st ? st->size() : 0));
        b.value(static_cast<uint64_t>(st ? st->channel_count() : 0));
        for (size_t c = 0; st && c < st->channel_count(); ++c) {
            const ChannelBuffer& ch = st->channel(c);
            b.string(ch.name);
            b.value(ch.scalar), b.value(ch.components);
            b.blob(st->data(c), st->size() * ch.stride());
        }
        StateBytes& own = w.section("module " + m.name_ + " (its plugin's part)");
        ftn_state_writer sw{sizeof sw, &own,
                            [](void* ctx, const void* data, size_t n) { static_cast<StateBytes*>(ctx)->raw(data, n); }};
        char err[1024] = {0};
        if (m.desc_.save_state(m.instance_, &sw, err, sizeof err) != FTN_OK) I.module_failed(m, "save_state", err);
    }
    StateBytes& em = w.section("emitters");
    em.value(static_cast<uint64_t>(I.emitters.size()));
    for (const Emitter& e : I.emitters) em.string(e.desc().name), em.value(e.due());
    em.value(counts.recirculated.sum);  // appended: a state saved before recirculation has none (0)
    for (const RunningSum* r : {&counts.emitted, &counts.drained, &counts.culled, &counts.injected, &counts.recirculated})
        em.value(r->carry);  // appended: one saved before the carries has none (0)
    StateBytes& tr = w.section("transitions");
    tr.value(static_cast<uint64_t>(I.transitions.size()));
    for (const auto& t : I.transitions) tr.string(t->name), tr.value(t->stats.count), tr.value(t->stats.mass);
    write_state_file(path, w.finish(state_fingerprint(I)));
}

namespace {

// Floating-point channel data must be finite: a state never resumes NaN or Inf.
void check_finite_channel(StateCursor& c, const ChannelBuffer& ch, const unsigned char* data, size_t n,
                          const std::string& module) {
    auto scan = [&](auto zero) {
        using T = decltype(zero);
        for (size_t k = 0; k < n / sizeof(T); ++k) {
            T v;
            std::memcpy(&v, data + k * sizeof(T), sizeof(T));
            if (!std::isfinite(v))
                c.fail(fmt::format("module '{}': channel '{}' holds {} at particle {} (a state never holds NaN or Inf)",
                                   module, ch.name, static_cast<double>(v), k / ch.components));
        }
    };
    if (ch.scalar == FTN_F64) scan(0.0);
    if (ch.scalar == FTN_F32) scan(0.0f);
}

}  // namespace

void Simulation::load_state(const std::string& path) {
    Impl& I = *impl_;
    if (I.step_index != 0) throw std::runtime_error(path + ": a state loads only into a simulation that has not stepped");
    StateReader r(path);  // every size and checksum checked here
    if (r.fingerprint() != state_fingerprint(I))
        r.fail(fmt::format("it was saved from another scene than {} (or other geometry, seed or --set values; only "
                           "simulation.duration and output may differ)",
                           I.scene.file));
    check_restartable();
    // Read and check everything before changing anything, so a bad file
    // leaves the simulation as it was loaded. (Only a module refusing its
    // own part, which a state of the same scene never makes it do, can
    // leave it half loaded; the error says so.)
    StateCursor c = r.section("clock");
    uint64_t step_index = c.value<uint64_t>("the step");
    int64_t frame = c.value<int64_t>("the frame");
    double emitted = c.finite("the ledger's emitted mass"), drained = c.finite("the ledger's drained mass"),
           culled = c.finite("the ledger's culled mass"), injected = c.finite("the ledger's injected mass");
    uint64_t next_id = c.value<uint64_t>("the ids");
    if (c.value<uint64_t>("the modules") != I.modules.size()) c.fail("it holds another number of modules");
    if (!c.at_end()) c.fail("bytes follow its end");
    if (frame < 0 || frame > INT32_MAX || step_index > (uint64_t(1) << 53)) c.fail("the clock is out of range");
    struct Part {
        size_t size = 0;
        std::vector<std::pair<const unsigned char*, size_t>> channels;
        const unsigned char* own = nullptr;
        size_t own_size = 0;
        double held0 = 0;
    };
    std::vector<Part> parts(I.modules.size());
    std::vector<StateCursor> owns;
    for (size_t i = 0; i < I.modules.size(); ++i) {
        const Module& m = *I.modules[i];
        Part& p = parts[i];
        StateCursor mc = r.section("module " + m.name_);
        p.held0 = mc.finite("the held mass at the start");
        p.size = mc.value<uint64_t>("the particle count");
        uint64_t nch = mc.value<uint64_t>("the channel count");
        const ParticleStore* st = m.store_.get();
        // A plugin that gained a channel (the spray's contact, say) changed
        // its physics too: an older state cannot be resumed, only rerun.
        if (nch != (st ? st->channel_count() : 0))
            mc.fail(fmt::format("module '{}' has other channels ({} saved, {} now): the state was saved by another "
                                "version of its plugin; run the scene again from the start",
                                m.name_, nch, st ? st->channel_count() : 0));
        for (size_t k = 0; k < nch; ++k) {
            const ChannelBuffer& ch = st->channel(k);
            std::string name = mc.string("a channel");
            uint32_t scalar = mc.value<uint32_t>("a channel"), components = mc.value<uint32_t>("a channel");
            if (name != ch.name || scalar != ch.scalar || components != ch.components)
                mc.fail(fmt::format("module '{}': channel {} is '{}', expected '{}'", m.name_, k, name, ch.name));
            size_t n = 0;
            const unsigned char* data = mc.blob("a channel", &n);
            // Division, not multiplication: a damaged count must not overflow into a match.
            if (n % ch.stride() != 0 || n / ch.stride() != p.size)
                mc.fail(fmt::format("module '{}': channel '{}' has the wrong size", m.name_, name));
            check_finite_channel(mc, ch, data, n, m.name_);
            p.channels.emplace_back(data, n);
        }
        if (!mc.at_end()) mc.fail("bytes follow its end");
        StateCursor own = r.section("module " + m.name_ + " (its plugin's part)");
        p.own_size = own.remaining();
        p.own = own.take(p.own_size, "the module's own state");
    }
    StateCursor ec = r.section("emitters");
    if (ec.value<uint64_t>("the emitter count") != I.emitters.size()) ec.fail("it holds another number of emitters");
    std::vector<double> due(I.emitters.size());
    for (size_t i = 0; i < I.emitters.size(); ++i) {
        if (ec.string("an emitter") != I.emitters[i].desc().name) ec.fail("its emitters differ");
        due[i] = ec.finite("an emitter's mass due");
    }
    const double recirculated = ec.at_end() ? 0.0 : ec.finite("the ledger's recirculated mass");
    double carry[5] = {0, 0, 0, 0, 0};  // emitted, drained, culled, injected, recirculated
    if (!ec.at_end())
        for (double& x : carry) x = ec.finite("the ledger's carried rounding");
    if (!ec.at_end()) ec.fail("bytes follow its end");
    StateCursor tc = r.section("transitions");
    if (tc.value<uint64_t>("the transition count") != I.transitions.size()) tc.fail("its transitions differ");
    std::vector<TransitionStats> tstats(I.transitions.size());
    for (size_t i = 0; i < I.transitions.size(); ++i) {
        if (tc.string("a transition") != I.transitions[i]->name) tc.fail("its transitions differ");
        tstats[i].count = tc.value<uint64_t>("a transition");
        tstats[i].mass = tc.finite("a transition's mass");
    }
    if (!tc.at_end()) tc.fail("bytes follow its end");
    if (!r.at_end()) r.fail("sections follow the last one");

    std::vector<double> held0(I.modules.size());
    for (size_t i = 0; i < I.modules.size(); ++i) {
        Module& m = *I.modules[i];
        const Part& p = parts[i];
        char err[1024] = {0};
        if (m.desc_.load_state(m.instance_, p.own, p.own_size, err, sizeof err) != FTN_OK)
            throw PluginError(fmt::format("{}: module '{}' ({}) cannot load its saved state: {} (the simulation is "
                                          "now partly loaded: load the scene again)",
                                          path, m.name_, m.type_, *err ? err : "no message"));
        if (ParticleStore* st = m.store_.get()) {
            st->clear();
            st->append(p.size);
            for (size_t k = 0; k < p.channels.size(); ++k)
                if (p.channels[k].second) std::memcpy(st->data(k), p.channels[k].first, p.channels[k].second);
        }
        held0[i] = p.held0;
    }
    I.ledger.restore({{emitted, carry[0]}, {drained, carry[1]}, {culled, carry[2]}, {injected, carry[3]},
                      {recirculated, carry[4]}},
                     std::move(held0));
    I.ledger.rest(I.modules);
    for (size_t i = 0; i < I.emitters.size(); ++i) I.emitters[i].set_due(due[i]);
    for (size_t i = 0; i < I.transitions.size(); ++i) {
        I.transitions[i]->stats.count = tstats[i].count;
        I.transitions[i]->stats.mass = tstats[i].mass;
    }
    I.step_index = step_index;
    I.time = static_cast<double>(step_index) * I.scene.dt;  // as step() computes it
    I.frame = static_cast<int>(frame);
    I.next_id = next_id;
    // A module's own part is its plugin's to check; what it holds must still
    // be finite mass, or the run would write NaN into every output.
    const Ledger l = ledger();
    for (double v : {l.alive, l.held, l.drained})
        if (!std::isfinite(v))
            throw std::runtime_error(fmt::format("{}: not a usable saved state: a module's own part holds NaN or Inf "
                                                 "mass (the simulation is now partly loaded: load the scene again)",
                                                 path));
}

}  // namespace fountain
