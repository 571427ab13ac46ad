// Regions for masks and drains: boxes, polygons, and bad input.
#include "region.hpp"

#include <fountain/module.hpp>

#include <gtest/gtest.h>

#include <cmath>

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
}

}  // namespace
}  // namespace fountain::wave
