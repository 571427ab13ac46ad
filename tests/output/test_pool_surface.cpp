#include "output/pool_surface.hpp"

#include "output/output_error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace fountain::output;

namespace {
struct Grid {
    uint32_t nx, ny;
    std::vector<double> h, g;
    std::vector<uint8_t> mask;
    ftn_heightfield view() const {
        ftn_heightfield f{};
        f.struct_size = sizeof f;
        f.nx = nx;
        f.ny = ny;
        f.origin[0] = -1;
        f.origin[1] = 2;
        f.dx = 0.5;
        f.dy = 0.25;
        f.height = h.data();
        f.ground = g.data();
        f.mask = mask.empty() ? nullptr : mask.data();
        f.level = 0.1;
        return f;
    }
};
}  // namespace

TEST(PoolSurface, OneVertexPerMaskedNodeTwoTrianglesPerFullCell) {
    Grid g{4, 3, std::vector<double>(12, 0.1), std::vector<double>(12, 0.0), std::vector<uint8_t>(12, 1)};
    g.mask[0] = 0;  // corner node out: its one cell goes
    const PoolSurface s = build_pool_surface(g.view(), "pool");
    EXPECT_EQ(s.points.size() / 3, 11u);
    EXPECT_EQ(s.triangles.size() / 3, 2u * (3 * 2 - 1));
    // Node (1, 0) is the first vertex: x = -1 + 0.5, y = 2.
    EXPECT_FLOAT_EQ(s.points[0], -0.5f);
    EXPECT_FLOAT_EQ(s.points[1], 2.0f);
    EXPECT_FLOAT_EQ(s.points[2], 0.1f);
    // Flat water: normals straight up; triangles counter-clockwise from +z.
    for (size_t i = 0; i < s.normals.size(); i += 3) EXPECT_FLOAT_EQ(s.normals[i + 2], 1.0f);
    for (size_t t = 0; t < s.triangles.size(); t += 3) {
        const float* a = &s.points[3 * s.triangles[t]];
        const float* b = &s.points[3 * s.triangles[t + 1]];
        const float* c = &s.points[3 * s.triangles[t + 2]];
        EXPECT_GT((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]), 0.f);
    }
}

TEST(PoolSurface, SlopeTiltsNormals) {
    Grid g{3, 3, {}, std::vector<double>(9, 0.0), {}};
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) g.h.push_back(0.5 * i * 0.5);  // dh/dx = 0.5
    const PoolSurface s = build_pool_surface(g.view(), "pool");
    EXPECT_EQ(s.points.size() / 3, 9u);  // null mask: every node
    EXPECT_NEAR(s.normals[3 * 4 + 0], -0.5 / std::sqrt(1.25), 1e-6);
    EXPECT_NEAR(s.normals[3 * 4 + 2], 1.0 / std::sqrt(1.25), 1e-6);
}

TEST(PoolSurface, BadGridsAreErrors) {
    Grid g{2, 2, {0, 0, NAN, 0}, {0, 0, 0, 0}, {1, 1, 1, 1}};
    EXPECT_THROW(build_pool_surface(g.view(), "pool"), OutputError);
    ftn_heightfield empty{};
    EXPECT_THROW(build_pool_surface(empty, "pool"), OutputError);
}
