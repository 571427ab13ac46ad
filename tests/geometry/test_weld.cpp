// Welding by quantised position and the cleaning build_mesh does after it.
#include "geometry/weld.hpp"

#include "mesh_checks.hpp"

#include <fountain/random.h>

using namespace fountain::geometry;

TEST(Weld, CubeFrom36VerticesWeldsTo8) {
    std::vector<double> v;
    std::vector<uint32_t> t;
    test::cube_soup(v, t);
    ASSERT_EQ(v.size(), 36u * 3);
    const Mesh m = build_mesh("cube", v, t);
    EXPECT_EQ(m.report.input_vertices, 36u);
    EXPECT_EQ(m.report.welded_vertices, 8u);
    EXPECT_EQ(m.vertex_count(), 8u);
    EXPECT_EQ(m.triangle_count(), 12u);
    EXPECT_EQ(m.report.open_edges, 0u);
    EXPECT_TRUE(m.report.warnings.empty());
    EXPECT_EQ(m.bounds_min, Eigen::Vector3d(0, 0, 0));
    EXPECT_EQ(m.bounds_max, Eigen::Vector3d(1, 1, 1));
    EXPECT_NEAR(test::signed_volume(m), 1.0, 1e-12);
    test::expect_unit_normals(m);
}

TEST(Weld, MergesWithinToleranceOnly) {
    const double tol = 1e-3;
    // 0 and 1 are 0.9 tol apart (merge); 2 is 1.1 tol from 0 (stays).
    const std::vector<double> v = {0, 0, 0, 0.9e-3, 0, 0, 0, 1.1e-3, 0, 5, 5, 5};
    const WeldResult w = weld_vertices("test", v, tol);
    EXPECT_EQ(w.remap, (std::vector<uint32_t>{0, 0, 1, 2}));
    ASSERT_EQ(w.vertices.size(), 9u);
    EXPECT_EQ(w.vertices[0], 0.0);  // the first vertex keeps its position
}

TEST(Weld, MergesAcrossCellBoundaries) {
    // Straddling a quantisation boundary at 0 must still merge.
    const std::vector<double> v = {-1e-9, 2e-9, -3e-9, 1e-9, -1e-9, 2e-9};
    EXPECT_EQ(weld_vertices("test", v, 1e-7).remap, (std::vector<uint32_t>{0, 0}));
}

TEST(Weld, ChainsDoNotDriftBeyondTolerance) {
    // a~b and b~c but a!~c: b joins a, c stays its own vertex.
    const std::vector<double> v = {0, 0, 0, 0.8, 0, 0, 1.6, 0, 0};
    EXPECT_EQ(weld_vertices("test", v, 1.0).remap, (std::vector<uint32_t>{0, 0, 1}));
}

TEST(Weld, ResultDoesNotDependOnHashOrder) {
    // Many near-duplicates: every copy lands on the first vertex of its group.
    std::vector<double> v;
    for (int rep = 0; rep < 4; ++rep)
        for (int i = 0; i < 100; ++i) v.insert(v.end(), {double(i), rep * 1e-9, 0.5});
    const WeldResult w = weld_vertices("test", v, 1e-7);
    ASSERT_EQ(w.vertices.size(), 300u);
    for (size_t i = 0; i < w.remap.size(); ++i) EXPECT_EQ(w.remap[i], i % 100);
}

TEST(Weld, MatchesBruteForceRule) {
    // Clusters of jittered points, spacing comparable to the tolerance, so
    // many pairs sit near cell boundaries and near the tolerance itself.
    const double tol = 0.007;
    std::vector<double> v;
    for (uint64_t i = 0; i < 3000; ++i)
        for (uint64_t k = 0; k < 3; ++k)
            v.push_back(std::floor(ftn_random_uniform(1, 0, i, 0, k) * 8) * 0.013 +
                        0.012 * ftn_random_uniform(1, 1, i, 0, k));
    const WeldResult w = weld_vertices("test", v, tol);
    // The rule: the lowest-numbered earlier representative within tol.
    std::vector<uint32_t> reps;
    for (size_t i = 0; i < v.size() / 3; ++i) {
        uint32_t expect = static_cast<uint32_t>(reps.size());
        for (uint32_t r = 0; r < reps.size(); ++r) {
            const Eigen::Vector3d d = Eigen::Vector3d(&v[3 * i]) - Eigen::Vector3d(&v[3 * reps[r]]);
            if (d.squaredNorm() <= tol * tol) {
                expect = r;
                break;
            }
        }
        if (expect == reps.size()) reps.push_back(static_cast<uint32_t>(i));
        ASSERT_EQ(w.remap[i], expect) << "vertex " << i;
    }
    EXPECT_EQ(w.vertices.size(), 3 * reps.size());
    // Neither all merged nor all apart: the test exercised both outcomes.
    EXPECT_GT(reps.size(), 600u);
    EXPECT_LT(reps.size(), 2000u);
}

