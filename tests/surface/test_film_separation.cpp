// Model film with film_separation (docs/physics.md, "Film-level
// separation"): the film's velocity at the kernel's scale, per triangle the
// mass-weighted mean of the particles on the triangles whose centroids lie
// within r = eps + b (b: the triangle's centroid to its farthest vertex),
// each weighted by (1 - d^2 / r^2)^2; and the convex-edge test on the
// film's speed across the edge instead of the particle's.
#include "edge_walk.hpp"
#include "fold_walk.hpp"
#include "film_velocity.hpp"
#include "geometry/primitives.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

using namespace fountain;
using surface::EdgeHold;
using surface::Vec3;

namespace {

constexpr double kSharpAngle = 30 * std::numbers::pi / 180;

double reach(const surface::FilmMesh& mesh, uint32_t t, double eps) {
    const surface::FilmTriangle& f = mesh.tri(t);
    const Vec3 c = mesh.centroid(t);
    double b = 0;
    for (const Vec3& p : {f.a, Vec3(f.a + f.e1), Vec3(f.a + f.e2)}) b = std::max(b, (p - c).norm());
    return eps + b;
}

struct Particles {
    std::vector<uint32_t> tri;
    std::vector<double> mass, vel;
    void add(uint32_t t, double m, const Vec3& v) {
        tri.push_back(t), mass.push_back(m);
        for (int k = 0; k < 3; ++k) vel.push_back(v[k]);
    }
};

}  // namespace

TEST(FilmVelocity, IsTheKernelWeightedMeanOfTheParticles) {
    const geometry::Mesh plane = geometry::make_plane(1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 10);  // 10 cm squares
    const surface::FilmMesh mesh(plane.view(), "plane");
    const double eps = 0.05;
    surface::FilmVelocity film(mesh, eps);
    // Two triangles carry water: a, with 3 particles, and b beside it.
    const uint32_t a = 90, b = mesh.tri(a).neighbor[0];
    ASSERT_NE(b, FTN_NONE);
    Particles p;
    p.add(a, 1e-4, Vec3(0.3, 0, 0));
    p.add(a, 2e-4, Vec3(0, 0.6, 0));
    p.add(b, 5e-5, Vec3(-1.0, 0.2, 0));
    p.add(FTN_NONE, 1.0, Vec3(50, 50, 50));  // not on the mesh yet: not counted
    film.update(p.tri.data(), p.mass.data(), p.vel.data(), p.tri.size());
    const Vec3 pa = 1e-4 * Vec3(0.3, 0, 0) + 2e-4 * Vec3(0, 0.6, 0), pb = 5e-5 * Vec3(-1.0, 0.2, 0);
    const double ma = 3e-4, mb = 5e-5;
    int known = 0;
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
        const double r = reach(mesh, t, eps);
        auto weight = [&](uint32_t g) {
            const double d2 = (mesh.centroid(g) - mesh.centroid(t)).squaredNorm();
            if (g == t) return 1.0;
            if (!(d2 < r * r)) return 0.0;
            const double s = 1 - d2 / (r * r);
            return s * s;
        };
        const double m = weight(a) * ma + weight(b) * mb;
        Vec3 v;
        const bool has = film.at(t, v);
        const bool next_to_water = t == a || t == b;
        bool adjacent = false;
        for (uint32_t g : {a, b})
            for (uint32_t n : mesh.tri(g).neighbor) adjacent = adjacent || n == t;
        if (!(next_to_water || adjacent)) {
            EXPECT_FALSE(has) << t;  // the walk tests edges only next to water
            continue;
        }
        if (!(m > 0)) {
            EXPECT_FALSE(has) << t;  // no water within its patch
            continue;
        }
        ASSERT_TRUE(has) << t;
        ++known;
        const Vec3 expected = (weight(a) * pa + weight(b) * pb) / m;
        EXPECT_LT((v - expected).norm(), 1e-12) << t;
    }
    EXPECT_GE(known, 2);
    // A film that moves as one has that velocity everywhere.
    Particles q;
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t) q.add(t, 1e-4 * (1 + t % 3), Vec3(0.2, -0.7, 0));
    film.update(q.tri.data(), q.mass.data(), q.vel.data(), q.tri.size());
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
        Vec3 v;
        ASSERT_TRUE(film.at(t, v));
        EXPECT_LT((v - Vec3(0.2, -0.7, 0)).norm(), 1e-12) << t;
    }
    // The last update's water only: a dry step leaves nothing.
    film.update(nullptr, nullptr, nullptr, 0);
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
        Vec3 v;
        EXPECT_FALSE(film.at(t, v)) << t;
    }
}

