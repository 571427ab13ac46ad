// Edge adjacency: symmetric links, open, non-manifold and flipped edges.
#include "geometry/adjacency.hpp"
#include "geometry/primitives.hpp"

#include "mesh_checks.hpp"

using namespace fountain::geometry;

TEST(Adjacency, ClosedCubeIsSymmetric) {
    std::vector<double> v;
    std::vector<uint32_t> t;
    test::cube_soup(v, t);
    const Mesh m = build_mesh("cube", v, t);
    EXPECT_EQ(test::count_open_slots(m), 0u);
    EXPECT_EQ(m.report.nonmanifold_edges, 0u);
    EXPECT_EQ(m.report.inconsistent_edges, 0u);
    test::expect_symmetric_adjacency(m);
}

TEST(Adjacency, EveryEdgeOfIcosphereAndTorusHasANeighbour) {
    for (const Mesh& m : {make_icosphere(1.0, 4), make_torus(2.0, 0.5, 64, 24)}) {
        EXPECT_EQ(test::count_open_slots(m), 0u) << m.name;
        test::expect_symmetric_adjacency(m);
        // Neighbour of neighbour through neighbor_edges is the triangle itself.
        for (uint32_t s = 0; s < m.neighbors.size(); ++s)
            ASSERT_EQ(m.neighbors[3 * m.neighbors[s] + m.neighbor_edges[s]], s / 3);
    }
}

TEST(Adjacency, EdgeNumbering) {
    // Two triangles sharing edge 1-2: edge 1 (BC) of t0 and edge 2 (CA) of t1.
    const Adjacency a = build_adjacency({0, 1, 2, 3, 2, 1});
    EXPECT_EQ(a.neighbors, (std::vector<uint32_t>{FTN_NONE, 1, FTN_NONE, FTN_NONE, 0, FTN_NONE}));
    EXPECT_EQ(a.neighbor_edges[1], 1u);
    EXPECT_EQ(a.neighbor_edges[4], 1u);
    EXPECT_EQ(a.open_edges, 4u);
    EXPECT_EQ(a.inconsistent_edges, 0u);

    const Adjacency b = build_adjacency({0, 1, 2, 2, 1, 3});  // t1 edge 0 = 2->1
    EXPECT_EQ(b.neighbors[1], 1u);
    EXPECT_EQ(b.neighbor_edges[1], 0u);
    EXPECT_EQ(b.neighbors[3], 0u);
    EXPECT_EQ(b.neighbor_edges[3], 1u);
}

TEST(Adjacency, SquareOfTwoTrianglesHasFourOpenEdges) {
    const std::vector<double> v = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const Mesh m = build_mesh("square", v, {0, 1, 2, 0, 2, 3});
    EXPECT_EQ(m.report.open_edges, 4u);
    EXPECT_EQ(test::count_open_slots(m), 4u);
    test::expect_symmetric_adjacency(m);
    ASSERT_EQ(m.report.warnings.size(), 1u);
    EXPECT_NE(m.report.warnings[0].find("4 open edges"), std::string::npos);
}

TEST(Adjacency, NonManifoldEdgeIsOpenForAllItsTriangles) {
    // Three fins on the edge 0-1.
    const std::vector<double> v = {0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1};
    const Mesh m = build_mesh("fins", v, {0, 1, 2, 1, 0, 3, 0, 1, 4});
    EXPECT_EQ(m.report.nonmanifold_edges, 1u);
    EXPECT_EQ(m.report.open_edges, 6u);
    EXPECT_EQ(test::count_open_slots(m), 9u);
    bool warned = false;
    for (const auto& w : m.report.warnings) warned |= w.find("1 non-manifold") != std::string::npos;
    EXPECT_TRUE(warned);
}

TEST(Adjacency, FlippedWindingIsLinkedAndCounted) {
    const std::vector<double> v = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const Mesh m = build_mesh("flip", v, {0, 1, 2, 0, 3, 2});  // both run 2->0 (edge 2 of each)
    EXPECT_EQ(m.report.inconsistent_edges, 1u);
    EXPECT_EQ(m.neighbors[2], 1u);
    EXPECT_EQ(m.neighbors[5], 0u);
    EXPECT_EQ(m.neighbor_edges[2], 2u);
}
