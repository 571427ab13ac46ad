// The film mesh's segment test (mesh_search.hpp): the grid of cells that
// lets first_hit skip Bullet's cast where no triangle is near gives the
// same answers, bit for bit, as casting every segment, on a closed torus, a
// bumpy ground and a sharp fold: random segments through the meshes'
// bounds, segments through random surface points from either side, and
// segments through vertices and along edges (where Bullet's test accepts
// hits a hair outside a triangle). It skips most segments that pass clear.
#include "mesh_search.hpp"

#include "geometry/mesh.hpp"
#include "geometry/primitives.hpp"
#include "test_meshes.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

using namespace fountain;
using surface::Vec3;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same_answers(const geometry::Mesh& m, uint64_t seed) {
    const surface::FilmMesh mesh(m.view(), "mesh");
    const surface::MeshSearch cells(mesh), cast(mesh, false);
    uint64_t key = 0;
    auto u = [&] { return ftn_random_uniform(seed, 0, key++, 0, 0); };
    Vec3 lo = Vec3::Constant(INFINITY), hi = -lo;
    const std::vector<double>& v = mesh.vertices();
    for (size_t k = 0; k < v.size(); k += 3) {
        const Vec3 p(v[k], v[k + 1], v[k + 2]);
        lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
    const Vec3 size = hi - lo, grow = Vec3::Constant(0.2 * size.maxCoeff());
    const double edge = mesh.mean_edge_length();
    size_t hits = 0, skipped = 0, clear = 0;  // (skipped and clear: of the first kind)
    bool first_kind = true;
    auto check = [&](const Vec3& from, const Vec3& to) {
        surface::SurfacePoint a, b;
        const bool ha = cells.first_hit(from, to, 1e-6, a), hb = cast.first_hit(from, to, 1e-6, b);
        ASSERT_EQ(ha, hb) << from.transpose() << " -> " << to.transpose();
        if (ha) {
            ++hits;
            EXPECT_EQ(a.triangle, b.triangle);
            EXPECT_TRUE(same_bits(a.u, b.u) && same_bits(a.v, b.v) && same_bits(a.distance, b.distance));
        } else {
            clear += first_kind;
            skipped += first_kind && !cells.near(from, to + 1e-9 * (to - from));
        }
    };
    for (int i = 0; i < 20000; ++i) {
        // Anywhere in the bounds grown by a fifth of their size, a few edges long or less.
        const Vec3 from = lo - grow + Vec3(u(), u(), u()).cwiseProduct(size + 2 * grow);
        const Vec3 dir = Vec3(u() - 0.5, u() - 0.5, u() - 0.5).normalized();
        check(from, from + std::exp(std::log(1e-4) * u()) * 4 * edge * dir);
    }
    first_kind = false;
    for (int i = 0; i < 20000; ++i) {
        // Through a surface point, a vertex or an edge's midpoint of a random triangle.
        const uint32_t t = uint32_t(u() * mesh.triangle_count()) % mesh.triangle_count();
        const double kind = u();
        double a = u(), b = u();
        if (a + b > 1) a = 1 - a, b = 1 - b;
        if (kind < 0.2) a = 0, b = 0;                 // a vertex
        else if (kind < 0.4) a = 0.5, b = 0.5;        // an edge's midpoint
        else if (kind < 0.5) b = 0;                   // along an edge
        const Vec3 p = mesh.point(t, a, b), n = mesh.tri(t).n;
        const double s = (u() < 0.5 ? 1 : -1) * edge * std::exp(std::log(1e-3) * u());
        const Vec3 skew = 0.3 * Vec3(u() - 0.5, u() - 0.5, u() - 0.5);
        check(p + s * (n + skew), p - s * (n - skew));
    }
    EXPECT_GT(hits, 2000u);
    std::printf("%zu hits; %zu of %zu clear segments skipped\n", hits, skipped, clear);
    EXPECT_GT(skipped, clear / 2) << "the cells skip most clear segments";
}

}  // namespace

TEST(MeshSearch, CellsGiveTheAnswersOfACastOnATorus) {
    expect_same_answers(geometry::make_torus(0.5, 0.15, 48, 24), 3);
}

TEST(MeshSearch, CellsGiveTheAnswersOfACastOnATorusFarFromTheOrigin) {
    expect_same_answers(geometry::make_torus(0.5, 0.15, 48, 24, Eigen::Vector3d(1e6, -2e6, 5e5)), 7);
}

TEST(MeshSearch, CellsGiveTheAnswersOfACastOnABumpyGround) {
    expect_same_answers(fountain::testing::BumpyGround(40, 2.0, 0.0, 0.05, 11).mesh("ground"), 4);
}

TEST(MeshSearch, CellsGiveTheAnswersOfACastOnAFold) {
    expect_same_answers(geometry::make_fold(0.2, 0.2, 90, 4), 5);
}

TEST(MeshSearch, CellsOfFewLongTrianglesAmongManyShortOnesGiveTheAnswersOfACast) {
    // 180,000 short triangles (a 0.3 m square of 1 mm cells) and 100 long
    // slivers along a 20 m cube's diagonal: at the mean edge each sliver
    // would mark the whole grid (2e6 cells, 2e8 marks in all); the grid is
    // coarsened until marking takes at most 2^24 steps, and the answers stay
    // Bullet's.
    std::vector<double> v;
    std::vector<uint32_t> t;
    constexpr int kSide = 300;
    for (int j = 0; j <= kSide; ++j)
        for (int i = 0; i <= kSide; ++i) v.insert(v.end(), {1e-3 * i, 1e-3 * j, 0.0});
    for (int j = 0; j < kSide; ++j)
        for (int i = 0; i < kSide; ++i) {
            const uint32_t a = uint32_t(j * (kSide + 1) + i), b = a + 1, c = a + kSide + 2, d = a + kSide + 1;
            t.insert(t.end(), {a, b, c, a, c, d});
        }
    for (int i = 0; i < 100; ++i) {  // each along the cube's diagonal: its bounds are the cube
        const double s = 0.01 * i;
        const uint32_t b = uint32_t(v.size() / 3);
        v.insert(v.end(), {s, 0, 0, 20, 20, 20 - s, 0, s, 0.05});
        t.insert(t.end(), {b, b + 1, b + 2});
    }
    expect_same_answers(geometry::build_mesh("strip", v, t), 6);
}
