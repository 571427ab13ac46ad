// Nozzles through the host into the spray module: jet apex and range
// without drag, the exact flight with linear drag (after the jet's
// breakup), drift in a steady wind against the closed form, no drift
// without drag, and gusty wind the same for any thread count.
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>

using namespace fountain;

namespace {

constexpr double kG = 9.81, kDt = 1.0 / 240;

std::unique_ptr<Simulation> load(const std::string& spray, const std::string& emitter, const std::string& sim_extra = "",
                                 int threads = 1) {
    std::string text = "fountain: 1\nsimulation: {dt: 0.004166666666666667, duration: 5, seed: 3" + sim_extra +
                       "}\nmodules:\n  drops: {type: spray" + spray + "}\nemitters:\n  e: " + emitter +
                       "\noutput: {preview: false}\n";
    Options o;
    o.threads = threads;
    return Simulation::from_yaml(text, "nozzle_flight.yaml", ".", o);
}

struct Track {
    std::vector<Eigen::Vector3d> x;  // per step, after it
};

// Every particle's position after each step, by id.
std::map<uint64_t, Track> fly(Simulation& sim, int steps) {
    std::map<uint64_t, Track> out;
    for (int s = 0; s < steps; ++s) {
        sim.step();
        const ParticleStore* p = sim.module("drops")->particles();
        for (size_t i = 0; i < p->size(); ++i) out[p->id()[i]].x.emplace_back(p->position() + 3 * i);
    }
    return out;
}

double channel(const Simulation& sim, const std::string& name, uint64_t id) {
    const ParticleStore* p = sim.module("drops")->particles();
    const size_t k = p->find(name);
    for (size_t i = 0; i < p->size(); ++i)
        if (p->id()[i] == id) return static_cast<const double*>(p->data(k))[i];
    return NAN;
}

// The closed form of linear drag c in a steady wind w from (x0, v0).
Eigen::Vector3d drag_flight(const Eigen::Vector3d& x0, const Eigen::Vector3d& v0, const Eigen::Vector3d& w, double c,
                            double t) {
    const Eigen::Vector3d g(0, 0, -kG);
    const double e = std::exp(-c * t);
    return x0 + w * t + (v0 - w) * (1 - e) / c + g * (t / c - (1 - e) / (c * c));
}

TEST(NozzleFlight, JetApexIsVSquaredOverTwoG) {
    // 0.2 kg/s through 6 mm: v = 7.074 m/s, apex 2.55 m above the nozzle.
    auto sim = load("", "{module: drops, position: [0, 0, 1], rate: 0.2, particle_mass: 1e-3, stop: 0.01, "
                        "nozzle: {type: jet, diameter: 0.006, breakup_length: 0.5}}");
    const double v = 0.2 / (1000 * M_PI * 0.006 * 0.006 / 4);
    auto tracks = fly(*sim, 240);
    ASSERT_FALSE(tracks.empty());
    for (const auto& [id, t] : tracks) {
        double top = -1e9;
        for (const auto& x : t.x) top = std::max(top, x.z());
        EXPECT_NEAR(top - 1.0, v * v / (2 * kG), 0.005 * v * v / (2 * kG)) << id;
    }
}

TEST(NozzleFlight, TiltedJetRangeIsTheParabolas) {
    // 40 degrees off vertical; lands back at the nozzle's height.
    auto sim = load("", "{module: drops, position: [0, 0, 0], rate: 0.15, particle_mass: 1e-3, stop: 0.01, "
                        "nozzle: {type: jet, diameter: 0.005, tilt: 40}}");
    const double v = 0.15 / (1000 * M_PI * 0.005 * 0.005 / 4), a = 40 * M_PI / 180;
    const double range = v * v * std::sin(2 * (M_PI / 2 - a)) / kG;
    auto tracks = fly(*sim, 480);
    for (const auto& [id, t] : tracks) {
        for (size_t s = 1; s < t.x.size(); ++s)
            if (t.x[s - 1].z() >= 0 && t.x[s].z() < 0) {  // the step that crosses z = 0
                const double f = t.x[s - 1].z() / (t.x[s - 1].z() - t.x[s].z());
                const double x = t.x[s - 1].x() + f * (t.x[s].x() - t.x[s - 1].x());
                EXPECT_NEAR(x, range, 0.005 * range) << id;
                break;
            }
    }
}

TEST(NozzleFlight, LinearDragAfterBreakupFollowsTheClosedForm) {
    // Drag starts at the breakup (0.3 m along a 5 m/s jet: after 0.06 s);
    // before that the column flies as a parabola.
    const double c = 1.5;
    auto sim = load(", drag: {linear: 1.5}",
                    "{module: drops, position: [0, 0, 0], rate: 0.1, particle_mass: 1e-4, stop: 0.005, "
                    "nozzle: {type: jet, diameter: 0.005045, breakup_length: 0.3, direction: [1, 0, 1]}}");
    sim->step();
    ParticleStore* p = sim->module("drops")->particles();
    ASSERT_GT(p->size(), 0u);
    const uint64_t id = p->id()[0];
    const Eigen::Vector3d x_emit = Eigen::Vector3d(p->position_prev()), v0_dir = Eigen::Vector3d(1, 0, 1).normalized();
    const double v = 0.1 / (1000 * M_PI * 0.005045 * 0.005045 / 4);
    const double scale = channel(*sim, "drag_scale", id), breakup = channel(*sim, "breakup_age", id);
    EXPECT_NEAR(breakup, 0.3 / v, 1e-12);
    // Steps whose start age is below the breakup age fly without drag.
    const int free_steps = int(std::ceil(breakup / kDt - 1e-9));
    auto tracks = fly(*sim, 300);
    const Eigen::Vector3d g(0, 0, -kG);
    const double tb = free_steps * kDt;
    const Eigen::Vector3d xb = x_emit + v * v0_dir * tb + 0.5 * g * tb * tb, vb = v * v0_dir + g * tb;
    const auto& t = tracks.at(id).x;  // t[s]: after step s + 2 (one step ran before)
    for (size_t s = 0; s < t.size(); ++s) {
        const double time = (s + 2) * kDt;
        const Eigen::Vector3d want = time <= tb ? Eigen::Vector3d(x_emit + v * v0_dir * time + 0.5 * g * time * time)
                                                : drag_flight(xb, vb, Eigen::Vector3d::Zero(), c * scale, time - tb);
        EXPECT_NEAR((t[s] - want).norm(), 0, 1e-9 * (1 + want.norm())) << s;
    }
}

TEST(NozzleFlight, SteadyWindDriftMatchesTheClosedForm) {
    const Eigen::Vector3d w(3, -1, 0);
    const double c = 2.0;
    auto sim = load(", drag: {linear: 2}",
                    "{module: drops, position: [0, 0, 0], rate: 0.05, particle_mass: 1e-4, stop: 0.005, "
                    "nozzle: {type: mist, diameter: 0.003, spread_deg: 0, drag_factor: 1, rosin_rammler_n: 50}}",
                    ", wind: {velocity: [3, -1, 0]}");
    sim->step();
    ParticleStore* p = sim->module("drops")->particles();
    ASSERT_GT(p->size(), 0u);
    const uint64_t id = p->id()[0];
    const Eigen::Vector3d x0(p->position_prev()), v0 = Eigen::Vector3d(0, 0, 0.05 / (1000 * M_PI * 0.003 * 0.003 / 4));
    const double scale = channel(*sim, "drag_scale", id);
    auto tracks = fly(*sim, 480);
    const auto& t = tracks.at(id).x;
    for (size_t s = 0; s < t.size(); ++s) {
        const double time = (s + 2) * kDt;
        const Eigen::Vector3d want = drag_flight(x0, v0, w, c * scale, time);
        EXPECT_NEAR((t[s] - want).norm(), 0, 1e-9 * (1 + want.norm())) << s;
    }
    // After 2 s the horizontal drift speed is the wind's (within e^{-c t}).
    const Eigen::Vector3d drift = (t.back() - t[t.size() - 2]) / kDt;
    EXPECT_NEAR(drift.x(), 3.0, 0.1);
    EXPECT_NEAR(drift.y(), -1.0, 0.05);
}

TEST(NozzleFlight, WithoutDragWindHasNoEffect) {
    const std::string jet = "{module: drops, position: [0, 0, 0], rate: 0.1, particle_mass: 1e-3, stop: 0.02, "
                            "nozzle: {type: jet, diameter: 0.005}}";
    auto calm = load("", jet);
    auto windy = load("", jet, ", wind: {velocity: [8, 0, 0], gust: {amplitude: 2, scale: 3, period: 2}}");
    auto a = fly(*calm, 200), b = fly(*windy, 200);
    ASSERT_EQ(a.size(), b.size());
    for (const auto& [id, t] : a) {
        ASSERT_EQ(t.x.size(), b.at(id).x.size());
        for (size_t s = 0; s < t.x.size(); ++s) EXPECT_EQ(t.x[s], b.at(id).x[s]);
    }
}

TEST(NozzleFlight, GustyWindIsTheSameForAnyThreadCount) {
    const std::string jets = "{module: drops, position: [0, 0, 0], rate: 0.6, particle_mass: 1e-4, "
                             "nozzle: {type: ring, count: 8, radius: 0.5, diameter: 0.006, tilt: -10}}";
    const std::string wind = ", wind: {velocity: [2, 0, 0], gust: {amplitude: 1.5, scale: 2, period: 1.5}}";
    auto one = load(", drag: {linear: 0.5, quadratic: 0.05}", jets, wind, 1);
    auto two = load(", drag: {linear: 0.5, quadratic: 0.05}", jets, wind, 2);
    for (int s = 0; s < 240; ++s) one->step(), two->step();
    const ParticleStore *p = one->module("drops")->particles(), *q = two->module("drops")->particles();
    ASSERT_EQ(p->size(), q->size());
    ASSERT_GT(p->size(), 2000u);
    EXPECT_EQ(0, std::memcmp(p->position(), q->position(), 3 * p->size() * sizeof(double)));
    EXPECT_LT(std::abs(one->ledger().imbalance()), 1e-9);
}

}  // namespace

