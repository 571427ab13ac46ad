// The engine's C++ API: a scene loaded into module instances, stepped at a
// fixed dt, with transitions routed and every kilogram counted. The CLI and
// the Python module are thin layers over this class.
#pragma once

#include "geometry/mesh.hpp"
#include "plugin/module_types.hpp"
#include "scene/output_settings.hpp"
#include "sim/errors.hpp"
#include "sim/mass_ledger.hpp"
#include "sim/options.hpp"
#include "sim/particle_store.hpp"

#include <fountain/plugin.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace fountain {

// Where particles given to Simulation::emit come from, as the module's
// insert() is told.
struct EmitFrom {
    uint32_t origin = FTN_INSERT_SCRIPT;
    std::string source = "script";
    const uint32_t* tags = nullptr;  // one per particle, or none
};

struct TransitionStats {
    std::string name;  // "film->spray"
    uint64_t count = 0;  // cumulative since start
    double mass = 0;     // cumulative, kg
};

class PluginRegistry;
class Simulation;

// One module instance of the scene.
class Module {
public:
    const std::string& name() const { return name_; }
    const std::string& type() const { return type_; }
    const ftn_module_desc& desc() const { return desc_; }
    bool has_particles() const { return desc_.kind == FTN_MODULE_PARTICLES; }
    ParticleStore* particles() { return store_.get(); }
    const ParticleStore* particles() const { return store_.get(); }
    void* instance() const { return instance_; }
    // A capability table (fountain/ext/*.h) or nullptr.
    const void* capability(const char* id) const;
    // Mass it holds now (particles: sum of masses; fields: held).
    double mass() const;
    // Say that the particles' arrays were (or may have been) written from
    // outside the simulation: its next step carries FTN_STEP_PARTICLES_EDITED.
    void mark_edited() { edited_ = true; }

    struct HostContext;  // the host's per-instance state (host_services.hpp)

private:
    friend class Simulation;
    std::string name_, type_;
    ftn_module_desc desc_{};
    void* instance_ = nullptr;
    std::unique_ptr<ParticleStore> store_;
    std::unique_ptr<HostContext> host_;
    bool edited_ = false;
};

class Simulation {
public:
    // Load and validate a scene file; throws SceneError / PluginError.
    static std::unique_ptr<Simulation> load(const std::string& scene_path, const Options& options = {});
    // The same from YAML text (the Python dict path): `display_name` is used
    // in error messages, relative paths resolve against `base_dir`.
    static std::unique_ptr<Simulation> from_yaml(const std::string& yaml_text, const std::string& display_name,
                                                 const std::string& base_dir, const Options& options = {});
    ~Simulation();

    // One fixed step of dt.
    void step();
    // The steps of one output frame (1 / frame_rate).
    void step_frame();

    double time() const;
    double dt() const;
    double frame_rate() const;
    int frame() const;          // frames completed
    int frame_count() const;    // duration * frame_rate
    int steps_per_frame() const;
    uint64_t seed() const;

    std::vector<Module*> modules() const;
    Module* module(const std::string& name) const;  // nullptr if none
    const std::vector<std::unique_ptr<geometry::Mesh>>& geometry() const;

    Ledger ledger() const;
    std::vector<TransitionStats> transitions() const;
    // The record stats.jsonl holds for the current frame.
    nlohmann::ordered_json stats() const;
    // Its `ledger` part: ledger() with the imbalance, as stats.jsonl writes it.
    nlohmann::ordered_json ledger_json() const;
    const OutputSettings& output() const;
    const std::string& scene_path() const;

    // Add particles to a particle module from a script (counted as
    // emitted). Arrays: 3n, 3n, n. Throws std::invalid_argument.
    void emit(const std::string& module, size_t n, const double* position, const double* velocity,
              const double* mass, const EmitFrom& from = {});

    // Restarts: the whole state between steps (time, particles, the
    // modules' own state, emitters, ledger, transition counts) to a file,
    // and back into a simulation just loaded from the same scene (the
    // duration and the output section may differ; anything else that
    // changes the result is refused). Continuing gives the same bits as
    // never stopping. Throws std::runtime_error naming the file, or
    // PluginError for a module that cannot save or load its state.
    void save_state(const std::string& path) const;
    void load_state(const std::string& path);
    // Throws PluginError if a module cannot save its state (checked by
    // save_state; the CLI asks before a run that ends with one).
    void check_restartable() const;

    // Books water a user added (kg > 0) or removed outside the physics, e.g.
    // a pool height set from Python, as the ledger's `injected` line.
    void add_injected(double kg);

    // Called after each step (Python hooks); an exception propagates.
    std::function<void(Simulation&)> on_step;
    // Called after each module's step, before its leavers are routed (their
    // fates are still in its store): tests watch what leaves.
    std::function<void(Simulation&, Module&)> on_module_step;
    // Extra emitters called at the start of each step with (sim, dt).
    std::vector<std::function<void(Simulation&, double)>> script_emitters;
    // Timing marks (tools/run's StepClock), which read nothing: called with
    // null once a step's script emitters have run, and with each module
    // after its step. Unlike the hooks above they do not keep step_frame
    // from flagging a frame's steps before its last FTN_STEP_UNREAD.
    std::function<void(const Module*)> on_mark;

    struct Impl;

private:
    Simulation();
    // step() with `host_flags` (FTN_STEP_UNREAD from step_frame) added to
    // every module's FTN_STEP_* bits.
    void step_with(uint32_t host_flags);
    std::unique_ptr<Impl> impl_;
};

}  // namespace fountain
