// The mass ledger: emitted = alive + held + drained + culled, to rounding,
// through exits, claims, drains, spawns and bounds culling.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

using namespace fountain;

namespace {

TEST(Ledger, BalancesThroughEveryPath) {
    auto sim = Simulation::from_yaml(R"(
fountain: 1
simulation: {dt: 0.005, bounds: {min: [-1, -1, -3], max: [1, 1, 5]}}
modules:
  upper: {type: test_ballistic, exit_height: 0.0}
  lower: {type: test_ballistic}
  pool: {type: test_pool, level: -1.0, drain_rate: 0.05, splash_mass: 0.0005}
emitters:
  wide: {module: upper, shape: disk, center: [0, 0, 1], radius: 0.2, rate: 0.3,
         particle_mass: 0.0003, velocity: [2, 0, 1], speed_spread: 0.5}
transitions:
  - {from: upper, to: lower, on: out}
  - {from: lower, to: pool, on: impact}
  - {from: pool, to: upper, on: splash}
)",
                                     "ledger.yaml", FOUNTAIN_TEST_SCENE_DIR, test::test_options());
    double worst = 0;
    for (int i = 0; i < 800; ++i) {
        sim->step();
        worst = std::max(worst, std::abs(sim->ledger().imbalance()));
    }
    Ledger l = sim->ledger();
    EXPECT_GT(l.alive, 0);
    EXPECT_GT(l.held, 0);
    EXPECT_GT(l.drained, 0);
    EXPECT_GT(l.culled, 0);  // the x velocity carries some out of bounds
    EXPECT_LT(worst, 1e-9);
    EXPECT_NEAR(l.emitted, 0.3 * 800 * 0.005, 0.0003 + 1e-12);
}

// An emitter into a module that never lets its particles go fills the
// stores step by step; past the particle limit (here 100, else what half
// the memory holds) the step fails with an error naming the emitter, and
// nothing was booked for the batch it refused.
TEST(Ledger, AnEmitterThatFillsTheMemoryStopsWithAnError) {
    Options options = test::test_options();
    options.max_particles = 100;
    auto sim = Simulation::from_yaml(R"(
fountain: 1
simulation: {dt: 0.01, bounds: {min: [-100, -100, -100], max: [100, 100, 100]}}
modules:
  air: {type: test_ballistic}
emitters:
  jet: {module: air, shape: disk, center: [0, 0, 1], radius: 0.1, rate: 1.0, particle_mass: 0.001,
        velocity: [0, 0, 1]}
)",
                                     "fill.yaml", FOUNTAIN_TEST_SCENE_DIR, options);
    int steps = 0;
    try {
        for (; steps < 100; ++steps) sim->step();
        ADD_FAILURE() << "200 particles fit under a limit of 100";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("emitter 'jet': its 10 new particles would make the stores hold more "
                                             "than this machine's memory holds"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_EQ(steps, 10);  // 10 a step: the eleventh batch is refused
    EXPECT_NEAR(sim->ledger().emitted, 0.1, 1e-12);
    EXPECT_LT(std::abs(sim->ledger().imbalance()), 1e-12);
}

TEST(Ledger, ImbalanceIsZeroBeforeAnything) {
    Ledger l;
    EXPECT_EQ(l.imbalance(), 0.0);
    l.emitted = 2;
    l.alive = 1;
    EXPECT_DOUBLE_EQ(l.imbalance(), 0.5);
}

TEST(Ledger, ScriptEmitIsCountedAndValidated) {
    auto sim = Simulation::load(test::scene("good.yaml"), test::test_options());
    double pos[6] = {0, 0, 0, 0, 0, 1}, vel[6] = {0}, mass[2] = {0.5, 0.25};
    sim->emit("air", 2, pos, vel, mass);
    EXPECT_EQ(sim->module("air")->particles()->size(), 2u);
    EXPECT_DOUBLE_EQ(sim->ledger().emitted, 0.75);
    double bad_mass[1] = {-1};
    EXPECT_THROW(sim->emit("air", 1, pos, vel, bad_mass), std::invalid_argument);
    double nan_pos[3] = {NAN, 0, 0};
    EXPECT_THROW(sim->emit("air", 1, nan_pos, vel, mass), std::invalid_argument);
    EXPECT_THROW(sim->emit("pool", 1, pos, vel, mass), std::invalid_argument);
    EXPECT_THROW(sim->emit("nope", 1, pos, vel, mass), std::invalid_argument);
}

TEST(Ledger, ValuesWrittenThroughAViewAreCheckedOneByOne) {
    // 200 particles (the host tests them 64 at a time, then the block with
    // a bad one particle by particle): one bad value at particle 130 is
    // named at the next step, whatever its kind; a tiny positive mass or a
    // huge finite position is not bad.
    struct Case {
        int channel;  // 0 position x, 1 velocity z, 2 mass
        double value;
        bool bad;
    };
    const Case cases[] = {{0, NAN, true},        {0, INFINITY, true},  {1, -INFINITY, true}, {1, -NAN, true},
                          {2, 0.0, true},        {2, -0.0, true},      {2, -1e-3, true},     {2, INFINITY, true},
                          {2, NAN, true},        {2, 4.9e-324, false}, {2, 1e300, false},    {0, -1e300, false},
                          {1, 1.7e308, false}};
    for (const Case& c : cases) {
        auto sim = Simulation::load(test::scene("good.yaml"), test::test_options());
        std::vector<double> pos(600, 0.0), vel(600, 0.0), mass(200, 1e-3);
        for (int k = 0; k < 200; ++k) pos[3 * k + 2] = 1.0 + 1e-3 * k;
        sim->emit("air", 200, pos.data(), vel.data(), mass.data());
        ParticleStore& s = *sim->module("air")->particles();
        double* at = c.channel == 0 ? s.position() + 3 * 130 : c.channel == 1 ? s.velocity() + 3 * 130 + 2 : s.mass() + 130;
        *at = c.value;
        sim->module("air")->mark_edited();
        if (!c.bad) {
            EXPECT_NO_THROW(sim->step()) << c.channel << " " << c.value;
            continue;
        }
        try {
            sim->step();
            ADD_FAILURE() << "no error for " << c.channel << " " << c.value;
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("particle 130 "), std::string::npos) << e.what();
        }
    }
}

}  // namespace
