// Model film, the capillary hold at a convex edge (docs/physics.md, "Convex
// edges"): a film crossing a fold of bend theta at speed v stays while
// v^2 <= c (1 + 2 / (1 - cos theta)), c = sigma / (6/5 rho h), with no
// adhesion or gravity to help; it adds to the adhesion's hold R k_a / (rho h).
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

constexpr double kSigma = 0.072, kRho = 1000, kH = 5e-4;  // water, a 0.5 mm film

// True if a particle at speed v flies off the fold (fold_walk.hpp).
bool flies(const surface::FilmMesh& mesh, double v, double adhesion_accel) {
    EdgeHold hold{adhesion_accel, kH, Vec3::Zero(), std::cos(30 * std::numbers::pi / 180), true,
                  30 * std::numbers::pi / 180, kSigma / (1.2 * kRho * kH)};
    return surface::testing::flies_across_fold(mesh, v, hold);
}

}  // namespace

TEST(FilmPeel, SeparatesAboveTheCapillarySpeedOfItsBend) {
    const double c = kSigma / (1.2 * kRho * kH);
    for (double bend : {20.0, 45.0, 90.0, 135.0}) {
        const geometry::Mesh fold = geometry::make_fold(0.2, 0.2, bend, 4);
        const surface::FilmMesh mesh(fold.view(), "fold");
        const double v_c = std::sqrt(c * (1 + 2 / (1 - std::cos(bend * std::numbers::pi / 180))));
        EXPECT_FALSE(flies(mesh, 0.98 * v_c, 0)) << bend << " deg: stays just below v_c = " << v_c;
        EXPECT_TRUE(flies(mesh, 1.02 * v_c, 0)) << bend << " deg: flies just above v_c = " << v_c;
    }
}

TEST(FilmPeel, AddsToTheAdhesionsHold) {
    // At 90 degrees (R = h, the film's own thickness) the adhesion adds
    // h * k_a / (rho h) = k_a / rho to v_c^2.
    const double c = kSigma / (1.2 * kRho * kH), k_a = 200;
    const geometry::Mesh fold = geometry::make_fold(0.2, 0.2, 90, 4);
    const surface::FilmMesh mesh(fold.view(), "fold");
    const double v_c = std::sqrt(3 * c + k_a / kRho);
    EXPECT_FALSE(flies(mesh, 0.98 * v_c, k_a / (kRho * kH)));
    EXPECT_TRUE(flies(mesh, 1.02 * v_c, k_a / (kRho * kH)));
}
