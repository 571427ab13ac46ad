// Spray particle-steps per second at 10k, 100k and 1M particles over a bumpy
// 10 x 10 m ground where ~10% of them fly within its bounding slab, on 1 and
// 2 threads; and, in the same run, the naive peer: every particle a 5 mm
// btRigidBody sphere in a btDiscreteDynamicsWorld (mesh-only collision
// filter) at 1k and 10k. The Tunnel runs throw particles down at 2 and 20 m/s
// from 1-3 m for 1 s at 60 Hz and report the fraction that ends below the
// ground (tunnelled).
// The module runs under the real host (fountain_testing's ModuleHost); the
// timed step is the module's own through its descriptor on the host's store
// (ModuleHost::step_unchecked), without the host's checks and routing.
//   bench_spray --benchmark_counters_tabular=true
#include "module_host.hpp"
#include "spray_module.hpp"
#include "test_meshes.hpp"

#include <fountain/random.h>

#include <benchmark/benchmark.h>
#include <btBulletDynamicsCommon.h>
#include <tbb/global_control.h>

#include <cstring>
#include <functional>
#include <memory>
#include <vector>

using namespace fountain::spray;
using fountain::testing::ModuleConfig;
using fountain::testing::ModuleHost;
using fountain::testing::SceneSettings;
using Eigen::Vector3d;

