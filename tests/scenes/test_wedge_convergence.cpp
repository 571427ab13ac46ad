// Convergence of the film model on the reference scene: the wedge fountain's
// film -> spray and film -> pool fractions change by less than 10% (relative;
// 0.02 absolute for fractions under 0.2) when particle_mass is divided by 4
// at the same rate (docs/physics.md). Slow: four 10 s runs, one with 4x the
// particles of the shipped high scene. The scenes ship particle_mass
// 2.5e-5 kg (kShipped): at 1e-4 kg the low regime's film -> spray is not
// converged (docs/wedge-fountain.md, "Physical constants").
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <string>

using namespace fountain;

namespace {

constexpr double kShipped = 2.5e-5;  // kg, the scenes' particle_mass

// All the digits (std::to_string keeps six decimals: 6.25e-6 would be 6e-6).
std::string exact(double x) {
    std::ostringstream s;
    s << std::setprecision(17) << x;
    return s.str();
}

struct Fractions {
    double to_spray = 0, to_pool = 0;
};

Fractions run(const std::string& file, double particle_mass) {
    Options o;
    o.overrides = {"output.preview=false", "output.spray_vdb=false", "modules.pool.resolution=[140, 62]",
                   "emitters.top.particle_mass=" + exact(particle_mass)};
    auto sim = Simulation::load(std::string(FOUNTAIN_SCENE_DIR) + "/" + file, o);
    for (int f = 0, n = sim->frame_count(); f < n; ++f) sim->step_frame();
    const auto s = sim->stats();
    const double emitted = s["ledger"]["emitted"].get<double>();
    return {s["transitions"]["film->spray"]["mass"].get<double>() / emitted,
            s["transitions"]["film->pool"]["mass"].get<double>() / emitted};
}

void expect_close(double coarse, double fine, const char* what) {
    const double tolerance = coarse < 0.2 && fine < 0.2 ? 0.02 : 0.10 * coarse;
    EXPECT_NEAR(fine, coarse, tolerance) << what;
}

void check(const std::string& file) {
    Fractions a = run(file, kShipped), b = run(file, kShipped / 4);
    std::printf("%s: film->spray %.4f -> %.4f, film->pool %.4f -> %.4f (particle_mass %g -> %g kg)\n", file.c_str(),
                a.to_spray, b.to_spray, a.to_pool, b.to_pool, kShipped, kShipped / 4);
    expect_close(a.to_spray, b.to_spray, "film->spray");
    expect_close(a.to_pool, b.to_pool, "film->pool");
}

TEST(WedgeConvergence, LowFractionsHoldWhenParticlesAreAQuarter) { check("wedge_fountain_low.yaml"); }
TEST(WedgeConvergence, HighFractionsHoldWhenParticlesAreAQuarter) { check("wedge_fountain_high.yaml"); }

}  // namespace
