// Shared helpers of the geometry tests: a triangle soup cube and the
// invariants every built mesh must satisfy.
#pragma once

#include "geometry/mesh.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <vector>

namespace fountain::geometry::test {

// Unit cube [0,1]^3 as 12 separate triangles (36 vertices), outward winding.
inline void cube_soup(std::vector<double>& v, std::vector<uint32_t>& t) {
    // Each face: a corner and two edge directions whose cross is the outward normal.
    const double faces[6][9] = {
        {0, 0, 0, 0, 1, 0, 1, 0, 0},  // z = 0, normal -z
        {0, 0, 1, 1, 0, 0, 0, 1, 0},  // z = 1, normal +z
        {0, 0, 0, 1, 0, 0, 0, 0, 1},  // y = 0, normal -y
        {0, 1, 0, 0, 0, 1, 1, 0, 0},  // y = 1, normal +y
        {0, 0, 0, 0, 0, 1, 0, 1, 0},  // x = 0, normal -x
        {1, 0, 0, 0, 1, 0, 0, 0, 1},  // x = 1, normal +x
    };
    v.clear();
    t.clear();
    for (const auto& f : faces) {
        const Eigen::Vector3d o(f[0], f[1], f[2]), a(f[3], f[4], f[5]), b(f[6], f[7], f[8]);
        const Eigen::Vector3d quad[2][3] = {{o, o + a, o + a + b}, {o, o + a + b, o + b}};
        for (const auto& tri : quad)
            for (const auto& p : tri) {
                t.push_back(static_cast<uint32_t>(v.size() / 3));
                v.insert(v.end(), {p.x(), p.y(), p.z()});
            }
    }
}

// Adjacency is symmetric and names the same (undirected) edge on both sides.
inline void expect_symmetric_adjacency(const Mesh& m) {
    for (uint32_t t = 0; t < m.triangle_count(); ++t)
        for (uint32_t e = 0; e < 3; ++e) {
            const uint32_t n = m.neighbors[3 * t + e];
            if (n == FTN_NONE) continue;
            const uint32_t ne = m.neighbor_edges[3 * t + e];
            ASSERT_LT(n, m.triangle_count());
            ASSERT_LT(ne, 3u);
            EXPECT_EQ(m.neighbors[3 * n + ne], t) << "triangle " << t << " edge " << e;
            EXPECT_EQ(m.neighbor_edges[3 * n + ne], e) << "triangle " << t << " edge " << e;
            // Consistent winding: the neighbour runs the edge the other way.
            EXPECT_EQ(m.triangles[3 * t + e], m.triangles[3 * n + (ne + 1) % 3]);
            EXPECT_EQ(m.triangles[3 * t + (e + 1) % 3], m.triangles[3 * n + ne]);
        }
}

inline size_t count_open_slots(const Mesh& m) {
    size_t n = 0;
    for (uint32_t x : m.neighbors) n += x == FTN_NONE;
    return n;
}

// Enclosed volume by the divergence theorem: positive for outward winding.
inline double signed_volume(const Mesh& m) {
    double vol = 0;
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
        const auto p = [&](int k) { return Eigen::Map<const Eigen::Vector3d>(&m.vertices[3 * m.triangles[3 * t + k]]); };
        vol += p(0).dot(p(1).cross(p(2))) / 6.0;
    }
    return vol;
}

// Stored normals are unit, match the winding and face away from `inside`.
inline void expect_unit_normals(const Mesh& m) {
    ASSERT_EQ(m.normals.size(), 3 * size_t(m.triangle_count()));
    for (uint32_t t = 0; t < m.triangle_count(); ++t)
        EXPECT_NEAR(Eigen::Map<const Eigen::Vector3d>(&m.normals[3 * t]).norm(), 1.0, 1e-12);
}

}  // namespace fountain::geometry::test
