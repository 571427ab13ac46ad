// How the pool tests set up the real host (fountain_testing's ModuleHost)
// around the pool module (scene type `wave`): the configuration, meshes and
// wired ports gathered first (PoolSetup), then the host with the module's
// class at hand and what its ports spawned, step by step (Pool).
#pragma once

#include "module_host.hpp"
#include "test_meshes.hpp"
#include "pool_module.hpp"

#include <fountain/module.hpp>

#include <array>
#include <memory>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace fountain::wave::testing {

using fountain::testing::ModuleConfig;
using fountain::testing::ModuleHost;

constexpr double kPoolDt = 0.005;

// The particles one port spawned in one step.
struct Spawned {
    uint32_t port;
    std::vector<double> position, velocity, mass;
};

inline const char* port_name(uint32_t port) { return sdk::module_descriptor<PoolModule>()->ports[port].name; }

struct PoolSetup {
    ModuleConfig config;
    std::vector<geometry::Mesh> meshes;
    std::set<uint32_t> connected;  // exit ports wired to a sink
    double dt = kPoolDt;
    Eigen::Vector3d gravity{0, 0, -9.81};
    double max_particles = 0;  // the host's (0: what the memory holds)

    template <class T>
    void set(const std::string& path, const T& value) {
        config.set(path, value);
    }
    void map(const std::string& path) { config.map(path); }
    void add_mesh(geometry::Mesh m) { meshes.push_back(std::move(m)); }
    void connect(uint32_t port) { connected.insert(port); }

    // The scene: instance "basin", seed 7; `handover` (at most one mesh) is
    // owned by the overflow port's sink, so the module gets it as hand-over.
    fountain::testing::SceneSettings scene(const std::vector<std::string>& handover = {}) const {
        if (handover.size() > 1 || (!handover.empty() && !connected.count(PoolModule::kOverflow)))
            throw std::invalid_argument("PoolSetup: hand-over geometry needs the overflow port wired, one mesh");
        fountain::testing::SceneSettings s;
        s.name = "basin";
        s.dt = dt;
        s.gravity = gravity;
        s.seed = 7;
        s.max_particles = max_particles;
        for (uint32_t p : connected)
            s.connect.emplace_back(port_name(p), p == PoolModule::kOverflow && !handover.empty() ? handover[0] : "");
        return s;
    }
};

class Pool {
public:
    explicit Pool(const PoolSetup& setup, const std::vector<std::string>& handover = {})
        : host_(std::make_unique<ModuleHost>(sdk::module_descriptor<PoolModule>(), setup.config, setup.meshes,
                                             setup.scene(handover))),
          connected_(setup.connected) {}
    // The error loading that scene gives ("" if it loads).
    static std::string error(const PoolSetup& setup) {
        return ModuleHost::create_error(sdk::module_descriptor<PoolModule>(), setup.config, setup.meshes,
                                        setup.scene());
    }

    PoolModule* operator->() { return &host_->instance<PoolModule>(); }
    PoolModule& operator*() { return host_->instance<PoolModule>(); }
    ModuleHost& host() { return *host_; }

    // One step of the host; what each wired port spawned in it is appended to spawned.
    void step() {
        std::vector<size_t> before;
        for (uint32_t p : connected_) before.push_back(count(p));
        host_->step();
        size_t k = 0;
        for (uint32_t p : connected_) {
            const ParticleStore& s = *host_->spawned(port_name(p));
            const size_t from = before[k++];
            if (s.size() == from) continue;
            spawned.push_back({p, {s.position() + 3 * from, s.position() + 3 * s.size()},
                               {s.velocity() + 3 * from, s.velocity() + 3 * s.size()},
                               {s.mass() + from, s.mass() + s.size()}});
        }
    }
    double spawned_mass(uint32_t port) const { return host_->spawned_mass(port_name(port)); }
    const std::vector<std::string>& log() const { return host_->logs(); }

    std::vector<Spawned> spawned;

private:
    size_t count(uint32_t port) const { return host_->spawned(port_name(port))->size(); }
    std::unique_ptr<ModuleHost> host_;
    std::set<uint32_t> connected_;
};

// Where the host locates the `basin` module's key `path` ("damping") in the
// scene it loads for `setup`: "test.yaml:LINE:COLUMN" of its value.
inline std::string location_of(const PoolSetup& setup, const std::string& key) {
    const std::string scene =
        ModuleHost::scene_yaml(sdk::module_descriptor<PoolModule>(), setup.config, setup.scene());
    const std::string needle = "\n    " + key + ":";
    const size_t at = scene.find(needle);
    if (at == std::string::npos) throw std::invalid_argument("no key " + key + " in\n" + scene);
    size_t line = 1;
    for (size_t i = 0; i <= at; ++i) line += scene[i] == '\n';
    size_t value = at + needle.size();
    while (scene[value] == ' ') ++value;
    return "test.yaml:" + std::to_string(line) + ":" + std::to_string(value - at);
}

// Whether `e` is the host's error at a place in the scene
// ("test.yaml:LINE:COLUMN: error: "), then `who` (the module's errors:
// "modules.basin (wave): "; the schema's: "modules.basin."), then `then`.
inline bool located_error(const std::string& e, const std::string& then = "",
                          const std::string& who = "modules.basin (wave): ") {
    static const std::regex place(R"(^test\.yaml:[1-9][0-9]*:[1-9][0-9]*: error: )");
    std::smatch m;
    return std::regex_search(e, m, place) && e.compare(size_t(m.length(0)), who.size() + then.size(), who + then) == 0;
}

}  // namespace fountain::wave::testing
