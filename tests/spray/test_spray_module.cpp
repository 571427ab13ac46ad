// The module's contract: descriptor, parameters, fates (drained, culled by
// bounds and age) with their counts, handover geometry passed through, and
// clear errors for bad input.
#include "harness.hpp"
#include "spray_module.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace fountain::spray;
using kit::Harness;
using Eigen::Vector3d;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

bool has_param(const ftn_module_desc& d, const std::string& path, uint32_t types) {
    for (uint32_t i = 0; i < d.param_count; ++i)
        if (d.params[i].path == path) return d.params[i].types == types;
    return false;
}

// n particles in a column above (x, y), falling.
void rain(Harness& h, size_t n, double x, double y, double z) {
    std::vector<Vector3d> p, v;
    for (size_t i = 0; i < n; ++i) {
        p.emplace_back(x + 0.001 * i, y, z + 0.01 * i);
        v.emplace_back(0, 0, -1);
    }
    ASSERT_EQ(h.emit(p, v, std::vector<double>(n, 0.001)), FTN_OK) << h.error;
}

}  // namespace

TEST(SprayModule, Descriptor) {
    const ftn_module_desc& d = *fountain::sdk::module_descriptor<SprayModule>();
    EXPECT_STREQ(d.id, "org.fountain.spray");
    EXPECT_STREQ(d.type, "spray");
    EXPECT_EQ(d.kind, uint32_t(FTN_MODULE_PARTICLES));
    EXPECT_EQ(d.flags, uint32_t(FTN_MODULE_WRITES_PREV));
    ASSERT_EQ(d.channel_count, 5u);  // the nozzles' drops: docs/nozzles.md
    const char* names[] = {"age", "diameter", "drag_scale", "breakup_age", "white_water"};
    for (uint32_t j = 0; j < 5; ++j) {
        EXPECT_STREQ(d.channels[j].name, names[j]);
        EXPECT_EQ(d.channels[j].scalar, uint32_t(FTN_F64));
    }
    EXPECT_EQ(d.channels[2].default_value, 1.0);
    EXPECT_EQ(d.port_count, 0u);
    EXPECT_TRUE(has_param(d, "colliders", FTN_TYPE_LIST));
    EXPECT_TRUE(has_param(d, "colliders[]", FTN_TYPE_STRING | FTN_TYPE_MAP));
    EXPECT_TRUE(has_param(d, "drag.linear", FTN_TYPE_NUMBER));
    EXPECT_TRUE(has_param(d, "drag.quadratic", FTN_TYPE_NUMBER));
    EXPECT_TRUE(has_param(d, "max_age", FTN_TYPE_NUMBER));
    EXPECT_TRUE(d.insert && d.step && d.create && d.destroy);
}

TEST(SprayModule, SinkDrainsAndCountsFates) {
    Harness h;
    auto basin = kit::plane_mesh("basin", 0.0, 2.0);
    basin.sink = true;
    h.host.add_geometry(basin);
    ASSERT_EQ(h.create(), FTN_OK) << h.error;
    rain(h, 50, 0.0, 0.0, 0.5);
    kit::FateCounts total;
    size_t reported = 0;
    for (int s = 0; s < 100; ++s) {
        ASSERT_EQ(h.step(), FTN_OK) << h.error;
        reported += h.particles.fate_count();
        const kit::FateCounts c = h.compact();
        total.drained += c.drained;
        total.culled += c.culled;
    }
    EXPECT_EQ(total.drained, 50u);
    EXPECT_EQ(total.culled, 0u);
    EXPECT_EQ(reported, 50u);
    EXPECT_EQ(h.particles.size(), 0u);
}

TEST(SprayModule, ColliderMapOverridesTheGeometryMaterial) {
    Harness h;
    h.host.add_geometry(kit::plane_mesh("floor", 0.0, 2.0));  // not a sink in its scene entry
    h.host.add_geometry(kit::plane_mesh("roof", 5.0, 2.0));
    h.host.set_list("colliders", 1);
    h.host.set_map("colliders[0]");
    h.host.set_string("colliders[0].name", "floor");
    h.host.set_bool("colliders[0].sink", true);
    ASSERT_EQ(h.create(), FTN_OK) << h.error;
    EXPECT_EQ(static_cast<SprayModule*>(h.instance)->colliders().size(), 1u);
    rain(h, 10, 0.0, 0.0, 0.3);
    kit::FateCounts total;
    ASSERT_EQ(h.run(50, &total), FTN_OK) << h.error;
    EXPECT_EQ(total.drained, 10u);
}

TEST(SprayModule, BoundsAndAgeCullAndCount) {
    Harness h;
    h.bounds_min = Vector3d(-1, -1, -1);
    h.bounds_max = Vector3d(1, 1, 1);
    h.host.set_number("max_age", 0.25);
    ASSERT_EQ(h.create(), FTN_OK) << h.error;
    // Two leave sideways within 0.1 s; one stays inside until its age runs out.
    ASSERT_EQ(h.emit({Vector3d(0.9, 0, 0), Vector3d(0, -0.95, 0), Vector3d(0, 0, 0)},
                     {Vector3d(5, 0, 0), Vector3d(0, -2, 0), Vector3d(0, 0, 0)}, {1, 1, 1}),
              FTN_OK);
    h.gravity.setZero();
    size_t bounds = 0, age = 0;
    for (int s = 0; s < 40; ++s) {
        ASSERT_EQ(h.step(), FTN_OK) << h.error;
        const StepTally& t = static_cast<SprayModule*>(h.instance)->last_tally();
        EXPECT_EQ(h.particles.fate_count(), t.fates());
        bounds += t.culled_bounds;
        age += t.culled_age;
        h.compact();
    }
    EXPECT_EQ(bounds, 2u);
    EXPECT_EQ(age, 1u);
    EXPECT_EQ(h.particles.size(), 0u);
}