TEST(FilmVelocity, DoesNotReachASurfaceThatIsNotConnected) {
    // Two parallel plates 1 cm apart (within the kernel, but not connected).
    const geometry::Mesh lower = geometry::make_plane(0.4, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 4);
    const geometry::Mesh upper = geometry::make_plane(0.4, Eigen::Vector3d(0, 0, 0.01), Eigen::Vector3d::UnitZ(), 4);
    std::vector<double> vertices = lower.vertices;
    std::vector<uint32_t> triangles = lower.triangles;
    const uint32_t offset = uint32_t(lower.vertices.size() / 3), tris = uint32_t(lower.triangles.size() / 3);
    vertices.insert(vertices.end(), upper.vertices.begin(), upper.vertices.end());
    for (uint32_t i : upper.triangles) triangles.push_back(i + offset);
    const geometry::Mesh two = geometry::build_mesh("plates", vertices, triangles);
    const surface::FilmMesh mesh(two.view(), "plates");
    surface::FilmVelocity film(mesh, 0.05);
    Particles p;
    for (uint32_t t = 0; t < tris; ++t) p.add(t, 1e-4, Vec3(1, 0, 0));
    p.add(tris + 12, 1e-4, Vec3(0, 1, 0));  // one particle on the upper plate
    film.update(p.tri.data(), p.mass.data(), p.vel.data(), p.tri.size());
    Vec3 v;
    ASSERT_TRUE(film.at(tris + 12, v));
    EXPECT_LT((v - Vec3(0, 1, 0)).norm(), 1e-12);
    ASSERT_TRUE(film.at(12, v));
    EXPECT_LT((v - Vec3(1, 0, 0)).norm(), 1e-12);
}

TEST(FilmSeparation, TheFilmsSpeedAcrossTheEdgeDecides) {
    // A 90-degree fold, no gravity or surface tension: a film (h = 0.5 mm)
    // stays while its speed across the edge is at most
    // v_c = sqrt((edge_radius + h) k_a / (rho h)). With film_separation a
    // particle's own speed does not decide, the film's does.
    const double h = 5e-4, k_a = 50, rho = 1000, a = k_a / (rho * h), stone = 0.001;
    const double v_c = std::sqrt((stone + h) * a);
    const geometry::Mesh fold = geometry::make_fold(0.2, 0.2, 90, 4);
    const surface::FilmMesh mesh(fold.view(), "fold");
    surface::FilmVelocity film(mesh, 0.05);
    EdgeHold hold{a, h, Vec3::Zero(), std::cos(kSharpAngle), true, kSharpAngle, 0, stone};
    auto film_at = [&](double v) {  // the horizontal face's film moves towards the edge at v
        Particles p;
        for (uint32_t t = 0; t < mesh.triangle_count(); ++t)
            if (mesh.tri(t).n.z() > 0.99) p.add(t, 1e-4, Vec3(0, v, 0));
        film.update(p.tri.data(), p.mass.data(), p.vel.data(), p.tri.size());
    };
    hold.film_velocity = &film;
    film_at(0.99 * v_c);
    EXPECT_FALSE(surface::testing::flies_across_fold(mesh, 1.5 * v_c, hold));  // a fast particle in a slow film stays
    film_at(1.01 * v_c);
    EXPECT_TRUE(surface::testing::flies_across_fold(mesh, 0.5 * v_c, hold));   // a slow one in a fast film leaves
    // A film at rest, or moving away from the edge: none of it crosses fast.
    for (double v : {0.0, -2 * v_c}) {
        film_at(v);
        EXPECT_FALSE(surface::testing::flies_across_fold(mesh, 3 * v_c, hold)) << v;
    }
    // Without the film's velocity the particle's own decides (the default).
    hold.film_velocity = nullptr;
    EXPECT_TRUE(surface::testing::flies_across_fold(mesh, 1.01 * v_c, hold));
    EXPECT_FALSE(surface::testing::flies_across_fold(mesh, 0.99 * v_c, hold));
}
