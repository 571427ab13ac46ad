// Velocity sharing (model film, docs/physics.md): the particles of a texel
// relax towards the texel's mass-weighted mean velocity at the rate
// k = sqrt(g_n h) / eps (eps the thickness field's kernel radius). Checked against its closed form: the deviation
// from the mean decays as exp(-k t) whatever the step, the film's momentum
// is unchanged, and on a level film the module's step shrinks each
// particle's deviation by exactly exp(-k dt).
#include "film_setup.hpp"
#include "geometry/primitives.hpp"
#include "thickness_field.hpp"
#include "velocity_sharing.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace fountain;
using namespace fountain::surface::testing;
using surface::Vec3;

TEST(VelocitySharing, DeviationDecaysAtTheRateWhateverTheStep) {
    const Vec3 mean(0.3, -0.1, 0), v0(0.8, 0.4, 0);
    const double k = 40, t = 0.1;  // 1/s, s
    for (int steps : {1, 4, 24, 96}) {
        const double dt = t / steps;
        Vec3 v = v0;
        for (int n = 0; n < steps; ++n) v = surface::share_velocity(v, mean, std::exp(-k * dt));
        EXPECT_NEAR((v - mean).norm(), (v0 - mean).norm() * std::exp(-k * t), 1e-13) << steps << " steps";
    }
    // A film moving as one is left as it is; no rate, no change.
    EXPECT_EQ(surface::share_velocity(mean, mean, std::exp(-k * 0.01)), mean);
    EXPECT_EQ(surface::share_velocity(v0, mean, std::exp(-0.0 * 0.01)), v0);
    // The rate: a gravity wave's speed over the kernel's radius.
    EXPECT_DOUBLE_EQ(surface::sharing_rate(9.81, 0.02, 0.01), std::sqrt(9.81 * 0.02) / 0.01);
    EXPECT_EQ(surface::sharing_rate(-9.81, 0.02, 0.01), 0.0) << "under a ceiling nothing presses the film";
}

// The thickness field's texel means are mass-weighted: sharing every
// particle towards its texel's mean at one rate keeps the film's momentum.
TEST(VelocitySharing, KeepsTheFilmsMomentum) {
    const geometry::Mesh plane = geometry::make_plane(0.4, Vec3::Zero(), Vec3::UnitZ(), 4);
    const surface::FilmMesh mesh(plane.view(), "plane");
    const uint32_t res = 4;
    surface::ThicknessField field(mesh, res, 0.05, 1000.0);
    const size_t n = 4000;
    std::vector<uint32_t> tri(n);
    std::vector<double> uv(2 * n), mass(n), vel(3 * n);
    for (size_t i = 0; i < n; ++i) {
        tri[i] = uint32_t(i % mesh.triangle_count());
        double u = 0.5 + 0.5 * ftn_random_normal(3, 0, i, 0, 0) / 4, v = 0.5 * (0.5 + 0.5 * ftn_random_normal(3, 0, i, 0, 2) / 4);
        surface::clamp_uv(u, v);
        uv[2 * i] = u, uv[2 * i + 1] = v;
        mass[i] = i % 3 == 0 ? 1e-4 : 2.5e-5;  // two masses: the mean is weighted by them
        vel[3 * i] = 0.2 + ftn_random_normal(3, 1, i, 0, 0);
        vel[3 * i + 1] = ftn_random_normal(3, 1, i, 0, 2);
        vel[3 * i + 2] = 0;
    }
    field.build(tri.data(), uv.data(), mass.data(), vel.data(), n);
    Vec3 before = Vec3::Zero(), after = Vec3::Zero();
    double spread_before = 0, spread_after = 0;
    for (size_t i = 0; i < n; ++i) {
        const Vec3 v(vel[3 * i], vel[3 * i + 1], vel[3 * i + 2]);
        const Vec3 mean = field.mean_velocity(surface::texel_index(res, tri[i], uv[2 * i], uv[2 * i + 1]));
        const Vec3 w = surface::share_velocity(v, mean, std::exp(-100.0 * 0.01));
        before += mass[i] * v, after += mass[i] * w;
        spread_before += mass[i] * (v - mean).squaredNorm(), spread_after += mass[i] * (w - mean).squaredNorm();
    }
    std::printf("momentum (%.9g, %.9g) -> (%.9g, %.9g) kg m/s; deviation energy x %.4f (e^-2 %.4f)\n", before.x(),
                before.y(), after.x(), after.y(), spread_after / spread_before, std::exp(-2.0));
    EXPECT_LT((after - before).norm(), 1e-10 * before.norm());
    EXPECT_NEAR(spread_after / spread_before, std::exp(-2.0), 1e-9);
}

