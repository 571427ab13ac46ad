#include "preview/sphere_cull.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace fountain::preview {

SphereCull::SphereCull(const std::vector<float>& spheres, const Camera& cam) {
    const int w = cam.width, h = cam.height;
    const Eigen::Matrix4d m = cam.projection() * cam.view();
    const Eigen::Vector3d fwd = (cam.target - cam.eye).normalized();
    const double focal = cam.focal_pixels();
    // Window depth 0.5 (m22 z + m23) / -z + 0.5 at view depth d = -z, scaled
    // to the buffer's 32-bit values.
    const double unit = 4294967295.0, m22 = cam.projection()(2, 2), m23 = cam.projection()(2, 3);
    int x0 = w, x1 = -1, y0 = h, y1 = -1;
    footprints_.resize(spheres.size() / 4);
    for (size_t i = 0; i < footprints_.size(); ++i) {
        Footprint& f = footprints_[i];
        const Eigen::Vector3d c(spheres[4 * i], spheres[4 * i + 1], spheres[4 * i + 2]);
        const double r = spheres[4 * i + 3];
        const Eigen::Vector3d to_centre = c - cam.eye;
        const double d2 = to_centre.squaredNorm(), along = to_centre.dot(fwd);
        f.keep = !(along - r > cam.near) || !(d2 > r * r);
        if (f.keep) continue;
        // The pixels its rays meet lie within f (tan(t + a) - tan t) of the
        // centre's (t the centre's angle off the view axis, a = asin(r / d):
        // the sprite's own bound, kSphereVS).
        const double tan_t = std::sqrt(std::max(d2 - along * along, 0.0)) / along, tan_a = r / std::sqrt(d2 - r * r),
                     below = 1.0 - tan_t * tan_a;
        f.keep = !(below > 0.05);
        if (f.keep) continue;
        f.reach = focal * ((tan_t + tan_a) / below - tan_t) * 1.01 + 0.01;
        const Eigen::Vector4d clip = m * c.homogeneous();
        f.x = (0.5 * clip.x() / clip.w() + 0.5) * w;
        f.y = (0.5 * clip.y() / clip.w() + 0.5) * h;
        // Every point of the sphere is at least along - r deep, and the
        // window depth grows with the depth along the view axis.
        f.depth = (0.5 * (m23 / (along - r) - m22) + 0.5 - 1e-5) * unit;
        x0 = std::min(x0, std::max(0, int(std::floor(f.x - f.reach - 0.5))));
        x1 = std::max(x1, std::min(w - 1, int(std::ceil(f.x + f.reach))));
        y0 = std::min(y0, std::max(0, int(std::floor(f.y - f.reach - 0.5))));
        y1 = std::max(y1, std::min(h - 1, int(std::ceil(f.y + f.reach))));
    }
    if (x1 >= x0 && y1 >= y0) rect_ = {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

std::vector<uint32_t> SphereCull::shown(const std::vector<uint32_t>& depth) const {
    std::vector<uint32_t> kept;
    kept.reserve(footprints_.size());
    const Rect& b = rect_;
    for (uint32_t i = 0; i < footprints_.size(); ++i) {
        const Footprint& f = footprints_[i];
        bool keep = f.keep;
        // Its pixels (their centres within reach of the centre's) on the image.
        const int x0 = std::max(b.x, int(std::floor(f.x - f.reach - 0.5))),
                  x1 = std::min(b.x + b.width - 1, int(std::ceil(f.x + f.reach)));
        const int y0 = std::max(b.y, int(std::floor(f.y - f.reach - 0.5))),
                  y1 = std::min(b.y + b.height - 1, int(std::ceil(f.y + f.reach)));
        for (int py = y0; py <= y1 && !keep; ++py)
            for (int px = x0; px <= x1; ++px) {
                const double dx = px + 0.5 - f.x, dy = py + 0.5 - f.y;
                if (dx * dx + dy * dy <= f.reach * f.reach &&
                    double(depth[size_t(py - b.y) * size_t(b.width) + size_t(px - b.x)]) >= f.depth) {
                    keep = true;
                    break;
                }
            }
        if (keep) kept.push_back(i);
    }
    return kept;
}

std::vector<uint32_t> SphereCull::shown(const GlApi& gl, std::vector<uint32_t>& depth) const {
    depth.resize(size_t(rect_.width) * size_t(rect_.height));
    gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    if (!depth.empty())
        gl.ReadPixels(rect_.x, rect_.y, rect_.width, rect_.height, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, depth.data());
    return shown(depth);
}

}  // namespace fountain::preview
