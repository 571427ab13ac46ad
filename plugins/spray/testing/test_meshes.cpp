#include "test_meshes.hpp"

#include <fountain/random.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace fountain::spray::kit {

TestMesh::TestMesh(std::string n, std::vector<double> v, std::vector<uint32_t> t)
    : name(std::move(n)), vertices(std::move(v)), triangles(std::move(t)) {
    const size_t nt = triangles.size() / 3;
    neighbors.assign(3 * nt, FTN_NONE);
    neighbor_edges.assign(3 * nt, 0);
    for (size_t i = 0; i < nt; ++i) {
        auto p = [&](int e) { return Eigen::Map<const Eigen::Vector3d>(&vertices[3 * triangles[3 * i + e]]); };
        const Eigen::Vector3d nrm = (p(1) - p(0)).cross(p(2) - p(0)).normalized();
        normals.insert(normals.end(), {nrm.x(), nrm.y(), nrm.z()});
    }
}

ftn_mesh TestMesh::view() const {
    ftn_mesh m{};
    m.struct_size = sizeof m;
    m.name = name.c_str();
    m.vertex_count = uint32_t(vertices.size() / 3);
    m.vertices = vertices.data();
    m.triangle_count = uint32_t(triangles.size() / 3);
    m.triangles = triangles.data();
    m.neighbors = neighbors.data();
    m.neighbor_edges = neighbor_edges.data();
    m.normals = normals.data();
    for (int k = 0; k < 3; ++k) {
        m.bounds_min[k] = INFINITY;
        m.bounds_max[k] = -INFINITY;
        for (size_t i = k; i < vertices.size(); i += 3) {
            m.bounds_min[k] = std::min(m.bounds_min[k], vertices[i]);
            m.bounds_max[k] = std::max(m.bounds_max[k], vertices[i]);
        }
    }
    m.restitution = restitution;
    m.friction = friction;
    m.sink = sink;
    return m;
}

TestMesh plane_mesh(const std::string& name, double z, double half) {
    return TestMesh(name, {-half, -half, z, half, -half, z, half, half, z, -half, half, z},
                                {0, 1, 2, 0, 2, 3});
}

TestMesh incline_mesh(const std::string& name, double angle, double half) {
    const double c = std::cos(angle) * half, s = std::sin(angle) * half;
    // x runs down the slope: (x, y, z) = (c u, y, -s u) for u in [-1, 1].
    return TestMesh(name, {-c, -half, s, c, -half, -s, c, half, -s, -c, half, s}, {0, 1, 2, 0, 2, 3});
}

TestMesh box_mesh(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    std::vector<double> v;
    for (int k = 0; k < 8; ++k) {
        v.push_back(k & 1 ? hi.x() : lo.x());
        v.push_back(k & 2 ? hi.y() : lo.y());
        v.push_back(k & 4 ? hi.z() : lo.z());
    }
    // Each face as two triangles wound counter-clockwise seen from outside.
    const std::vector<uint32_t> t = {
        0, 2, 3, 0, 3, 1,  // z = lo
        4, 5, 7, 4, 7, 6,  // z = hi
        0, 1, 5, 0, 5, 4,  // y = lo
        2, 6, 7, 2, 7, 3,  // y = hi
        0, 4, 6, 0, 6, 2,  // x = lo
        1, 3, 7, 1, 7, 5,  // x = hi
    };
    return TestMesh(name, v, t);
}

BumpyGround::BumpyGround(int n, double size, double base, double amplitude, uint64_t seed)
    : n_(n), size_(size), cell_(size / n) {
    z_.resize(size_t(n + 1) * (n + 1));
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i)
            z_[size_t(j) * (n + 1) + i] = base + amplitude * ftn_random_uniform(seed, 7, uint64_t(j) * (n + 1) + i, 0, 0);
}

TestMesh BumpyGround::mesh(const std::string& name) const {
    std::vector<double> v;
    std::vector<uint32_t> t;
    for (int j = 0; j <= n_; ++j)
        for (int i = 0; i <= n_; ++i) {
            v.push_back(i * cell_);
            v.push_back(j * cell_);
            v.push_back(node(i, j));
        }
    // Cell (i, j) split along the diagonal from (i, j) to (i+1, j+1).
    for (int j = 0; j < n_; ++j)
        for (int i = 0; i < n_; ++i) {
            const uint32_t a = uint32_t(j * (n_ + 1) + i), b = a + 1, c = a + uint32_t(n_ + 1) + 1,
                           d = a + uint32_t(n_ + 1);
            t.insert(t.end(), {a, b, c, a, c, d});
        }
    return TestMesh(name, v, t);
}

double BumpyGround::height(double x, double y) const {
    const double fx = std::clamp(x / cell_, 0.0, double(n_) - 1e-12), fy = std::clamp(y / cell_, 0.0, double(n_) - 1e-12);
    const int i = int(fx), j = int(fy);
    const double u = fx - i, w = fy - j;
    const double z00 = node(i, j), z10 = node(i + 1, j), z11 = node(i + 1, j + 1), z01 = node(i, j + 1);
    // Lower-right triangle (a, b, c) where u >= w, upper-left (a, c, d) else.
    return u >= w ? z00 + u * (z10 - z00) + w * (z11 - z10) : z00 + w * (z01 - z00) + u * (z11 - z01);
}

}  // namespace fountain::spray::kit
