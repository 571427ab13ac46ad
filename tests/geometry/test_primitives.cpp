// Built-in shapes: closed where promised, symmetric adjacency, outward
// normals, and sizes from closed-form counts, areas and volumes.
#include "geometry/primitives.hpp"

#include "mesh_checks.hpp"

#include <cmath>

using namespace fountain::geometry;

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d centroid(const Mesh& m, uint32_t t) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) c += Eigen::Map<const Eigen::Vector3d>(&m.vertices[3 * m.triangles[3 * t + k]]);
    return c / 3;
}

Eigen::Vector3d normal(const Mesh& m, uint32_t t) { return Eigen::Map<const Eigen::Vector3d>(&m.normals[3 * t]); }

double area(const Mesh& m) {
    double a = 0;
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
        const auto p = [&](int k) { return Eigen::Map<const Eigen::Vector3d>(&m.vertices[3 * m.triangles[3 * t + k]]); };
        a += (p(1) - p(0)).cross(p(2) - p(0)).norm() / 2;
    }
    return a;
}

// Closed, manifold, consistently wound, no warnings.
void expect_closed(const Mesh& m) {
    EXPECT_EQ(test::count_open_slots(m), 0u);
    EXPECT_EQ(m.report.open_edges, 0u);
    EXPECT_EQ(m.report.nonmanifold_edges, 0u);
    EXPECT_EQ(m.report.inconsistent_edges, 0u);
    EXPECT_EQ(m.report.degenerate_triangles, 0u);
    EXPECT_TRUE(m.report.warnings.empty());
    test::expect_symmetric_adjacency(m);
    test::expect_unit_normals(m);
}

long euler(const Mesh& m) {
    return long(m.vertex_count()) - long(3 * m.triangle_count() / 2) + long(m.triangle_count());
}

}  // namespace

TEST(Primitives, PlaneCountsAndOpenEdges) {
    const Mesh m = make_plane(2.0, {1, 2, 3}, {0, 0, 1}, 4);
    EXPECT_EQ(m.triangle_count(), 32u);
    EXPECT_EQ(m.vertex_count(), 25u);
    EXPECT_EQ(m.report.open_edges, 16u);
    EXPECT_EQ(test::count_open_slots(m), 16u);
    test::expect_symmetric_adjacency(m);
    EXPECT_NEAR(area(m), 4.0, 1e-12);
    EXPECT_LT((m.bounds_min - Eigen::Vector3d(0, 1, 3)).norm(), 1e-12);
    EXPECT_LT((m.bounds_max - Eigen::Vector3d(2, 3, 3)).norm(), 1e-12);
    for (uint32_t t = 0; t < m.triangle_count(); ++t) EXPECT_NEAR(normal(m, t).z(), 1.0, 1e-15);
}

TEST(Primitives, PlaneFacesAnyNormal) {
    const Eigen::Vector3d n = Eigen::Vector3d(1, -2, 0.5).normalized();
    const Mesh m = make_plane(1.0, Eigen::Vector3d::Zero(), n, 3);
    for (uint32_t t = 0; t < m.triangle_count(); ++t) EXPECT_NEAR(normal(m, t).dot(n), 1.0, 1e-12);
    const Mesh down = make_plane(1.0, Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitZ());
    EXPECT_NEAR(normal(down, 0).z(), -1.0, 1e-15);
}

TEST(Primitives, InclineRisesTowardPlusY) {
    for (double deg : {10.0, 30.0, 45.0, 80.0}) {
        const double t = deg * kPi / 180;
        const Mesh m = make_incline(2.0, deg);
        EXPECT_LT((normal(m, 0) - Eigen::Vector3d(0, -std::sin(t), std::cos(t))).norm(), 1e-12);
        // Extent in z is size * sin(tilt); the high side is at +y.
        EXPECT_NEAR(m.bounds_max.z() - m.bounds_min.z(), 2.0 * std::sin(t), 1e-12);
        EXPECT_NEAR(m.bounds_max.y(), std::cos(t), 1e-12);
        EXPECT_NEAR(m.bounds_max.x(), 1.0, 1e-12);
    }
}

TEST(Primitives, BoxIsClosedWithOutwardNormals) {
    for (uint32_t div : {1u, 3u}) {
        const Eigen::Vector3d lo(-1, 0, 2), hi(2, 1, 4);
        const Mesh m = make_box(lo, hi, div);
        expect_closed(m);
        EXPECT_EQ(m.triangle_count(), 12u * div * div);
        EXPECT_EQ(m.vertex_count(), 6u * div * div + 2);
        EXPECT_EQ(euler(m), 2);
        EXPECT_NEAR(test::signed_volume(m), 6.0, 1e-12);
        const Eigen::Vector3d mid = (lo + hi) / 2;
        for (uint32_t t = 0; t < m.triangle_count(); ++t) {
            // An axis normal, pointing from the box centre toward the face.
            const Eigen::Vector3d n = normal(m, t);
            EXPECT_NEAR(n.cwiseAbs().maxCoeff(), 1.0, 1e-15);
            EXPECT_GT(n.dot(centroid(m, t) - mid), 0.0);
        }
    }
}

