// The colour pass's spheres (preview::SphereCull): a sphere is left out
// only when every pixel it may cover holds something nearer than its
// nearest point; the rest keep their order.
#include "preview/sphere_cull.hpp"

#include <gtest/gtest.h>

#include <cmath>

using fountain::preview::Camera;
using fountain::preview::SphereCull;

namespace {

// Looking along +y from (0, -5, 0), z up, 320 x 240, fov 40, depth 1-20 m.
Camera front_camera() {
    Camera c;
    c.eye = {0, -5, 0};
    c.target = {0, 0, 0};
    c.up = {0, 0, 1};
    c.fov_deg = 40;
    c.width = 320;
    c.height = 240;
    c.near = 1;
    c.far = 20;
    return c;
}

// The buffer's value (GL_UNSIGNED_INT) of a surface at view depth d.
uint32_t depth_value(const Camera& c, double d) {
    const double z = 0.5 * ((c.far + c.near) / (c.far - c.near) - 2 * c.far * c.near / ((c.far - c.near) * d)) + 0.5;
    return uint32_t(std::lround(z * 4294967295.0));
}

// A depth buffer over the cull's rect, `d` everywhere.
std::vector<uint32_t> buffer(const SphereCull& cull, uint32_t d) {
    return std::vector<uint32_t>(size_t(cull.rect().width) * size_t(cull.rect().height), d);
}

}  // namespace

TEST(SphereCull, KeepsSpheresInFrontOfTheBufferAndDropsHiddenOnes) {
    const Camera cam = front_camera();
    // Three spheres of 5 cm at 5 m: the first and third on the axis, the
    // second 0.3 m to the right.
    const std::vector<float> spheres = {0, 0, 0, 0.05f, 0.3f, 0, 0, 0.05f, 0, 0.5f, 0, 0.05f};
    const SphereCull cull(spheres, cam);
    ASSERT_GT(cull.rect().width, 0);
    EXPECT_EQ(cull.shown(buffer(cull, depth_value(cam, 10.0))), (std::vector<uint32_t>{0, 1, 2}));  // a wall behind
    EXPECT_TRUE(cull.shown(buffer(cull, depth_value(cam, 4.0))).empty());                            // a wall in front
    // A surface 1 cm behind the spheres' nearest points (the two at 5 m)
    // lets them show (their surface may be the nearest there), and so does
    // one right at their nearest points (the margin keeps them); the third,
    // 0.5 m further, is hidden by either.
    EXPECT_EQ(cull.shown(buffer(cull, depth_value(cam, 5.0 - 0.05 + 0.01))).size(), 2u);  // not the one at 5.5 m
    EXPECT_EQ(cull.shown(buffer(cull, depth_value(cam, 5.0 - 0.05))).size(), 2u);
}

TEST(SphereCull, OneUncoveredPixelKeepsASphere) {
    const Camera cam = front_camera();
    const std::vector<float> spheres = {0, 0, 0, 0.05f};
    const SphereCull cull(spheres, cam);
    const SphereCull::Rect& r = cull.rect();
    // The sphere covers about f tan(asin(0.01)) = 3.3 pixels around the
    // image's centre (160, 120).
    EXPECT_LE(r.x, 157);
    EXPECT_GE(r.x + r.width, 163);
    std::vector<uint32_t> d = buffer(cull, depth_value(cam, 3.0));
    EXPECT_TRUE(cull.shown(d).empty());
    d[size_t(120 - r.y) * size_t(r.width) + size_t(161 - r.x)] = depth_value(cam, 10.0);  // inside its outline
    EXPECT_EQ(cull.shown(d), (std::vector<uint32_t>{0}));
    d[size_t(120 - r.y) * size_t(r.width) + size_t(161 - r.x)] = depth_value(cam, 3.0);
    d[0] = depth_value(cam, 10.0);  // a corner of the rect its rays do not meet
    EXPECT_TRUE(cull.shown(d).empty());
}

TEST(SphereCull, SpheresAtTheNearPlaneOrOffTheImageAreHandled) {
    const Camera cam = front_camera();
    // One crossing the near plane (kept whatever the buffer), one behind
    // the eye (kept: the GPU decides), one far off the image (no pixel:
    // left out).
    const std::vector<float> spheres = {0, -4.0f, 0, 0.05f, 0, -6.0f, 0, 0.05f, 40.0f, 0, 0, 0.05f};
    const SphereCull cull(spheres, cam);
    EXPECT_EQ(cull.shown(buffer(cull, depth_value(cam, 1.0))), (std::vector<uint32_t>{0, 1}));
}
