// How the spray tests set up the real host (fountain_testing's ModuleHost)
// around the spray module: its configuration, the scene's meshes and
// settings, gathered before the host loads them.
#pragma once

#include "module_host.hpp"
#include "spray_module.hpp"
#include "test_meshes.hpp"

#include <fountain/module.hpp>
#include <fountain/random.h>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace fountain::spray {

using testing::Fates;
using testing::ModuleConfig;
using testing::ModuleHost;

inline const ftn_module_desc* spray_type() { return sdk::module_descriptor<SprayModule>(); }

struct SpraySetup {
    ModuleConfig config;
    std::vector<geometry::Mesh> meshes;
    testing::SceneSettings scene;  // dt 0.01 s, bounds +-100 m, gravity -9.81 z, seed 1

    SpraySetup() { scene.name = "spray"; }
    void add_geometry(geometry::Mesh m) { meshes.push_back(std::move(m)); }
    // The error loading this scene gives ("" if it loads).
    std::string error() const { return ModuleHost::create_error(spray_type(), config, meshes, scene); }
};

inline SprayModule& spray_of(ModuleHost& h) { return h.instance<SprayModule>(); }

// The store's positions, 3 per particle.
inline std::vector<double> positions(const ModuleHost& h) {
    const ParticleStore& s = *const_cast<ModuleHost&>(h).module().particles();
    return {s.position(), s.position() + 3 * s.size()};
}

// The mesh with this restitution, friction and sink flag.
inline geometry::Mesh with_material(geometry::Mesh m, double e, double mu, bool sink = false) {
    m.restitution = e;
    m.friction = mu;
    m.sink = sink;
    return m;
}

// A scene of one bumpy ground ("ground") of restitution e and friction mu.
inline SpraySetup ground_scene(const testing::BumpyGround& g, double e, double mu) {
    SpraySetup s;
    s.add_geometry(with_material(g.mesh("ground"), e, mu));
    return s;
}

// Drops 0.05-1.05 m over a bumpy ground (0.2 m in from its edges), falling,
// bouncing, resting and sliding into its pits; appended to x, v.
inline void rain(const testing::BumpyGround& g, size_t n, uint64_t seed, std::vector<Eigen::Vector3d>& x,
                 std::vector<Eigen::Vector3d>& v) {
    for (size_t i = 0; i < n; ++i) {
        auto u = [&](int k) { return ftn_random_uniform(seed, 0, i, 0, k); };
        const double px = 0.2 + (g.size() - 0.4) * u(0), py = 0.2 + (g.size() - 0.4) * u(1);
        x.emplace_back(px, py, g.height(px, py) + 0.05 + u(2));
        v.emplace_back(u(3) - 0.5, u(4) - 0.5, -u(5));
    }
}

}  // namespace fountain::spray
