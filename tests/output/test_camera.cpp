#include "preview/camera.hpp"

#include "output/output_error.hpp"
#include "output_test_util.hpp"

#include <gtest/gtest.h>

using namespace fountain;
using fountain::output::OutputError;

namespace {
PreviewSettings with_camera(Eigen::Vector3d eye, Eigen::Vector3d target, Eigen::Vector3d up, double fov) {
    PreviewSettings p;
    p.has_camera = true;
    for (int k = 0; k < 3; ++k) p.eye[k] = eye[k], p.target[k] = target[k], p.up[k] = up[k];
    p.fov = fov;
    return p;
}
Eigen::Vector2d project(const preview::Camera& c, const Eigen::Vector3d& p) {
    const Eigen::Vector4d q = c.projection() * c.view() * Eigen::Vector4d(p.x(), p.y(), p.z(), 1);
    return {q.x() / q.w(), q.y() / q.w()};
}
}  // namespace

TEST(Camera, InvalidCamerasAreClearErrors) {
    const Eigen::Vector3d z(0, 0, 1);
    EXPECT_THROW(preview::validate_preview_settings(with_camera({1, 1, 1}, {1, 1, 1}, z, 40)), OutputError);
    EXPECT_THROW(preview::validate_preview_settings(with_camera({0, 0, 5}, {0, 0, 0}, z, 40)), OutputError);
    EXPECT_THROW(preview::validate_preview_settings(with_camera({0, -5, 0}, {0, 0, 0}, z, 0)), OutputError);
    EXPECT_THROW(preview::validate_preview_settings(with_camera({0, -5, 0}, {0, 0, 0}, z, 180)), OutputError);
    EXPECT_THROW(preview::validate_preview_settings(with_camera({0, -5, 0}, {0, 0, 0}, {0, 0, 0}, 40)), OutputError);
    try {
        preview::validate_preview_settings(with_camera({0, 0, 5}, {0, 0, 0}, z, 40));
    } catch (const OutputError& e) {
        EXPECT_NE(std::string(e.what()).find("parallel"), std::string::npos) << e.what();
    }
    PreviewSettings tiny;
    tiny.width = 0;
    EXPECT_THROW(preview::validate_preview_settings(tiny), OutputError);
    EXPECT_NO_THROW(preview::validate_preview_settings(with_camera({0, -5, 0}, {0, 0, 0}, z, 40)));
}

TEST(Camera, TargetProjectsToTheCentre) {
    PreviewSettings p = with_camera({3, -4, 2}, {0.5, 0.2, 0.1}, {0, 0, 1}, 35);
    const auto c = preview::make_camera(p, {});
    EXPECT_NEAR(project(c, {0.5, 0.2, 0.1}).norm(), 0.0, 1e-9);
    // Up in the world is up in the image.
    EXPECT_GT(project(c, {0.5, 0.2, 0.6}).y(), 0.0);
}

TEST(Camera, DefaultFramesTheWholeScene) {
    const auto box = test::box_mesh({-2, 1, 0}, {3, 2, 4});
    output::Snapshot s;
    s.meshes.push_back(&box);
    PreviewSettings p;  // no camera
    p.width = 960;
    p.height = 540;
    const auto c = preview::make_camera(p, s);
    for (size_t i = 0; i < box.vertices.size(); i += 3) {
        const Eigen::Vector2d q = project(c, {box.vertices[i], box.vertices[i + 1], box.vertices[i + 2]});
        EXPECT_LT(std::abs(q.x()), 1.0);
        EXPECT_LT(std::abs(q.y()), 1.0);
    }
    EXPECT_GT(c.eye.z(), 2.0);  // from above
}