TEST(Primitives, TableTopAtZeroWithWrapEdges) {
    const Mesh m = make_table(1.0, 0.5, 0.1, 2);
    expect_closed(m);
    EXPECT_EQ(m.bounds_max, Eigen::Vector3d(0.5, 0.25, 0));
    EXPECT_EQ(m.bounds_min, Eigen::Vector3d(-0.5, -0.25, -0.1));
    // A top triangle at the +x edge has a neighbour on the side face x = 0.5.
    bool wraps = false;
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
        if (normal(m, t).z() < 0.5) continue;
        for (int e = 0; e < 3; ++e) wraps |= normal(m, m.neighbors[3 * t + e]).x() > 0.5;
    }
    EXPECT_TRUE(wraps);
}

TEST(Primitives, IcosphereIsClosedAndRound) {
    for (uint32_t s : {0u, 1u, 3u}) {
        const Eigen::Vector3d c(0.5, -1, 2);
        const Mesh m = make_icosphere(2.0, s, c);
        expect_closed(m);
        const uint32_t f = 20u << (2 * s);
        EXPECT_EQ(m.triangle_count(), f);
        EXPECT_EQ(m.vertex_count(), f / 2 + 2);
        EXPECT_EQ(euler(m), 2);
        for (uint32_t v = 0; v < m.vertex_count(); ++v)
            EXPECT_NEAR((Eigen::Map<const Eigen::Vector3d>(&m.vertices[3 * v]) - c).norm(), 2.0, 1e-12);
        for (uint32_t t = 0; t < m.triangle_count(); ++t) EXPECT_GT(normal(m, t).dot(centroid(m, t) - c), 0.0);
        EXPECT_GT(test::signed_volume(m), 0.0);
    }
    // Converges to the sphere's volume from inside.
    const double vol = test::signed_volume(make_icosphere(1.0, 5));
    EXPECT_LT(vol, 4.0 / 3 * kPi);
    EXPECT_NEAR(vol, 4.0 / 3 * kPi, 0.01);
}

TEST(Primitives, TorusIsClosedWithOutwardNormals) {
    const double R = 1.0, r = 0.3;
    const Mesh m = make_torus(R, r, 40, 16);
    expect_closed(m);
    EXPECT_EQ(m.triangle_count(), 2u * 40 * 16);
    EXPECT_EQ(m.vertex_count(), 40u * 16);
    EXPECT_EQ(euler(m), 0);
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
        const Eigen::Vector3d c = centroid(m, t);
        const Eigen::Vector3d core = R * Eigen::Vector3d(c.x(), c.y(), 0).normalized();
        EXPECT_GT(normal(m, t).dot(c - core), 0.0);
    }
    // Volume 2 pi^2 R r^2, approached from inside as the segments grow.
    const double exact = 2 * kPi * kPi * R * r * r;
    const double fine = test::signed_volume(make_torus(R, r, 200, 100));
    EXPECT_LT(fine, exact);
    EXPECT_NEAR(fine, exact, 0.002 * exact);
}

TEST(Primitives, FoldSharesItsEdge) {
    for (double bend : {-60.0, 0.0, 30.0, 90.0}) {
        const Mesh m = make_fold(1.0, 0.5, bend, 2);
        EXPECT_EQ(m.triangle_count(), 16u);
        EXPECT_EQ(m.vertex_count(), 15u);  // the fold line's 3 vertices are shared
        EXPECT_EQ(m.report.open_edges, 12u);
        test::expect_symmetric_adjacency(m);
        const double b = bend * kPi / 180;
        const Eigen::Vector3d second(0, std::sin(b), std::cos(b));
        for (uint32_t t = 0; t < m.triangle_count(); ++t) {
            const bool first_face = centroid(m, t).y() < 0;
            EXPECT_LT((normal(m, t) - (first_face ? Eigen::Vector3d::UnitZ() : second)).norm(), 1e-12);
        }
        EXPECT_NEAR(area(m), 1.0, 1e-12);
    }
}

TEST(Primitives, RejectBadArguments) {
    EXPECT_THROW(make_plane(0.0), GeometryError);
    EXPECT_THROW(make_plane(1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), GeometryError);
    EXPECT_THROW(make_plane(1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0), GeometryError);
    EXPECT_THROW(make_box({0, 0, 0}, {1, 0, 1}), GeometryError);
    EXPECT_THROW(make_icosphere(-1.0, 2), GeometryError);
    EXPECT_THROW(make_icosphere(1.0, 10), GeometryError);
    EXPECT_THROW(make_torus(1.0, 1.0, 8, 8), GeometryError);
    EXPECT_THROW(make_torus(1.0, 0.2, 2, 8), GeometryError);
    EXPECT_THROW(make_fold(1.0, 1.0, 180.0), GeometryError);
    EXPECT_THROW(make_table(1.0, std::nan(""), 0.1), GeometryError);
    try {
        make_torus(1.0, 2.0, 8, 8);
    } catch (const GeometryError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("make_torus: ", 0), 0u) << e.what();
    }
}
