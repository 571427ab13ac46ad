// Scene transforms: p' = T + Rz Ry Rx (S p).
#include "geometry/mesh.hpp"

#include <Eigen/Geometry>

#include <algorithm>

namespace fountain::geometry {

Eigen::Matrix3d Transform::linear() const {
    using Eigen::AngleAxisd;
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    const Eigen::Matrix3d r = (AngleAxisd(rotate_deg.z() * kDeg, Eigen::Vector3d::UnitZ()) *
                               AngleAxisd(rotate_deg.y() * kDeg, Eigen::Vector3d::UnitY()) *
                               AngleAxisd(rotate_deg.x() * kDeg, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    return r * scale.asDiagonal();
}

Eigen::Vector3d Transform::apply(const Eigen::Vector3d& p) const { return translate + linear() * p; }

Mesh transform_mesh(const Mesh& mesh, const Transform& transform, double tolerance) {
    const Eigen::Matrix3d m = transform.linear();
    std::vector<double> vertices(mesh.vertices.size());
    for (size_t i = 0; i + 2 < mesh.vertices.size(); i += 3) {
        const Eigen::Vector3d p = transform.translate + m * Eigen::Map<const Eigen::Vector3d>(&mesh.vertices[i]);
        std::copy(p.data(), p.data() + 3, &vertices[i]);
    }
    std::vector<uint32_t> triangles = mesh.triangles;
    if (m.determinant() < 0)
        for (size_t t = 0; t + 2 < triangles.size(); t += 3) std::swap(triangles[t + 1], triangles[t + 2]);
    Mesh out = build_mesh(mesh.name, vertices, triangles, tolerance);
    out.source = mesh.source;
    out.restitution = mesh.restitution;
    out.friction = mesh.friction;
    out.sink = mesh.sink;
    return out;
}

}  // namespace fountain::geometry