// Through the module: a film at rest on a level plane, each texel's
// particles given random velocities; one step shrinks every particle's
// deviation from its texel's mean by exp(-k dt), k = sqrt(g h) / eps from
// the field's h (the film around it, less its own share) and the kernel
// radius (the drag is made negligible: viscosity 1e-12 m^2/s).
TEST(VelocitySharing, ModuleStepShrinksTheDeviationAtTheDerivedRate) {
    const double g = 9.81, dt = 1.0 / 60, m = 1e-3, eps = 0.02;  // a film 12 mm deep
    const uint32_t res = 4;
    FilmSetup host;
    host.set("model", "film");
    host.set("velocity_sharing", true);
    host.set("viscosity", 1e-12);
    host.set("kernel_radius", eps);
    host.set("wetmap.resolution", int(res));
    host.add_geometry("plane", geometry::make_plane(0.4, Vec3::Zero(), Vec3::UnitZ(), 4));
    Film film(host, dt, Vec3(0, 0, -g));
    const surface::FilmMesh& mesh = film.module().mesh();
    // 6 particles in each texel, inside it (a diagonal texel's centre lies
    // on the triangle's edge, which may be the plane's open edge).
    std::vector<uint32_t> texel;
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t)
        for (uint32_t b = 0; b < res; ++b)
            for (uint32_t a = 0; a + b < res; ++a)
                for (int k = 0; k < 6; ++k) {
                    const size_t i = texel.size();
                    film.emit(mesh.point(t, (a + 0.4) / res, (b + 0.4) / res),
                              Vec3(0.02 * ftn_random_normal(4, 0, i, 0, 0), 0.02 * ftn_random_normal(4, 0, i, 0, 2), 0), m);
                    texel.push_back((t * res + b) * res + a);
                }
    std::vector<Vec3> v0(film.count());
    for (size_t i = 0; i < film.count(); ++i) v0[i] = film.velocity(i);
    film.step();
    ASSERT_EQ(film.count(), texel.size());
    const surface::ThicknessField& field = film.module().field();
    // The texels' new means (the step moves a texel's particles alike apart from the sharing).
    std::vector<Vec3> sum(field.triangle_count() * res * res, Vec3::Zero());
    std::vector<int> count(sum.size(), 0);
    for (size_t i = 0; i < film.count(); ++i) sum[texel[i]] += film.velocity(i), ++count[texel[i]];
    double worst = 0, k_min = 1e300, k_max = 0;
    for (size_t i = 0; i < film.count(); ++i) {
        const uint32_t k = texel[i];
        const Vec3 mean0 = field.mean_velocity(k), mean1 = sum[k] / count[k];
        const double own = m / 1000 * field.self_weight(k);
        const double h = std::max(std::max(field.at(k), own) - own, own);
        const double rate = surface::sharing_rate(g, h, eps);
        k_min = std::min(k_min, rate), k_max = std::max(k_max, rate);
        const Vec3 expected = (v0[i] - mean0) * std::exp(-rate * dt);
        worst = std::max(worst, (film.velocity(i) - mean1 - expected).norm() / (v0[i] - mean0).norm());
    }
    std::printf("k from %.1f to %.1f 1/s; worst relative error of the deviation after a step %.2g\n", k_min, k_max, worst);
    EXPECT_GT(k_min * dt, 0.1);
    EXPECT_LT(worst, 1e-6);
}
