// Collision response through the module: bounce heights, Coulomb friction,
// sliding down an incline, no tunnelling through a thin closed box at 50 m/s,
// and bit-identical results for 1 and 2 threads.
#include "spray_setup.hpp"
#include "spray_module.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>

using namespace fountain::spray;
using Eigen::Vector3d;

namespace {

constexpr double g = 9.81;

}  // namespace

TEST(SprayStep, BounceReachesRestitutionSquaredHeight) {
    for (double e : {0.3, 0.6, 0.9}) {
        SpraySetup s;
        s.scene.dt = 1.0 / 60.0;
        s.add_geometry(with_material(fountain::testing::plane_mesh("floor", 0.0, 5.0), e, 0.0));
        ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
        const double h0 = 1.0;
        ASSERT_NO_THROW(h.emit({Vector3d(0.1, 0.2, h0)}, {Vector3d::Zero()}, {0.001}));
        // Fall (0.45 s) and rise again: the apex after the first bounce.
        double apex = 0, apex_from_state = 0;
        bool bounced = false;
        for (int i = 0; i < 80; ++i) {
            ASSERT_NO_THROW(h.step());
            const Vector3d x = h.position(0), v = h.velocity(0);
            ASSERT_GT(x.z(), 0.0);
            if (v.z() > 0 && !bounced) {
                bounced = true;
                apex_from_state = x.z() + v.z() * v.z() / (2 * g);
            }
            if (bounced) apex = std::max(apex, x.z());
            if (bounced && v.z() < 0) break;
        }
        ASSERT_TRUE(bounced);
        EXPECT_NEAR(apex_from_state, e * e * h0, 1e-6 * h0) << "e = " << e;
        EXPECT_NEAR(apex, e * e * h0, 0.01 * e * e * h0) << "e = " << e;  // sampled at the steps
    }
}

TEST(SprayStep, FrictionTakesCoulombImpulseOffTheTangentialSpeed) {
    const double e = 0.5, mu = 0.2;
    SpraySetup s;
    s.add_geometry(with_material(fountain::testing::plane_mesh("floor", 0.0, 5.0), e, mu));
    ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
    const double z0 = 0.02, vz0 = -3.0, vx0 = 4.0;
    ASSERT_NO_THROW(h.emit({Vector3d(0, 0, z0)}, {Vector3d(vx0, 0, vz0)}, {0.001}));
    ASSERT_NO_THROW(h.step());
    // Impact speed from z0 + vz0 t - g t^2 / 2 = 0.
    const double t = (vz0 + std::sqrt(vz0 * vz0 + 2 * g * z0)) / g;
    const double vn = -(vz0 - g * t);
    EXPECT_NEAR(h.velocity(0).x(), vx0 - mu * (1 + e) * vn, 1e-9);
    EXPECT_NEAR(h.velocity(0).z(), e * vn - g * (s.scene.dt - t), 1e-9);
}

TEST(SprayStep, SlidesDownAnInclineWithCoulombFriction) {
    const double angle = 0.5, mu = 0.3;  // tan 0.5 = 0.546 > mu: it slides
    SpraySetup s;
    s.add_geometry(with_material(fountain::testing::slope_mesh("ramp", angle, 20.0), 0.0, mu));
    ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
    const Vector3d n(std::sin(angle), 0, std::cos(angle));
    ASSERT_NO_THROW(h.emit({Vector3d(-10, 0, 10 * std::tan(angle)) + 1e-3 * n}, {Vector3d::Zero()}, {0.001}));
    ASSERT_NO_THROW(h.run(100));  // 1 s
    const double a = g * (std::sin(angle) - mu * std::cos(angle));
    const Vector3d down(std::cos(angle), 0, -std::sin(angle));
    EXPECT_NEAR(h.velocity(0).dot(down), a * 1.0, 0.01 * a);
    EXPECT_NEAR(h.velocity(0).dot(n), 0.0, 1e-9);
    const double height = (h.position(0) - Vector3d(0, 0, 0)).dot(n);
    EXPECT_GT(height, 0.0);   // never behind the surface
    EXPECT_LT(height, 1e-3);  // and resting on it
}

namespace {

// 100k particles from a sphere of radius 2 m, thrown at 50 m/s towards
// random points of a 1 x 1 x 0.02 m closed box at the origin.
void throw_at_thin_box(ModuleHost& h, size_t n) {
    std::vector<Vector3d> x(n), v(n);
    for (size_t i = 0; i < n; ++i) {
        auto u = [&](int k) { return ftn_random_uniform(42, 0, i, 0, k); };
        const double cz = 2 * u(0) - 1, phi = 2 * M_PI * u(1), s = std::sqrt(1 - cz * cz);
        x[i] = 2.0 * Vector3d(s * std::cos(phi), s * std::sin(phi), cz);
        const Vector3d target(u(2) - 0.5, u(3) - 0.5, 0.02 * (u(4) - 0.5));
        v[i] = 50.0 * (target - x[i]).normalized();
    }
    ASSERT_NO_THROW(h.emit(x, v, std::vector<double>(n, 1e-4)));
}

size_t inside_box(const ModuleHost& p) {
    size_t inside = 0;
    for (size_t i = 0; i < p.count(); ++i) {
        const Vector3d x = p.position(i);
        if (std::abs(x.x()) < 0.5 && std::abs(x.y()) < 0.5 && std::abs(x.z()) < 0.01) ++inside;
    }
    return inside;
}

}  // namespace

TEST(SprayStep, NothingTunnelsIntoAThinBoxAt50mps) {
    for (double e : {0.5, 0.0}) {
        SpraySetup s;
        s.scene.dt = 1.0 / 60.0;  // 0.83 m per step against a 2 cm box
        s.add_geometry(with_material(fountain::testing::box_mesh("slab", Vector3d(-0.5, -0.5, -0.01), Vector3d(0.5, 0.5, 0.01)),
                                          e, 0.3));
        ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
        throw_at_thin_box(h, 100000);
        size_t hits = 0;
        for (int s = 0; s < 12; ++s) {
            ASSERT_NO_THROW(h.step());
            hits += spray_of(h).last_tally().hits;
            ASSERT_EQ(inside_box(h), 0u) << "after step " << s << ", e = " << e;
        }
        EXPECT_GE(hits, 95000u);  // all were aimed at it; gravity bends a few past its 2 cm edges
    }
}

TEST(SprayStep, SameBitsForOneAndTwoThreads) {
    auto run = [](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        SpraySetup s;
        s.scene.dt = 1.0 / 60.0;
        s.config.map("drag");
        s.config.set("drag.quadratic", 0.05);
        s.add_geometry(with_material(fountain::testing::box_mesh("slab", Vector3d(-0.5, -0.5, -0.01), Vector3d(0.5, 0.5, 0.01)),
                                          0.4, 0.3));
        ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
        throw_at_thin_box(h, 30000);
        EXPECT_NO_THROW(h.run(10));
        return positions(h);
    };
    const std::vector<double> one = run(1), two = run(2);
    ASSERT_EQ(one.size(), two.size());
    EXPECT_TRUE(one == two);
}
