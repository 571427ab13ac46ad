// The normal gravity's gradient along a curved face (film pressure
// -grad(g_n h), docs/physics.md): on a sphere of radius R, with N the
// normal interpolated from the vertex normals, g_n = -g . N changes as
// (g / R) times the in-plane part of the up direction; on a plane it is zero.
#include "film_mesh.hpp"
#include "geometry/primitives.hpp"

#include <gtest/gtest.h>

using namespace fountain;
using surface::Vec3;

TEST(FilmCurvature, NormalGravityGradientOnASphereIsGOverR) {
    const double R = 0.2, g = 9.81;
    const geometry::Mesh sphere = geometry::make_icosphere(R, 4);  // 5120 triangles, edges about 2.5 cm
    const surface::FilmMesh mesh(sphere.view(), "sphere");
    const Vec3 gravity(0, 0, -g), up = Vec3::UnitZ();
    double worst = 0, sum = 0;
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
        const Vec3& n = mesh.tri(t).n;
        const Vec3 expected = (g / R) * (up - up.dot(n) * n);
        const double e = (mesh.normal_gravity_gradient(t, gravity) - expected).norm() / (g / R);
        worst = std::max(worst, e), sum += e;
    }
    // Linear normals over a flat triangle: errors of the order of the
    // triangles' size over R (2.5 cm / 20 cm), smaller on average.
    EXPECT_LT(sum / mesh.triangle_count(), 0.02) << "mean, relative to g / R";
    EXPECT_LT(worst, 0.08) << "worst, relative to g / R";
}

TEST(FilmCurvature, NormalGravityGradientOnAPlaneIsZero) {
    const geometry::Mesh plane = geometry::make_incline(1.0, 30, Vec3::Zero(), 8);
    const surface::FilmMesh mesh(plane.view(), "plane");
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t)
        EXPECT_LT(mesh.normal_gravity_gradient(t, Vec3(0, 0, -9.81)).norm(), 1e-9);
}