namespace {

constexpr double kDt = 0.01;
constexpr int kResetEvery = 20;  // steps from the start state per window (0.2 s)

const fountain::testing::BumpyGround& ground() {
    static const fountain::testing::BumpyGround g(100, 10.0, 0.0, 0.3, 17);  // 20k triangles, z in [0, 0.3]
    return g;
}

struct Scene {
    std::vector<Vector3d> x, v;
};

// 10% start within 0.3 m above the ground (so their segments reach cells
// that hold triangles and go to Bullet), 90% higher up, in 1.5..10 m;
// velocities uniform in [-2, 2]^3 m/s.
// n particles; one(i, u, x, v) sets particle i from u(k), its k-th uniform
// draw of stream `seed`.
template <class F>
Scene generate(size_t n, uint64_t seed, F one) {
    Scene s;
    s.x.resize(n);
    s.v.resize(n);
    for (size_t i = 0; i < n; ++i) one(i, [&](int k) { return ftn_random_uniform(seed, 0, i, 0, k); }, s.x[i], s.v[i]);
    return s;
}

Scene make_scene(size_t n) {
    return generate(n, 3, [](size_t i, auto u, Vector3d& x, Vector3d& v) {
        const double px = 0.5 + 9 * u(0), py = 0.5 + 9 * u(1);
        const double z = i % 10 == 0 ? ground().height(px, py) + 0.01 + 0.29 * u(2) : 1.5 + 8.5 * u(2);
        x = Vector3d(px, py, z);
        v = Vector3d(4 * u(3) - 2, 4 * u(4) - 2, 4 * u(5) - 2);
    });
}

// Down at `speed` from 1-3 m: a test of tunnelling, not of speed.
Scene make_drop(size_t n, double speed) {
    Scene s;
    for (size_t i = 0; i < n; ++i) {
        auto u = [&](int k) { return ftn_random_uniform(4, 0, i, 0, k); };
        s.x.emplace_back(1 + 8 * u(0), 1 + 8 * u(1), 1 + 2 * u(2));
        s.v.emplace_back(2 * u(3) - 1, 2 * u(4) - 1, -speed);
    }
    return s;
}

// `setup` may change the parameters and the scene (wind) before the host loads them.
std::unique_ptr<ModuleHost> make_spray(const Scene& s, double dt,
                                       const std::function<void(ModuleConfig&, SceneSettings&)>& setup = {},
                                       const fountain::testing::BumpyGround& on = ground()) {
    ModuleConfig config;
    SceneSettings scene;
    scene.name = "spray";
    scene.dt = dt;
    fountain::geometry::Mesh mesh = on.mesh("ground");
    mesh.restitution = 0.3;
    mesh.friction = 0.3;
    if (setup) setup(config, scene);
    auto h = std::make_unique<ModuleHost>(fountain::sdk::module_descriptor<SprayModule>(), config,
                                          std::vector<fountain::geometry::Mesh>{std::move(mesh)}, scene);
    h->emit(s.x, s.v, std::vector<double>(s.x.size(), 1e-4));
    return h;
}

// The module's step (see the top); an error ends the benchmark.
void step(benchmark::State& state, ModuleHost& h) {
    std::string error;
    if (h.step_unchecked(&error) != FTN_OK) state.SkipWithError(error.c_str());
}

// Tunnelled: over the ground's area and below its surface. Particles that
// bounced off the ground's edge and fell past it are not counted.
struct Tunnelling {
    double tunnelled = 0, off_ground = 0;
};
Tunnelling tunnelling(const std::vector<Vector3d>& x) {
    size_t below = 0, off = 0;
    const double size = ground().size();
    for (const Vector3d& p : x) {
        if (p.x() < 0 || p.y() < 0 || p.x() > size || p.y() > size) ++off;
        else if (p.z() < ground().height(p.x(), p.y()) - 1e-4) ++below;
    }
    return {double(below) / double(x.size()), double(off) / double(x.size())};
}

// Steps in windows of kResetEvery from the start state (so every size sees
// the same physics), calling after_step() after each.
template <class F>
void run_windows(benchmark::State& state, ModuleHost& h, F after_step) {
    fountain::ParticleStore& p = h.particles();
    const std::vector<double> x0(p.position(), p.position() + 3 * p.size()),
        v0(p.velocity(), p.velocity() + 3 * p.size());
    int steps = 0;
    for (auto _ : state) {
        if (steps++ % kResetEvery == 0) {
            state.PauseTiming();
            std::memcpy(p.position(), x0.data(), x0.size() * sizeof(double));
            std::memcpy(p.velocity(), v0.data(), v0.size() * sizeof(double));
            state.ResumeTiming();
        }
        step(state, h);
        after_step();
    }
}

void BM_Spray(benchmark::State& state) {
    const size_t n = size_t(state.range(0));
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(1)));
    const Scene scene = make_scene(n);
    auto h = make_spray(scene, kDt);
    h->instance<SprayModule>().set_contact_cache(state.range(2) != 0);
    size_t hits = 0, casts = 0, cached = 0;
    run_windows(state, *h, [&] {
        hits += h->instance<SprayModule>().last_tally().hits;
        casts += h->instance<SprayModule>().last_tally().casts;
        cached += h->instance<SprayModule>().last_tally().contact_queries;
    });
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
    state.counters["cast_fraction"] = double(casts) / double(state.iterations() * n);
    state.counters["cached"] = double(cached) / double(state.iterations() * n);
    state.counters["hits_per_step"] = double(hits) / double(state.iterations());
}
// What air costs: 100k particles of the same scene, 1 thread, drag off (the
// vectorised free flight), quadratic and linear drag, the same in a steady
// wind, and in a gusty wind (fountain/wind.h evaluated per particle-step).
void BM_SprayAir(benchmark::State& state) {
    const size_t n = 100000;
    const int air = int(state.range(0));
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    auto h = make_spray(make_scene(n), kDt, [air](ModuleConfig& config, SceneSettings& scene) {
        if (air >= 1) {
            config.set("drag.linear", 0.05);
            config.set("drag.quadratic", 0.03);
        }
        if (air == 2) scene.wind = "{velocity: [2, 0, 0]}";
        if (air >= 3) scene.wind = "{velocity: [2, 0, 0], gust: {amplitude: 1, scale: 4, period: 2.5}}";
    });
    run_windows(state, *h, [] {});
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
}
BENCHMARK(BM_SprayAir)
    ->ArgNames({"air"})  // 0 none, 1 drag, 2 drag + wind, 3 drag + gusts
    ->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Iterations(2 * kResetEvery)
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// Whole windows of kResetEvery steps, so every size sees the same physics.
// cache 0: without the contact cache (the same results).
BENCHMARK(BM_Spray)
    ->ArgNames({"particles", "threads", "cache"})
    ->Args({10000, 1, 1})->Args({10000, 2, 1})->Args({10000, 1, 0})->Iterations(10 * kResetEvery)
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_Spray)
    ->ArgNames({"particles", "threads", "cache"})
    ->Args({100000, 1, 1})->Args({100000, 2, 1})->Iterations(2 * kResetEvery)
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_Spray)
    ->ArgNames({"particles", "threads", "cache"})
    ->Args({1000000, 1, 1})->Args({1000000, 1, 0})->Args({1000000, 2, 1})->Args({10000000, 2, 1})
    ->Iterations(kResetEvery)
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// The naive peer: a dynamics world of rigid spheres over the same ground.
class RigidSpheres {
public:
    explicit RigidSpheres(const Scene& s, const fountain::testing::BumpyGround& on = ground()) {
        mesh_ = on.mesh("ground");
        arrays_ = std::make_unique<btTriangleIndexVertexArray>(
            int(mesh_.triangles.size() / 3), reinterpret_cast<int*>(mesh_.triangles.data()), 3 * int(sizeof(int)),
            int(mesh_.vertices.size() / 3), mesh_.vertices.data(), 3 * int(sizeof(double)));
        ground_shape_ = std::make_unique<btBvhTriangleMeshShape>(arrays_.get(), true);
        world_ = std::make_unique<btDiscreteDynamicsWorld>(&dispatcher_, &broadphase_, &solver_, &config_);
        world_->setGravity(btVector3(0, 0, -9.81));
        ground_ = std::make_unique<btRigidBody>(0.0, nullptr, ground_shape_.get());
        ground_->setRestitution(0.3);
        ground_->setFriction(0.3);
        world_->addRigidBody(ground_.get(), kMesh, kSphere);
        btVector3 inertia;
        sphere_.calculateLocalInertia(1e-4, inertia);
        for (size_t i = 0; i < s.x.size(); ++i) {
            btTransform t(btQuaternion::getIdentity(), btVector3(s.x[i].x(), s.x[i].y(), s.x[i].z()));
            btRigidBody::btRigidBodyConstructionInfo ci(1e-4, nullptr, &sphere_, inertia);
            ci.m_startWorldTransform = t;
            ci.m_restitution = 0.3;
            ci.m_friction = 0.3;
            auto body = std::make_unique<btRigidBody>(ci);
            body->setLinearVelocity(btVector3(s.v[i].x(), s.v[i].y(), s.v[i].z()));
            body->setActivationState(DISABLE_DEACTIVATION);
            world_->addRigidBody(body.get(), kSphere, kMesh);  // spheres touch only the mesh
            bodies_.push_back(std::move(body));
        }
    }
    ~RigidSpheres() {
        for (auto& b : bodies_) world_->removeRigidBody(b.get());
        world_->removeRigidBody(ground_.get());
    }
    void step(double dt) { world_->stepSimulation(dt, 0); }
    std::vector<Vector3d> positions() const {
        std::vector<Vector3d> out;
        for (const auto& b : bodies_) {
            const btVector3& p = b->getWorldTransform().getOrigin();
            out.emplace_back(p.x(), p.y(), p.z());
        }
        return out;
    }

private:
    static constexpr int kMesh = 1, kSphere = 2;
    fountain::geometry::Mesh mesh_;
    btDefaultCollisionConfiguration config_;
    btCollisionDispatcher dispatcher_{&config_};
    btDbvtBroadphase broadphase_;
    btSequentialImpulseConstraintSolver solver_;
    btSphereShape sphere_{0.005};
    std::unique_ptr<btTriangleIndexVertexArray> arrays_;
    std::unique_ptr<btBvhTriangleMeshShape> ground_shape_;
    std::unique_ptr<btDiscreteDynamicsWorld> world_;
    std::unique_ptr<btRigidBody> ground_;
    std::vector<std::unique_ptr<btRigidBody>> bodies_;
};

