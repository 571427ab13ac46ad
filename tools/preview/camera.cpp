#include "preview/camera.hpp"

#include "output/output_error.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace fountain::preview {

using output::OutputError;

void Bounds::add(const Eigen::Vector3d& p) {
    if (!p.allFinite()) return;
    if (empty) {
        min = max = p;
        empty = false;
    } else {
        min = min.cwiseMin(p);
        max = max.cwiseMax(p);
    }
}

Bounds scene_bounds(const output::Snapshot& s) {
    Bounds b;
    auto add_mesh = [&](const geometry::Mesh* m) {
        if (!m) return;
        for (size_t i = 0; i + 2 < m->vertices.size(); i += 3)
            b.add({m->vertices[i], m->vertices[i + 1], m->vertices[i + 2]});
    };
    for (const auto* m : s.meshes) add_mesh(m);
    for (const auto& w : s.wetmaps) add_mesh(w.mesh);
    for (const auto& p : s.particles)
        if (p.position)
            for (size_t i = 0; i < p.count; ++i)
                b.add({p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2]});
    for (const auto& f : s.fields) {
        const ftn_heightfield& g = f.grid;
        if (!g.height || g.nx == 0 || g.ny == 0) continue;
        double zmin = INFINITY, zmax = -INFINITY;
        for (size_t i = 0; i < size_t(g.nx) * g.ny; ++i) {
            if (g.mask && !g.mask[i]) continue;
            if (std::isfinite(g.height[i])) zmin = std::min(zmin, g.height[i]), zmax = std::max(zmax, g.height[i]);
        }
        if (zmin > zmax) continue;
        b.add({g.origin[0], g.origin[1], zmin});
        b.add({g.origin[0] + (g.nx - 1) * g.dx, g.origin[1] + (g.ny - 1) * g.dy, zmax});
    }
    return b;
}

void validate_preview_settings(const PreviewSettings& p) {
    if (p.width < 1 || p.height < 1 || p.width > 16384 || p.height > 16384)
        throw OutputError("output.preview.size must be within [1, 16384] (got " + std::to_string(p.width) + " x " +
                          std::to_string(p.height) + ")");
    if (!p.has_camera) return;
    const Eigen::Vector3d eye(p.eye), target(p.target), up(p.up);
    if (!eye.allFinite() || !target.allFinite() || !up.allFinite() || !std::isfinite(p.fov))
        throw OutputError("output.preview.camera: eye, target, up and fov must be finite numbers");
    if (!(p.fov > 0 && p.fov < 180))
        throw OutputError("output.preview.camera.fov must be in (0, 180) degrees (got " + std::to_string(p.fov) + ")");
    const Eigen::Vector3d view = target - eye;
    if (view.norm() <= 1e-12 * std::max(1.0, eye.norm()))
        throw OutputError("output.preview.camera: eye and target are the same point");
    if (up.norm() == 0 || view.normalized().cross(up.normalized()).norm() < 1e-6)
        throw OutputError("output.preview.camera.up is zero or parallel to the view direction (target - eye)");
}

Camera make_camera(const PreviewSettings& p, const output::Snapshot& s) {
    validate_preview_settings(p);
    Camera c;
    c.width = p.width;
    c.height = p.height;
    Bounds b = scene_bounds(s);
    if (b.empty) {
        b.min = Eigen::Vector3d(-0.5, -0.5, -0.5);
        b.max = Eigen::Vector3d(0.5, 0.5, 0.5);
    }
    const Eigen::Vector3d centre = 0.5 * (b.min + b.max);
    const double radius = std::max(0.5 * (b.max - b.min).norm(), 1e-3);
    if (p.has_camera) {
        c.eye = Eigen::Vector3d(p.eye);
        c.target = Eigen::Vector3d(p.target);
        c.up = Eigen::Vector3d(p.up).normalized();
        c.fov_deg = p.fov;
    } else {
        c.fov_deg = 40;
        const double half_y = c.fov_deg * std::numbers::pi / 360.0;
        const double half_x = std::atan(std::tan(half_y) * double(c.width) / double(c.height));
        const double dist = 1.05 * radius / std::sin(std::min(half_x, half_y));
        c.target = centre;
        c.eye = centre + dist * Eigen::Vector3d(0.55, -1.0, 0.6).normalized();
        c.up = Eigen::Vector3d(0, 0, 1);
    }
    const double d = (centre - c.eye).norm();
    c.far = d + 1.5 * radius + 1e-3;
    c.near = std::max(d - 1.5 * radius, c.far * 1e-4);
    return c;
}

Eigen::Matrix4d Camera::view() const {
    const Eigen::Vector3d f = (target - eye).normalized();
    const Eigen::Vector3d r = f.cross(up).normalized();
    const Eigen::Vector3d u = r.cross(f);
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<1, 3>(0, 0) = r.transpose();
    m.block<1, 3>(1, 0) = u.transpose();
    m.block<1, 3>(2, 0) = -f.transpose();
    m(0, 3) = -r.dot(eye);
    m(1, 3) = -u.dot(eye);
    m(2, 3) = f.dot(eye);
    return m;
}

Eigen::Matrix4d Camera::projection() const {
    const double t = 1.0 / std::tan(fov_deg * std::numbers::pi / 360.0);
    const double aspect = double(width) / double(height);
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    m(0, 0) = t / aspect;
    m(1, 1) = t;
    m(2, 2) = (far + near) / (near - far);
    m(2, 3) = 2 * far * near / (near - far);
    m(3, 2) = -1;
    return m;
}

double Camera::focal_pixels() const { return 0.5 * height / std::tan(fov_deg * std::numbers::pi / 360.0); }

}  // namespace fountain::preview
