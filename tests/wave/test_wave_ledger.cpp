// The core's mass ledger around the wave module, in a scene run by the
// engine: a spray jet falling into a pool that holds a thousand times what
// is emitted in the first steps, with splashes and a drain. The pool's held
// mass is its grid volume times rho (no account of inflows and outflows),
// so the ledger closes only because the solver conserves volume itself.
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace fountain;

namespace {

TEST(WaveLedger, ClosesToRoundingWithTheGridVolumeAsHeld) {
    auto sim = Simulation::from_yaml(R"(
fountain: 1
simulation: {dt: 0.004166666666666667, seed: 5, bounds: {min: [-1.5, -1.5, -0.5], max: [1.5, 1.5, 2]}}
modules:
  spray: {type: spray}
  pool:
    type: wave
    origin: [-1, -1]
    size: [2, 2]
    resolution: [101, 101]
    level: 0.3
    ground: 0
    damping_rate: 1.0
    drain: {region: [[0.8, -1], [1, 1]], level: 0.3}
    splash: {particle_mass: 0.00001}
emitters:
  jet: {module: spray, shape: disk, center: [0, 0, 0.9], radius: 0.03, rate: 0.5, particle_mass: 0.0002,
        velocity: [0.4, 0, -4], speed_spread: 0.1}
transitions:
  - {from: spray, to: pool, on: impact}
  - {from: pool, to: spray, on: splash}
)",
                                     "ledger.yaml", ".", Options{});
    double worst = 0;
    for (int i = 0; i < 480; ++i) {
        sim->step();
        worst = std::max(worst, std::abs(sim->ledger().imbalance()));
    }
    Ledger l = sim->ledger();
    std::printf("ledger: emitted %.6g kg, alive %.6g, held %.6g, drained %.6g; worst imbalance %.3g\n", l.emitted,
                l.alive, l.held, l.drained, worst);
    EXPECT_GT(l.held + l.drained, 0.5 * l.emitted);  // most of it reached the pool
    EXPECT_GT(l.drained, 0.0);
    EXPECT_LT(worst, 1e-9);
}

}  // namespace