void BM_RigidSpherePeer(benchmark::State& state) {
    const size_t n = size_t(state.range(0));
    RigidSpheres peer(make_scene(n));
    for (auto _ : state) peer.step(kDt);
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
}
// The same window of kResetEvery steps from the same start (the spheres that
// tunnel fall away below the ground afterwards and would cost less).
BENCHMARK(BM_RigidSpherePeer)
    ->ArgName("particles")
    ->Arg(1000)
    ->Arg(10000)
    ->Iterations(kResetEvery)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// 1 s at 60 Hz of particles thrown down at the ground; counts tunnelling.
constexpr double kDropDt = 1.0 / 60.0;
constexpr int kDropSteps = 60;

void BM_TunnelSpray(benchmark::State& state) {
    const Scene s = make_drop(size_t(state.range(0)), double(state.range(1)));
    Tunnelling t;
    for (auto _ : state) {
        auto h = make_spray(s, kDropDt);
        for (int i = 0; i < kDropSteps; ++i) step(state, *h);
        std::vector<Vector3d> x;
        for (size_t i = 0; i < h->count(); ++i) x.push_back(h->position(i));
        t = tunnelling(x);
    }
    state.counters["tunnelled"] = t.tunnelled;
    state.counters["off_ground"] = t.off_ground;
}
BENCHMARK(BM_TunnelSpray)
    ->ArgNames({"particles", "speed"})
    ->ArgsProduct({{10000}, {2, 20}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

void BM_TunnelRigidSpheres(benchmark::State& state) {
    const Scene s = make_drop(size_t(state.range(0)), double(state.range(1)));
    Tunnelling t;
    for (auto _ : state) {
        RigidSpheres peer(s);
        for (int i = 0; i < kDropSteps; ++i) peer.step(kDropDt);
        t = tunnelling(peer.positions());
    }
    state.counters["tunnelled"] = t.tunnelled;
    state.counters["off_ground"] = t.off_ground;
}
BENCHMARK(BM_TunnelRigidSpheres)
    ->ArgNames({"particles", "speed"})
    ->ArgsProduct({{10000}, {2, 20}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// Collision-heavy: drops raining onto and resting on a bumpy ground of 10k
// triangles (71 x 71 cells over 10 x 10 m, z in [0, 0.3] like the scene
// above). Three quarters start 0.05-1.05 m above the ground and have landed,
// bounced and come to rest (or slid into the ground's pits) by the time the
// timing starts; a quarter start 2.5-4 m up and rain down during it. Both
// the spray and the rigid-sphere peer fly kRainSettle steps untimed from the
// same start, then the timed kRainSteps (one per iteration).
// A later window (kRainLate steps untimed) finds nearly every drop at rest
// in the ground's pits and creases.
constexpr int kRainSettle = 60, kRainSteps = 40, kRainLate = 300;

const fountain::testing::BumpyGround& rain_ground() {
    static const fountain::testing::BumpyGround g(71, 10.0, 0.0, 0.05, 23);  // 10082 triangles
    return g;
}

Scene make_rain(size_t n) {
    return generate(n, 5, [](size_t i, auto u, Vector3d& x, Vector3d& v) {
        const double px = 0.5 + 9 * u(0), py = 0.5 + 9 * u(1);
        const double above = i % 4 == 0 ? 2.5 + 1.5 * u(2) : 0.05 + u(2);
        x = Vector3d(px, py, rain_ground().height(px, py) + above);
        v = Vector3d(u(3) - 0.5, u(4) - 0.5, -u(5));
    });
}

// Where the drops are after a run: resting (within 1 mm of the ground,
// slower than 1 cm/s), in the air, or off the ground's area.
void count_rain(benchmark::State& state, ModuleHost& h) {
    size_t resting = 0, off = 0;
    for (size_t i = 0; i < h.count(); ++i) {
        const Vector3d x = h.position(i);
        if (x.x() < 0 || x.y() < 0 || x.x() > 10 || x.y() > 10) ++off;
        else if (x.z() < rain_ground().height(x.x(), x.y()) + 1e-3 && h.velocity(i).norm() < 0.01) ++resting;
    }
    state.counters["resting"] = double(resting) / double(h.count());
    state.counters["off_ground"] = double(off) / double(h.count());
}

// A fingerprint of the store's channels after a run (FNV-1a over their
// bytes, its low 52 bits so that a counter holds it exactly): two builds or
// thread counts give the same value only for the same bits. hint false
// takes of the contact channel only the drops' flags (supported, asleep,
// back side), not the triangle of a drop without them, which is only a hint
// for the contact cache (the motion does not depend on it).
double state_hash(ModuleHost& h, bool hint) {
    const fountain::ParticleStore& p = h.particles();
    uint64_t x = 1469598103934665603ull;
    auto mix = [&x](const void* data, size_t n) {
        for (size_t k = 0; k < n; ++k) x = (x ^ static_cast<const unsigned char*>(data)[k]) * 1099511628211ull;
    };
    for (size_t c = 0; c < p.channel_count(); ++c) {
        if (!hint && p.channel(c).name == "contact") {
            const auto* w = static_cast<const uint32_t*>(p.data(c));
            for (size_t i = 0; i < p.size(); ++i) {
                const uint32_t state = is_supported(w[i]) ? w[i] : 0u;
                mix(&state, sizeof state);
            }
        } else {
            mix(p.data(c), p.size() * p.channel(c).stride());
        }
    }
    return double(x & ((uint64_t(1) << 52) - 1));
}

// The same over the drops' kinematics alone (positions, velocities,
// previous positions): equal for the same motion whatever the contact words.
double kinematics_hash(ModuleHost& h) {
    fountain::ParticleStore& p = h.particles();
    uint64_t x = 1469598103934665603ull;
    for (const double* d : {p.position(), p.velocity(), p.position_prev()}) {
        const auto* b = reinterpret_cast<const unsigned char*>(d);
        for (size_t k = 0; k < 3 * p.size() * sizeof(double); ++k) x = (x ^ b[k]) * 1099511628211ull;
    }
    return double(x & ((uint64_t(1) << 52) - 1));
}

void BM_SprayRain(benchmark::State& state) {
    const size_t n = size_t(state.range(0));
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, size_t(state.range(1)));
    auto h = make_spray(make_rain(n), kDt, {}, rain_ground());
    h->instance<SprayModule>().set_contact_cache(state.range(2) == 1 || state.range(2) == 2);
    h->instance<SprayModule>().set_keep_contact(state.range(2) >= 2);
    const int settle = state.range(3) ? kRainLate : kRainSettle;
    for (int i = 0; i < settle; ++i) step(state, *h);
    size_t hits = 0, casts = 0, cached = 0, supported = 0, grid = 0;
    for (auto _ : state) {
        step(state, *h);
        const StepTally& t = h->instance<SprayModule>().last_tally();
        hits += t.hits;
        casts += t.casts;
        cached += t.contact_queries;
        supported += t.supported;
        grid += t.grid_queries;
    }
    const double drop_steps = double(state.iterations() * n);
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
    state.counters["casts"] = double(casts) / drop_steps;
    state.counters["cached"] = double(cached) / drop_steps;
    state.counters["grid"] = double(grid) / drop_steps;  // answered by the grid's lists (no cast)
    state.counters["hits"] = double(hits) / drop_steps;
    state.counters["supported"] = double(supported) / drop_steps;
    const ContactRegions& r = h->instance<SprayModule>().colliders().regions();
    state.counters["region_bytes_per_triangle"] = double(r.bytes()) / double(r.size());
    state.counters["grid_marked_cells"] = double(h->instance<SprayModule>().colliders().grid(0).marked_cells());
    state.counters["grid_bytes"] = double(h->instance<SprayModule>().colliders().grid(0).bytes());
    count_rain(state, *h);
    state.counters["state_hash"] = state_hash(*h, true);
    state.counters["motion_hash"] = state_hash(*h, false);
    state.counters["kinematics_hash"] = kinematics_hash(*h);
    const uint32_t* w = h->channel<uint32_t>("contact");
    size_t asleep = 0;
    for (size_t i = 0; i < h->count(); ++i) asleep += is_supported(w[i]) && (w[i] & kAsleep);
    state.counters["asleep"] = double(asleep);
}
// contact 0: every segment near the ground is cast, and a resting drop
// falls and is caught again every step (the code before the contact cache);
// 1: the contact cache (the same results as 0); 2: resting drops keep their
// face as support (the model now; other results, see test_contact_cache);
// 3: the same without the contact cache (the same results as 2: the cases
// with 3 are there to check the bits, with 1 thread too).
BENCHMARK(BM_SprayRain)
    ->ArgNames({"particles", "threads", "contact", "late"})
    ->Args({10000, 1, 0, 0})->Args({10000, 1, 1, 0})->Args({10000, 1, 2, 0})->Args({10000, 2, 2, 0})
    ->Args({10000, 1, 3, 0})->Args({10000, 2, 3, 0})
    ->Args({10000, 2, 1, 1})->Args({10000, 2, 2, 1})
    ->Args({100000, 2, 1, 0})->Args({100000, 2, 2, 0})->Args({100000, 1, 2, 0})->Args({100000, 2, 3, 0})
    ->Args({1000000, 2, 1, 0})->Args({1000000, 2, 2, 0})->Args({1000000, 1, 2, 0})->Args({1000000, 2, 3, 0})
    ->Args({10000000, 2, 2, 0})  // ~2.3 GB
    ->Iterations(kRainSteps)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_RigidSphereRain(benchmark::State& state) {
    const size_t n = size_t(state.range(0));
    RigidSpheres peer(make_rain(n), rain_ground());
    const int settle = state.range(1) ? kRainLate : kRainSettle;
    for (int i = 0; i < settle; ++i) peer.step(kDt);
    for (auto _ : state) peer.step(kDt);
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
}
BENCHMARK(BM_RigidSphereRain)
    ->ArgNames({"particles", "late"})
    ->Args({1000, 0})->Args({10000, 0})->Args({10000, 1})
    ->Iterations(kRainSteps)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
