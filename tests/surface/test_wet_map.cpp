// §2.6: texels dry as exp(-rate t); a film runs faster over the trail that
// earlier water left than over dry stone, by the configured friction factor.
#include "film_setup.hpp"
#include "geometry/primitives.hpp"
#include "wet_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

using namespace fountain;
using namespace fountain::surface::testing;

namespace {

TEST(WetMap, TexelsDryExponentially) {
    const double rate = 2.0, dt = 1e-3;
    FilmSetup host;
    host.set("model", "report");  // the report's laws
    host.add_geometry("plane", geometry::make_plane(1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 1));
    host.set("wetmap.drying_rate", rate);
    Film film(host, dt, Eigen::Vector3d(0, 0, -9.81));
    film.emit(Eigen::Vector3d(-0.2, -0.3, 0), Eigen::Vector3d::Zero(), 1e-5);
    film.step();  // wets its texel
    const auto& wm = film.module().wet_map();
    uint32_t texel = wm.texel(film.triangle(0), film.u(0), film.v(0));
    ASSERT_FLOAT_EQ(wm.texels()[texel], 1.0f);
    film.clear();
    for (int n = 1; n <= 1000; ++n) {
        film.step();
        if (n % 100 == 0) ASSERT_NEAR(wm.texels()[texel], std::exp(-rate * n * dt), 1e-5 * std::exp(-rate * n * dt));
    }
    // Exposed through fountain.wetmap/1 with the documented layout.
    auto api = static_cast<const ftn_wetmap_api*>(film.desc().get_capability(film.instance(), FTN_CAP_WETMAP));
    ASSERT_NE(api, nullptr);
    ftn_wetmap out{};
    out.struct_size = sizeof out;
    ASSERT_EQ(api->get(film.instance(), &out), FTN_OK);
    EXPECT_EQ(out.resolution, 8u);
    EXPECT_EQ(out.triangle_count, 2u);
    EXPECT_STREQ(out.geometry, "plane");
    EXPECT_EQ(out.texels[texel], wm.texels()[texel]);
    EXPECT_EQ(film.desc().get_capability(film.instance(), "fountain.nothing/1"), nullptr);
}

TEST(WetMap, FilmRunsFasterOverWetTexels) {
    const double theta = 30 * std::numbers::pi / 180, m = 1e-5, k = 1e-4, g = 9.81, dt = 1e-3, factor = 0.5;
    FilmSetup host;
    host.set("model", "report");  // the report's laws
    host.add_geometry("slope", geometry::make_incline(4.0, 30.0, Eigen::Vector3d::Zero(), 4));
    host.set("friction", k);
    host.set("wetmap.drying_rate", 0.0);
    host.set("wetmap.wet_friction_factor", factor);
    Film film(host, dt, Eigen::Vector3d(0, 0, -g));
    const Eigen::Vector3d start(0.1, 1.5 * std::cos(theta), 1.5 * std::sin(theta));
    const double t_end = 0.5, v_dry = m * g * std::sin(theta) / k;  // tau = m / k = 0.1 s

    film.emit(start, Eigen::Vector3d::Zero(), m);  // first particle: dry stone
    for (int n = 0; n < 2000; ++n) film.step();    // runs 0.9 m on, wetting its path
    film.clear();
    film.emit(start, Eigen::Vector3d::Zero(), m);  // second particle: same path, now wet
    for (int n = 0; n < int(t_end / dt + 0.5); ++n) film.step();
    // Dry: v(t) = v_inf (1 - e^{-k t/m}). Wet trail: k -> factor k, so v_inf / factor.
    // The very first texel is its own, still dry; allow 2%.
    const double kw = factor * k;
    const double expected_wet = m * g * std::sin(theta) / kw * (1 - std::exp(-kw * t_end / m));
    const double dry = v_dry * (1 - std::exp(-k * t_end / m));
    EXPECT_NEAR(film.velocity(0).norm(), expected_wet, 0.02 * expected_wet);
    EXPECT_GT(film.velocity(0).norm(), 1.5 * dry);
}

}  // namespace

