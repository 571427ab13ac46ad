// Regions for masks and drains: boxes, polygons, and bad input.
#include "region.hpp"

#include <fountain/module.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

namespace fountain::wave {
namespace {

TEST(Region, BoxFromTwoCornersInAnyOrder) {
    Region r({{{2, 3}, {0, 1}}}, "box");
    EXPECT_TRUE(r.is_box());
    EXPECT_TRUE(r.contains(1, 2));
    EXPECT_TRUE(r.contains(0, 1));    // lower corner included
    EXPECT_FALSE(r.contains(2, 2));   // upper side excluded
    EXPECT_FALSE(r.contains(-0.1, 2));
}

TEST(Region, LShapedPolygon) {
    Region r({{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}}, "L");
    EXPECT_TRUE(r.contains(0.5, 0.5));
    EXPECT_TRUE(r.contains(1.5, 0.5));
    EXPECT_TRUE(r.contains(0.5, 1.5));
    EXPECT_FALSE(r.contains(1.5, 1.5));  // the notch
    EXPECT_FALSE(r.contains(3, 0.5));
}

TEST(Region, CircleAndAnnulusAreExact) {
    Region c = Region::circle({1, 2, 0.5}, "circle");
    EXPECT_TRUE(c.contains(1, 2));
    EXPECT_TRUE(c.contains(1.499, 2));
    EXPECT_FALSE(c.contains(1.5, 2));  // the circle itself is outside, as a box's upper side
    EXPECT_FALSE(c.contains(1.36, 2.36));
    auto n = c.outward_normal(1.3, 2.4);  // radial
    EXPECT_NEAR(n[0], 0.6, 1e-15);
    EXPECT_NEAR(n[1], 0.8, 1e-15);
    Region a = Region::annulus({0, 0, 1, 2}, "annulus");
    EXPECT_FALSE(a.contains(0, 0));
    EXPECT_FALSE(a.contains(0.99, 0));
    EXPECT_TRUE(a.contains(1, 0));
    EXPECT_TRUE(a.contains(0, -1.99));
    EXPECT_FALSE(a.contains(2, 0));
    n = a.outward_normal(0, 1.1);  // near the inner circle: out of the water is towards the centre
    EXPECT_NEAR(n[1], -1, 1e-15);
    n = a.outward_normal(0, -1.9);
    EXPECT_NEAR(n[1], -1, 1e-15);
}

TEST(Region, PolygonNormalsPointOutOfEitherWinding) {
    for (bool clockwise : {false, true}) {
        std::vector<std::array<double, 2>> pts{{0, 0}, {2, 0}, {2, 1}, {0, 1}};
        if (clockwise) std::reverse(pts.begin(), pts.end());
        Region r(pts, "p");
        auto n = r.outward_normal(1.9, 0.5);
        EXPECT_DOUBLE_EQ(n[0], 1);
        EXPECT_DOUBLE_EQ(n[1], 0);
        n = r.outward_normal(1, 0.05);
        EXPECT_DOUBLE_EQ(n[1], -1);
    }
    Region box({{{0, 0}, {1, 1}}}, "box");
    EXPECT_DOUBLE_EQ(box.outward_normal(0.5, 0.95)[1], 1);
}

TEST(Region, BadInputNamesTheKey) {
    auto message = [](std::vector<std::array<double, 2>> pts) {
        try {
            Region r(std::move(pts), "'mask'");
        } catch (const sdk::Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(message({{{0, 0}}}).find("'mask': a region needs two corners"), std::string::npos);
    EXPECT_NE(message({{{0, 0}, {0, 1}}}).find("must differ in both x and y"), std::string::npos);
    EXPECT_NE(message({{{0, 0}, {1, 1}, {2, 2}}}).find("zero area"), std::string::npos);
    EXPECT_NE(message({{{0, 0}, {1, std::nan("")}, {2, 0}}}).find("not a finite number"), std::string::npos);
    auto round = [](const std::function<Region()>& make) {
        try {
            make();
        } catch (const sdk::Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(round([] { return Region::circle({0, 0, 0}, "'c'"); }).find("'c': the radius must be > 0 m"),
              std::string::npos);
    EXPECT_NE(round([] { return Region::circle({0, INFINITY, 1}, "'c'"); }).find("not a finite number"),
              std::string::npos);
    EXPECT_NE(round([] { return Region::annulus({0, 0, 2, 1}, "'a'"); }).find("below the outer radius"),
              std::string::npos);
}

}  // namespace
}  // namespace fountain::wave
