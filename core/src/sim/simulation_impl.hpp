// The state behind a Simulation, shared by the files that each own one part
// of it: scene_binding.cpp (build), transitions.cpp (wiring, routing,
// claims, staging), host_services.cpp, restart.cpp and simulation.cpp (the
// step loop and the queries).
#pragma once

#include "scene/scene.hpp"
#include "sim/emitter.hpp"
#include "sim/host_services.hpp"
#include "sim/mass_ledger.hpp"
#include "sim/simulation.hpp"
#include "sim/transitions.hpp"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <memory>
#include <string>
#include <vector>

namespace fountain {

struct Simulation::Impl {
    SceneDesc scene;
    Options options;
    std::unique_ptr<tbb::global_control> threads;
    std::vector<std::unique_ptr<geometry::Mesh>> meshes;
    std::vector<std::unique_ptr<Module>> modules;
    std::vector<std::unique_ptr<Transition>> transitions;
    std::vector<Emitter> emitters;
    std::vector<Module*> pools;  // per emitter: the pool it draws from (`source`), or null
    std::vector<Batch> staged;
    MassLedger ledger;
    uint64_t next_id = 1;
    uint64_t step_index = 0;
    double time = 0;
    int frame = 0;
    int steps_per_frame = 1;
    std::vector<uint32_t> claims;
    std::vector<std::vector<size_t>> per_port;  // scratch of route_exits: leavers per exit port
    std::vector<size_t> removed;                 // scratch: indices leaving a store
    EmittedBatch emitted_batch;

    Module* find(const std::string& name) const {
        for (const auto& m : modules)
            if (m->name_ == name) return m.get();
        return nullptr;
    }
    const geometry::Mesh* mesh(const std::string& name) const {
        for (const auto& m : meshes)
            if (m->name == name) return m.get();
        return nullptr;
    }
    ftn_step_info step_info() const;

    [[noreturn]] void module_failed(const Module& m, const char* what, const char* err) const {
        throw PluginError(fmt::format("module '{}' ({}): {} failed: {}", m.name_, m.type_, what,
                                      err && *err ? err : "no message"));
    }

    // transitions.cpp
    void insert(Module& target, size_t n, const double* pos, const double* vel, const double* mass, const double* prev,
                const uint64_t* ids, const uint32_t* tags, uint32_t origin, const std::string& source,
                const std::vector<std::pair<size_t, std::vector<std::byte>>>* extras = nullptr);
    void stage_from_store(Transition& t, ParticleStore& src, const std::vector<size_t>& which, const uint32_t* tags);
    void flush_staged();
    // Whether n more particles fit: the stores and this step's hand-overs may
    // hold Options::max_particles, else what half the machine's memory holds
    // (a flood or an endless emitter stops with an error, not the memory).
    bool particles_fit(size_t n) const;
    void route_exits(Module& m);
    void run_claims();
    // The scene's transitions, or the module types' default ones.
    void wire_transitions(const std::string& file);

    // simulation.cpp
    // Checks the particle masses a user may have written since the last
    // step (positive, finite) and books the change as injected.
    void account_user_writes();
    // PluginError naming the module and particle if its step left a
    // non-finite value or a non-positive mass in its store.
    void check_step_output(const Module& m) const;
    void emit_from_emitters();

    // scene_binding.cpp: everything from the parsed YAML to created modules
    // and wired transitions, in this order.
    void build(YAML::Node root, const std::string& file, const std::string& base_dir);
    void load_geometry(const std::string& file);
    // Types and schemas first, so transitions can be wired (and hand-over
    // geometry named) before anything is created.
    void make_modules(const std::string& file);
    void create_instances(const std::string& file);
    // An emitter's module and source (a pool) must exist and fit.
    void bind_emitters(const std::string& file);
};

}  // namespace fountain
