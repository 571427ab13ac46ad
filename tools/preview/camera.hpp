// The preview camera: from output.preview.camera, or when the scene gives
// none a default that frames the whole scene (meshes, particles, pools)
// from the front right, above, with +z up.
#pragma once

#include "output/snapshot.hpp"
#include "scene/output_settings.hpp"

#include <Eigen/Core>

namespace fountain::preview {

struct Bounds {
    Eigen::Vector3d min{0, 0, 0}, max{0, 0, 0};
    bool empty = true;
    void add(const Eigen::Vector3d& p);
};

// Everything the snapshot would draw (non-finite points ignored).
Bounds scene_bounds(const output::Snapshot& snapshot);

struct Camera {
    Eigen::Vector3d eye, target, up;
    double fov_deg = 40;  // vertical
    int width = 0, height = 0;
    double near = 0.01, far = 100;
    Eigen::Matrix4d view() const;
    Eigen::Matrix4d projection() const;
    // Pixels per metre at unit distance along the view direction.
    double focal_pixels() const;
};

// OutputError for a size outside [1, 16384], eye == target, up parallel to
// the view direction, a fov outside (0, 180) or non-finite values.
void validate_preview_settings(const PreviewSettings& settings);

// The camera for a frame (settings validated first).
Camera make_camera(const PreviewSettings& settings, const output::Snapshot& snapshot);

}  // namespace fountain::preview