TEST(Weld, RejectsBadInput) {
    const std::vector<double> nan = {0, std::nan(""), 0};
    EXPECT_THROW(weld_vertices("x", nan, 1e-7), GeometryError);
    EXPECT_THROW(weld_vertices("x", {0, 0, 0}, 0.0), GeometryError);
    EXPECT_THROW(weld_vertices("x", {0, 0, 0}, -1.0), GeometryError);
    EXPECT_THROW(weld_vertices("x", {0, 0}, 1e-7), GeometryError);
    EXPECT_THROW(weld_vertices("x", {1e300, 0, 0}, 1e-7), GeometryError);
    try {
        weld_vertices("mesh 'basin'", nan, 1e-7);
        FAIL();
    } catch (const GeometryError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("mesh 'basin': vertex 0", 0), 0u) << e.what();
    }
}

TEST(BuildMesh, RemovesDegenerateTrianglesWithWarning) {
    // A good triangle, a repeated-vertex one, a collinear one, and one that
    // collapses when its two near-equal corners weld.
    const std::vector<double> v = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 0, 1e-9, 0};
    const std::vector<uint32_t> t = {0, 1, 2, 0, 0, 1, 0, 1, 3, 0, 4, 1};
    const Mesh m = build_mesh("deg", v, t);
    EXPECT_EQ(m.triangle_count(), 1u);
    EXPECT_EQ(m.report.degenerate_triangles, 3u);
    EXPECT_EQ(m.vertex_count(), 3u);  // vertices only the removed ones used are gone
    ASSERT_FALSE(m.report.warnings.empty());
    EXPECT_NE(m.report.warnings[0].find("3 degenerate"), std::string::npos) << m.report.warnings[0];
}

TEST(BuildMesh, RemovesDuplicateTriangles) {
    const std::vector<double> v = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const Mesh m = build_mesh("dup", v, {0, 1, 2, 1, 2, 0, 0, 2, 1});
    EXPECT_EQ(m.triangle_count(), 1u);
    EXPECT_EQ(m.report.duplicate_triangles, 2u);
}

TEST(BuildMesh, NormalsFollowWinding) {
    const std::vector<double> v = {0, 0, 0, 2, 0, 0, 0, 3, 0};
    const Mesh up = build_mesh("up", v, {0, 1, 2});
    const Mesh down = build_mesh("down", v, {0, 2, 1});
    EXPECT_EQ(up.normals, (std::vector<double>{0, 0, 1}));
    EXPECT_EQ(down.normals, (std::vector<double>{0, 0, -1}));
}

TEST(BuildMesh, RejectsBadIndicesAndEmptyResult) {
    const std::vector<double> v = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    EXPECT_THROW(build_mesh("m", v, {0, 1, 3}), GeometryError);
    EXPECT_THROW(build_mesh("m", v, {0, 1}), GeometryError);
    EXPECT_THROW(build_mesh("m", v, {0, 0, 1}), GeometryError);  // nothing usable left
    EXPECT_THROW(build_mesh("m", v, {}), GeometryError);
}

TEST(BuildMesh, ViewPointsIntoTheVectors) {
    std::vector<double> v;
    std::vector<uint32_t> t;
    test::cube_soup(v, t);
    Mesh m = build_mesh("cube", v, t);
    m.friction = 0.7;
    m.sink = true;
    const ftn_mesh view = m.view();
    EXPECT_EQ(view.struct_size, sizeof(ftn_mesh));
    EXPECT_STREQ(view.name, "cube");
    EXPECT_EQ(view.vertex_count, 8u);
    EXPECT_EQ(view.triangle_count, 12u);
    EXPECT_EQ(view.vertices, m.vertices.data());
    EXPECT_EQ(view.triangles, m.triangles.data());
    EXPECT_EQ(view.neighbors, m.neighbors.data());
    EXPECT_EQ(view.neighbor_edges, m.neighbor_edges.data());
    EXPECT_EQ(view.normals, m.normals.data());
    EXPECT_EQ(view.bounds_max[2], 1.0);
    EXPECT_EQ(view.friction, 0.7);
    EXPECT_EQ(view.sink, 1u);
}
