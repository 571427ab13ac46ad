// Model film, the radius of a convex edge (docs/physics.md, "Convex
// edges"): the tessellated curvature ell / bend for small bends, the
// stone's rounding plus the film's thickness (edge_radius + h) for sharp
// ones, a smoothstep in log R between bend = theta_s / 2 and 3 theta_s / 2,
// so R never jumps; a film crossing a sharp edge stays while
// v^2 <= (edge_radius + h) k_a / (rho h) (no gravity, no surface tension).
#include "edge_walk.hpp"
#include "fold_walk.hpp"
#include "geometry/primitives.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace fountain;
using surface::EdgeHold;
using surface::Vec3;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kSharpAngle = 30 * kPi / 180;

}  // namespace

TEST(EdgeRadius, MatchesItsClosedForm) {
    const double ell = 0.05, sharp = 0.003;  // 5 cm between centroids; 2 mm stone + 1 mm film
    // Small bends: the tessellated curvature ell / bend (never below sharp).
    for (double deg : {1.0, 5.0, 10.0, 15.0}) {
        const double b = deg * kPi / 180;
        EXPECT_NEAR(surface::edge_radius(b, ell, sharp, kSharpAngle), ell / b, 1e-12 * ell / b) << deg;
    }
    EXPECT_NEAR(surface::edge_radius(15 * kPi / 180, 1e-4, sharp, kSharpAngle), sharp, 1e-12 * sharp);
    // Sharp bends: the stone's rounding plus the film, whatever ell.
    for (double deg : {45.0, 60.0, 90.0, 135.0, 180.0})
        EXPECT_NEAR(surface::edge_radius(deg * kPi / 180, ell, sharp, kSharpAngle), sharp, 1e-12 * sharp) << deg;
    // Between: log R = (1 - w) log(ell / bend) + w log(sharp), w = 3x^2 - 2x^3,
    // x = (bend - theta_s / 2) / theta_s.
    for (double deg : {20.0, 30.0, 37.5}) {
        const double b = deg * kPi / 180, x = (b - 0.5 * kSharpAngle) / kSharpAngle, w = x * x * (3 - 2 * x);
        const double expected = std::exp((1 - w) * std::log(ell / b) + w * std::log(sharp));
        EXPECT_NEAR(surface::edge_radius(b, ell, sharp, kSharpAngle), expected, 1e-12 * expected) << deg;
    }
    // At theta_s the geometric mean of the two.
    EXPECT_NEAR(surface::edge_radius(kSharpAngle, ell, sharp, kSharpAngle), std::sqrt(ell / kSharpAngle * sharp),
                1e-12);
    // No bend, no edge.
    EXPECT_TRUE(std::isinf(surface::edge_radius(0, ell, sharp, kSharpAngle)));
}

TEST(EdgeRadius, IsContinuousInTheBend) {
    // Steps of 1e-5 rad change R by at most 0.1%: no jump at any angle
    // (a switch at theta_s would jump by ell / (theta_s sharp) = 32 times).
    const double ell = 0.05, sharp = 0.003, step = 1e-5;
    double worst = 0;
    for (double b = 0.01; b < kPi; b += step) {
        const double r0 = surface::edge_radius(b, ell, sharp, kSharpAngle);
        const double r1 = surface::edge_radius(b + step, ell, sharp, kSharpAngle);
        worst = std::max(worst, std::abs(std::log(r1 / r0)));
    }
    EXPECT_LT(worst, 1e-3);
}

TEST(EdgeRadius, SharpEdgeHoldsTheFilmUpToTheStonesRounding) {
    // A 90-degree fold, no gravity or surface tension: the film (h = 0.5 mm,
    // held by k_a / (rho h)) stays while v^2 <= (edge_radius + h) k_a / (rho h).
    const double h = 5e-4, k_a = 50, rho = 1000, a = k_a / (rho * h);
    const geometry::Mesh fold = geometry::make_fold(0.2, 0.2, 90, 4);
    const surface::FilmMesh mesh(fold.view(), "fold");
    for (double stone : {0.0, 0.001, 0.005}) {
        EdgeHold hold{a, h, Vec3::Zero(), std::cos(kSharpAngle), true, kSharpAngle, 0, stone};
        const double v_c = std::sqrt((stone + h) * a);
        EXPECT_FALSE(surface::testing::flies_across_fold(mesh, 0.99 * v_c, hold)) << stone << ": v_c = " << v_c;
        EXPECT_TRUE(surface::testing::flies_across_fold(mesh, 1.01 * v_c, hold)) << stone << ": v_c = " << v_c;
    }
}
