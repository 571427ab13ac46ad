// The mass ledger: emitted = alive + held + drained + culled, to rounding,
// through exits, claims, drains, spawns and bounds culling.
#include "test_support.hpp"

#include <gtest/gtest.h>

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

}  // namespace
