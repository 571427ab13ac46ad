// Scene transform order: p' = T + Rz Ry Rx (S p); transform_mesh.
#include "mesh_checks.hpp"

using namespace fountain::geometry;

namespace {
void expect_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    EXPECT_LT((a - b).norm(), 1e-12) << a.transpose() << " vs " << b.transpose();
}
}  // namespace

TEST(Transform, IdentityByDefault) { expect_near(Transform{}.apply({1, 2, 3}), {1, 2, 3}); }

TEST(Transform, ScaleThenRotateThenTranslate) {
    Transform t;
    t.scale = {2, 1, 1};
    t.rotate_deg = {0, 0, 90};
    t.translate = {1, 2, 3};
    // (1,0,0) -> scaled (2,0,0) -> about z (0,2,0) -> moved (1,4,3).
    expect_near(t.apply({1, 0, 0}), {1, 4, 3});
}

TEST(Transform, RotatesAboutXThenYThenZ) {
    Transform t;
    t.rotate_deg = {90, 90, 0};
    // x first: (0,1,0) -> (0,0,1); then y: (0,0,1) -> (1,0,0).
    // (The other order would give (0,0,1).)
    expect_near(t.apply({0, 1, 0}), {1, 0, 0});
    t.rotate_deg = {0, 90, 90};
    // y: (1,0,0) -> (0,0,-1); z leaves it.
    expect_near(t.apply({1, 0, 0}), {0, 0, -1});
}

TEST(Transform, MirrorKeepsNormalsOutward) {
    std::vector<double> v;
    std::vector<uint32_t> t;
    test::cube_soup(v, t);
    const Mesh cube = build_mesh("cube", v, t);
    Transform mirror;
    mirror.scale = {-2, 1, 1};
    mirror.translate = {5, 0, 0};
    EXPECT_TRUE(mirror.mirrors());
    const Mesh m = transform_mesh(cube, mirror);
    EXPECT_EQ(m.bounds_min, Eigen::Vector3d(3, 0, 0));
    EXPECT_EQ(m.bounds_max, Eigen::Vector3d(5, 1, 1));
    EXPECT_NEAR(test::signed_volume(m), 2.0, 1e-12);  // still positive: outward
    EXPECT_EQ(m.report.open_edges, 0u);
    test::expect_symmetric_adjacency(m);
}
