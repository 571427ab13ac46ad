// One module under the real host, for tests and benchmarks (as MuJoCo's
// test fixture is for its models): a scene of that module (and a sink per
// wired exit port) is built in code and loaded by Simulation::from_yaml, so
// the schema's defaults and validation, the config_* answers, the particle
// store, spawning, port_connected, hand-over geometry, fates and ledger are
// the engine's own. The module's type is registered from its in-process
// descriptor, so a test can reach the C++ instance.
#pragma once

#include "module_config.hpp"

#include "geometry/mesh.hpp"
#include "sim/simulation.hpp"

#include <fountain/plugin.h>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace fountain::testing {

// The scene around the module (the simulation section, its name, wiring).
struct SceneSettings {
    std::string name = "module";  // the module instance's name
    double dt = 0.01;
    Eigen::Vector3d gravity{0, 0, -9.81};
    Eigen::Vector3d bounds_min{-100, -100, -100}, bounds_max{100, 100, 100};
    uint64_t seed = 1;
    std::string wind;  // simulation.wind as YAML ("{velocity: [1, 0, 0]}"), empty: still air
    int threads = 0;   // 0: TBB's default
    double max_particles = 0;  // Options::max_particles (0: what the memory holds)
    // Exit ports wired to a sink, by port name, with the geometry that sink
    // owns ("": none), which the module then gets as hand-over geometry.
    std::vector<std::pair<std::string, std::string>> connect;
    // Geometry of sinks the module feeds through their entry port (they
    // claim nothing): the module's hand-over geometry, and nothing else.
    std::vector<std::string> handover;
    SceneSettings& with_bounds(double half) {
        bounds_min.setConstant(-half);
        bounds_max.setConstant(half);
        return *this;
    }
};

// A particle that left the module through a fate (port, drained, culled).
struct Left {
    uint64_t id;
    uint32_t fate;
    Eigen::Vector3d position, velocity;
    double mass;
};

// The fates of the last step, as the module set them.
struct Fates {
    size_t reported = 0;  // the module's fate_count
    size_t drained = 0, culled = 0, ports = 0;
};

class ModuleHost {
public:
    // Throws SceneError / PluginError as the engine does for that scene.
    ModuleHost(const ftn_module_desc* type, const ModuleConfig& config = {}, std::vector<geometry::Mesh> meshes = {},
               const SceneSettings& scene = {});
    ~ModuleHost();
    ModuleHost(const ModuleHost&) = delete;
    ModuleHost& operator=(const ModuleHost&) = delete;

    // The error loading that scene gives ("" when it loads).
    static std::string create_error(const ftn_module_desc* type, const ModuleConfig& config = {},
                                    std::vector<geometry::Mesh> meshes = {}, const SceneSettings& scene = {});
    // The scene text the host loads (its file name is "test.yaml").
    static std::string scene_yaml(const ftn_module_desc* type, const ModuleConfig& config,
                                  const SceneSettings& scene);

    Simulation& sim() { return *sim_; }
    Module& module() { return *module_; }
    template <class T>
    T& instance() {
        return *static_cast<T*>(module_->instance());
    }
    const ftn_module_desc& desc() const { return module_->desc(); }

    // Particles through the host's insert (counted as emitted), with the
    // origin and tags a transfer or an emitter would give.
    void emit(size_t n, const double* position, const double* velocity, const double* mass,
              uint32_t origin = FTN_INSERT_EMITTER, const uint32_t* tags = nullptr);
    // One particle; returns its id.
    uint64_t emit(const Eigen::Vector3d& x, const Eigen::Vector3d& v, double mass,
                  uint32_t origin = FTN_INSERT_EMITTER, uint32_t tag = 0);
    void emit(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& v,
              const std::vector<double>& mass);

    // Simulation::step: the module steps, leavers are routed (ports to
    // their sinks, the rest drained or culled) and recorded in left().
    void step();
    void run(int steps);
    const Fates& last_fates() const { return last_; }
    const Fates& total_fates() const { return total_; }
    const std::vector<Left>& left() const { return left_; }
    double time() const { return sim_->time(); }

    // The module's entry port `port` asked about candidate segments prev ->
    // pos (as the host's claim round does); pos and vel are rewritten as the
    // module does. Returns the tags (0: not claimed).
    std::vector<uint32_t> claim(uint32_t port, std::vector<double>& prev, std::vector<double>& pos,
                                std::vector<double>& vel, std::vector<double>& mass, const char* source_type = "spray");

    // The module's own insert() and step() through its descriptor on the
    // host's store, without the host's checks of what is handed over: for
    // tests of the checks a module makes itself, and for benchmarks of the
    // module's step alone (leavers stay, with their fates, as the host has
    // not routed them). The error text goes to `error`.
    ftn_status insert_unchecked(size_t first, size_t count, std::string* error);
    // `flags`: FTN_STEP_* bits the step carries (FTN_STEP_UNREAD: one of a
    // frame's steps before its last, as step_frame sets it).
    ftn_status step_unchecked(std::string* error, uint32_t flags = 0);

    // The particle store (particle modules).
    ParticleStore& particles() { return *module_->particles(); }
    // After writing through particles(): the next step() says so to the
    // module (FTN_STEP_PARTICLES_EDITED), as a script's views do.
    void mark_edited() { module_->mark_edited(); }
    size_t count() const { return module_->particles()->size(); }
    Eigen::Vector3d position(size_t i) const;
    Eigen::Vector3d velocity(size_t i) const;
    Eigen::Vector3d position_prev(size_t i) const;
    void set_velocity(size_t i, const Eigen::Vector3d& v);
    // An extra channel's values (f64 or u32 scalars as T), by name.
    template <class T>
    const T* channel(const std::string& name) const {
        const ParticleStore& s = *module_->particles();
        return static_cast<const T*>(s.data(s.find(name)));
    }

    // What the sink on exit port `port` has received (nullptr if unwired).
    const ParticleStore* spawned(const std::string& port) const;
    double spawned_mass(const std::string& port) const;

    // Log lines the module wrote ("[name] message"), in order.
    const std::vector<std::string>& logs() const;

private:
    struct LogCapture;
    std::shared_ptr<LogCapture> logs_;
    std::unique_ptr<Simulation> sim_;
    Module* module_ = nullptr;
    SceneSettings scene_;
    uint64_t unchecked_steps_ = 0;
    Fates last_, total_;
    std::vector<Left> left_;
};

}  // namespace fountain::testing