namespace {

// Flow-based trail: under a steady flow q per unit width a texel's trail
// settles at q / saturation_flow, so the friction factor follows the flow.
double settled_trail(double flow_per_width) {
    const double area = 0.02, rate = 2.0, q_sat = 2.0, dt = 1.0 / 240, m = 1e-4;
    const uint32_t res = 8;
    fountain::surface::WetMap wm(1, res, rate, 0.25, q_sat, {area});
    const double width = std::sqrt(2 * area) / res;
    const uint32_t texel = wm.texel(0, 0.3, 0.3);
    double owed = 0;  // mass due through the texel, fed as whole particles
    for (int n = 0; n < 240 * 10; ++n) {
        wm.dry(dt);
        owed += flow_per_width * width * dt;
        std::vector<uint32_t> trail;
        while (owed >= m) {
            trail.push_back(texel);
            owed -= m;
        }
        std::vector<double> mass(trail.size(), m);
        wm.wet({}, trail, mass.data());
    }
    return wm.trail()[texel];
}

TEST(WetMap, FlowBasedTrailFollowsTheFlowPerWidth) {
    double low = settled_trail(0.2), high = settled_trail(1.0);
    EXPECT_NEAR(low, 0.2 / 2.0, 0.01);
    EXPECT_NEAR(high, 1.0 / 2.0, 0.03);
    fountain::surface::WetMap wm(1, 8, 2.0, 0.25, 2.0, {0.02});
    EXPECT_DOUBLE_EQ(wm.friction_factor(0), 1.0);  // dry
}

TEST(WetMap, FlowBasedTrailSaturatesAtOne) {
    fountain::surface::WetMap wm(1, 8, 2.0, 0.25, 2.0, {0.02});
    std::vector<uint32_t> trail(1000, 0);
    std::vector<double> mass(1000, 1.0);
    wm.wet({}, trail, mass.data());
    EXPECT_NEAR(wm.friction_factor(0), 0.25, 1e-12);
}

}  // namespace

namespace {

// The texel of (u, v): column floor(u res) and row floor(v res), clamped to
// the layout, and on the diagonal (column + row >= res, the squares the
// triangle's hypotenuse cuts) the used texel beside it: one column left if
// the column is the larger, else one row down. Checked on every cell of a
// fine grid, cell edges, the diagonal and points just outside included.
TEST(WetMap, TexelIndexFoldsTheDiagonalIntoUsedTexels) {
    for (uint32_t res : {1u, 2u, 3u, 8u, 13u}) {
        const int n = 8 * int(res);
        for (int i = -1; i <= n + 1; ++i)
            for (int j = -1; j <= n + 1 - i; ++j) {
                const double u = double(i) / n, v = double(j) / n;
                int a = std::clamp(int(u * res), 0, int(res) - 1), b = std::clamp(int(v * res), 0, int(res) - 1);
                if (a + b >= int(res)) (a > b ? a : b) -= 1;
                uint32_t column = 99, row = 99;
                const uint32_t k = fountain::surface::texel_index(res, 5, u, v, column, row);
                ASSERT_EQ(column, uint32_t(a)) << res << " " << u << " " << v;
                ASSERT_EQ(row, uint32_t(b)) << res << " " << u << " " << v;
                ASSERT_LT(a + b, int(res));  // a used texel
                ASSERT_EQ(k, (5 * res + row) * res + column);
            }
    }
}

// The step's table form gives texel_index's texel, column and row: on the
// same grid, points far outside (clamped alike) and NaN (column and row 0)
// included, on several triangles and at the largest resolution.
TEST(WetMap, TexelLookupMatchesTexelIndex) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (uint32_t res : {1u, 2u, 3u, 8u, 13u, 64u}) {
        const fountain::surface::WetMap wm(7, res, 1.0, 0.5);
        const fountain::surface::TexelLookup lookup = wm.lookup();
        std::vector<double> values = {nan, -1e9, -3.5, -1e-300, -0.0, 1.0 + 1e-15, 2.0, 1e6};
        const int n = 8 * int(res);
        for (int i = -1; i <= n + 1; ++i) values.push_back(double(i) / n);
        for (uint32_t t : {0u, 3u, 6u})
            for (double u : values)
                for (double v : values) {
                    uint32_t column = 99, row = 99, c2 = 98, r2 = 98;
                    const uint32_t k = fountain::surface::texel_index(res, t, u, v, column, row);
                    ASSERT_EQ(lookup(t, u, v, c2, r2), k) << res << " " << u << " " << v;
                    ASSERT_EQ(lookup(t, u, v), k);
                    ASSERT_EQ(c2, column);
                    ASSERT_EQ(r2, row);
                }
    }
}

// friction_of_trail's integer min is min(|t|, 1) as |t| < 1 ? |t| : 1, on
// every class of float: zeros, subnormals, 1 and its neighbours, large,
// infinite and NaN trails, marked (negative) or not.
TEST(WetMap, FrictionOfTrailMatchesTheFloatMin) {
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<float> values = {0.0f, 1e-45f, 1e-39f, 0.25f, 0.5f, std::nextafter(1.0f, 0.0f), 1.0f,
                                 std::nextafter(1.0f, 2.0f), 3.0f, 1e38f, inf, nan};
    for (int i = 0; i < 1000; ++i) values.push_back(float(i) / 700.0f);
    for (float v : values)
        for (float t : {v, -v}) {
            float w = std::fabs(t);
            w = w < 1.0f ? w : 1.0f;
            const double expected = 1.0 - (1.0 - 0.3) * double(w);
            const double got = fountain::surface::WetMap::friction_of_trail(t, 0.3);
            ASSERT_EQ(std::memcmp(&got, &expected, sizeof got), 0) << t;
        }
}

}  // namespace