TEST(SprayModule, HandoverGeometryIsPassedThrough) {
    Harness h;
    h.host.add_geometry(kit::plane_mesh("film", 0.0, 2.0));
    h.host.add_geometry(kit::plane_mesh("ground", -1.0, 2.0));
    h.handover = {"film"};
    ASSERT_EQ(h.create(), FTN_OK) << h.error;
    ASSERT_EQ(static_cast<SprayModule*>(h.instance)->colliders().size(), 1u);
    ASSERT_EQ(h.emit({Vector3d(0, 0, 0.05)}, {Vector3d(0, 0, -10)}, {0.001}), FTN_OK);
    ASSERT_EQ(h.step(), FTN_OK) << h.error;
    // The step's segment crosses the film, so the film's claim sees it.
    EXPECT_GT(h.particles.position_prev[2], 0.0);
    EXPECT_LT(h.particles.x(0).z(), 0.0);
}

TEST(SprayModule, UnknownColliderIsAnError) {
    Harness h;
    h.host.add_geometry(kit::plane_mesh("floor", 0.0, 2.0));
    h.host.set_list("colliders", 1);
    h.host.set_string("colliders[0]", "flor");
    EXPECT_NE(h.create(), FTN_OK);
    EXPECT_NE(h.error.find("colliders[0]"), std::string::npos) << h.error;
    EXPECT_NE(h.error.find("unknown geometry 'flor'"), std::string::npos) << h.error;
    EXPECT_NE(h.error.find("floor"), std::string::npos) << h.error;  // what exists
}

TEST(SprayModule, HandoverGeometryAsColliderIsAnError) {
    Harness h;
    h.host.add_geometry(kit::plane_mesh("film", 0.0, 2.0));
    h.handover = {"film"};
    h.host.set_list("colliders", 1);
    h.host.set_string("colliders[0]", "film");
    EXPECT_NE(h.create(), FTN_OK);
    EXPECT_NE(h.error.find("entry transition"), std::string::npos) << h.error;
}

TEST(SprayModule, DuplicateColliderIsAnError) {
    Harness h;
    h.host.add_geometry(kit::plane_mesh("floor", 0.0, 2.0));
    h.host.set_list("colliders", 2);
    h.host.set_string("colliders[0]", "floor");
    h.host.set_string("colliders[1]", "floor");
    EXPECT_NE(h.create(), FTN_OK);
    EXPECT_NE(h.error.find("second time"), std::string::npos) << h.error;
}

TEST(SprayModule, InsertRejectsNegativeMassAndNaN) {
    struct Case {
        Vector3d x, v;
        double m;
        const char* what;
    };
    for (const Case& c : {Case{Vector3d(0, 0, 0), Vector3d(0, 0, 0), -0.5, "negative mass"},
                          Case{Vector3d(kNaN, 0, 0), Vector3d(0, 0, 0), 1.0, "non-finite position"},
                          Case{Vector3d(0, 0, 0), Vector3d(0, INFINITY, 0), 1.0, "non-finite velocity"},
                          Case{Vector3d(0, 0, 0), Vector3d(0, 0, 0), kNaN, "non-finite mass"}}) {
        Harness h;
        ASSERT_EQ(h.create(), FTN_OK) << h.error;
        ASSERT_EQ(h.emit({Vector3d(1, 1, 1)}, {Vector3d(0, 0, 0)}, {1.0}), FTN_OK);
        EXPECT_NE(h.emit({c.x}, {c.v}, {c.m}), FTN_OK);
        EXPECT_NE(h.error.find(c.what), std::string::npos) << h.error;
        EXPECT_NE(h.error.find("particle id 2"), std::string::npos) << h.error;
        EXPECT_NE(h.error.find("emitter 'test'"), std::string::npos) << h.error;
    }
}

TEST(SprayModule, NaNInTheStateIsReportedWithTheParticleId) {
    Harness h;
    ASSERT_EQ(h.create(), FTN_OK) << h.error;
    std::vector<Vector3d> x(10000, Vector3d(0, 0, 1)), v(10000, Vector3d(0, 0, 0));
    ASSERT_EQ(h.emit(x, v, std::vector<double>(10000, 1.0)), FTN_OK);
    h.particles.velocity[3 * 7777 + 1] = kNaN;  // corrupted behind the module's back
    h.particles.position[3 * 9000] = INFINITY;
    EXPECT_NE(h.step(), FTN_OK);
    EXPECT_NE(h.error.find("particle id 7778"), std::string::npos) << h.error;  // the first one, ids from 1
    EXPECT_NE(h.error.find("non-finite"), std::string::npos) << h.error;
    EXPECT_TRUE(std::isnan(h.particles.velocity[3 * 7777 + 1]));  // left as it was
}

TEST(SprayModule, BadGeometryMaterialIsAnError) {
    Harness h;
    auto floor = kit::plane_mesh("floor", 0.0, 2.0);
    floor.restitution = 1.5;
    h.host.add_geometry(floor);
    EXPECT_NE(h.create(), FTN_OK);
    EXPECT_NE(h.error.find("'floor' has restitution"), std::string::npos) << h.error;
}