namespace {

// The jet show's first 2 s: what its pump programs owe (integrated by hand
// from scenes/jet_show.yaml), delivered to within a particle per emitter,
// and the ledger closed.
TEST(JetShow, DeliversItsPumpProgramsAndClosesTheLedger) {
    Options o;
    o.overrides = {"output.preview=false"};
    auto sim = Simulation::load(std::string(FOUNTAIN_SCENE_DIR) + "/jet_show.yaml", o);
    for (int f = 0; f < 48; ++f) sim->step_frame();
    ASSERT_NEAR(sim->time(), 2.0, 1e-12);
    const double lpm = 1.0 / 60;  // kg/s per L/min
    const double row = 18 * lpm * (1.0 + 1.0 + 1.0 + 0.5 + 0.0);   // jets 0-4: on for 1, 1, 1, 0.5, 0 s
    const double sweeps = 2 * 0.12 * 2.0;
    const double crown = 40 * lpm * (0.5 * 1.5 + 0.5);             // smooth ramp to 40 L/min over 1.5 s, then held
    const Ledger l = sim->ledger();
    EXPECT_NEAR(l.emitted, row + sweeps + crown, 8 * 2e-4);
    EXPECT_LT(std::abs(l.imbalance()), 1e-9);
    EXPECT_GT(sim->module("pool")->mass(), 0.5);  // the jets come down into the pool
}

// Pump programs, nozzles and gusts through a restart: the same bits as
// running on.
TEST(JetShow, ContinuesBitIdenticallyFromASavedState) {
    Options o;
    o.overrides = {"output.preview=false"};
    const std::string scene = std::string(FOUNTAIN_SCENE_DIR) + "/jet_show.yaml";
    const std::string state = ::testing::TempDir() + "jet_show_" + std::to_string(getpid()) + ".state";
    auto a = Simulation::load(scene, o);
    for (int f = 0; f < 30; ++f) a->step_frame();  // into the first pulses and the crown's ramp
    a->save_state(state);
    for (int f = 0; f < 12; ++f) a->step_frame();
    auto b = Simulation::load(scene, o);
    b->load_state(state);
    for (int f = 0; f < 12; ++f) b->step_frame();
    const ParticleStore *p = a->module("spray")->particles(), *q = b->module("spray")->particles();
    ASSERT_EQ(p->size(), q->size());
    ASSERT_GT(p->size(), 1000u);
    EXPECT_EQ(0, std::memcmp(p->position(), q->position(), 3 * p->size() * sizeof(double)));
    EXPECT_EQ(a->ledger().emitted, b->ledger().emitted);
    std::remove(state.c_str());
}

// A weir feeding a film: over the basin's long rim, 0.3 kg/s along 4 m;
// the film holds what it delivers (to within one particle) on its mesh.
TEST(Weir, FeedsAFilm) {
    const std::string text = std::string("fountain: 1\nsimulation: {duration: 2}\n") +
                             "geometry: {basin: {mesh: meshes/jet_show_basin.obj}}\n"
                             "modules: {film: {type: surface, geometry: basin}}\n"
                             "emitters:\n  lip: {module: film, position: [0, -1.225, 0.46], rate: 0.3, "
                             "particle_mass: 1e-4, nozzle: {type: weir, length: 4, direction: [0, 1, 0]}}\n"
                             "output: {preview: false}\n";
    auto sim = Simulation::from_yaml(text, "weir.yaml", FOUNTAIN_SCENE_DIR, Options{});
    for (int s = 0; s < 240; ++s) sim->step();
    const Ledger l = sim->ledger();
    EXPECT_NEAR(l.emitted, 0.3 * 1.0, 1e-4 + 1e-9);
    EXPECT_NEAR(sim->module("film")->mass(), l.emitted, 1e-9);  // no other module: all of it is film
    EXPECT_LT(std::abs(l.imbalance()), 1e-9);
    const ParticleStore* p = sim->module("film")->particles();
    ASSERT_GT(p->size(), 2000u);
    double lo = 1e9, hi = -1e9;
    for (size_t i = 0; i < p->size(); ++i) lo = std::min(lo, p->position()[3 * i]), hi = std::max(hi, p->position()[3 * i]);
    EXPECT_LT(lo, -1.9);  // spread along the whole lip
    EXPECT_GT(hi, 1.9);
}

}  // namespace
