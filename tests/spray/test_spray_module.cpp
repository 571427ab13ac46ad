// The module's contract: descriptor, parameters, fates (drained, culled by
// bounds and age) with their counts, handover geometry passed through, and
// clear errors for bad input.
#include "spray_setup.hpp"
#include "spray_module.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace fountain::spray;
using Eigen::Vector3d;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

bool has_param(const ftn_module_desc& d, const std::string& path, uint32_t types) {
    for (uint32_t i = 0; i < d.param_count; ++i)
        if (d.params[i].path == path) return d.params[i].types == types;
    return false;
}

// n particles in a column above (x, y), falling.
void rain(ModuleHost& h, size_t n, double x, double y, double z) {
    std::vector<Vector3d> p, v;
    for (size_t i = 0; i < n; ++i) {
        p.emplace_back(x + 0.001 * i, y, z + 0.01 * i);
        v.emplace_back(0, 0, -1);
    }
    ASSERT_NO_THROW(h.emit(p, v, std::vector<double>(n, 0.001)));
}

}  // namespace

TEST(SprayModule, Descriptor) {
    const ftn_module_desc& d = *fountain::sdk::module_descriptor<SprayModule>();
    EXPECT_STREQ(d.id, "org.fountain.spray");
    EXPECT_STREQ(d.type, "spray");
    EXPECT_EQ(d.kind, uint32_t(FTN_MODULE_PARTICLES));
    EXPECT_EQ(d.flags, uint32_t(FTN_MODULE_WRITES_PREV));
    ASSERT_EQ(d.channel_count, 6u);  // the nozzles' drops (docs/nozzles.md), and the spray's contact
    const char* names[] = {"age", "diameter", "drag_scale", "breakup_age", "white_water"};
    for (uint32_t j = 0; j < 5; ++j) {
        EXPECT_STREQ(d.channels[j].name, names[j]);
        EXPECT_EQ(d.channels[j].scalar, uint32_t(FTN_F64));
    }
    EXPECT_EQ(d.channels[2].default_value, 1.0);
    EXPECT_STREQ(d.channels[5].name, "contact");
    EXPECT_EQ(d.channels[5].scalar, uint32_t(FTN_U32));
    EXPECT_EQ(uint32_t(d.channels[5].default_value), kNoContact);
    EXPECT_EQ(d.port_count, 0u);
    EXPECT_TRUE(has_param(d, "colliders", FTN_TYPE_LIST));
    EXPECT_TRUE(has_param(d, "colliders[]", FTN_TYPE_STRING | FTN_TYPE_MAP));
    EXPECT_TRUE(has_param(d, "drag.linear", FTN_TYPE_NUMBER));
    EXPECT_TRUE(has_param(d, "drag.quadratic", FTN_TYPE_NUMBER));
    EXPECT_TRUE(has_param(d, "max_age", FTN_TYPE_NUMBER));
    EXPECT_TRUE(d.insert && d.step && d.create && d.destroy);
}

TEST(SprayModule, SinkDrainsAndCountsFates) {
    SpraySetup s;
    auto basin = fountain::testing::plane_mesh("basin", 0.0, 2.0);
    basin.sink = true;
    s.add_geometry(basin);
    ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
    rain(h, 50, 0.0, 0.0, 0.5);
    Fates total;
    size_t reported = 0;
    for (int s = 0; s < 100; ++s) {
        ASSERT_NO_THROW(h.step());
        reported += h.last_fates().reported;
        const Fates c = h.last_fates();
        total.drained += c.drained;
        total.culled += c.culled;
    }
    EXPECT_EQ(total.drained, 50u);
    EXPECT_EQ(total.culled, 0u);
    EXPECT_EQ(reported, 50u);
    EXPECT_EQ(h.count(), 0u);
}

TEST(SprayModule, ColliderMapOverridesTheGeometryMaterial) {
    SpraySetup s;
    s.add_geometry(fountain::testing::plane_mesh("floor", 0.0, 2.0));  // not a sink in its scene entry
    s.add_geometry(fountain::testing::plane_mesh("roof", 5.0, 2.0));
    s.config.map("colliders[0]");
    s.config.set("colliders[0].name", "floor");
    s.config.set("colliders[0].sink", true);
    ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
    EXPECT_EQ(spray_of(h).colliders().size(), 1u);
    rain(h, 10, 0.0, 0.0, 0.3);
    ASSERT_NO_THROW(h.run(50));
    const Fates total = h.total_fates();
    EXPECT_EQ(total.drained, 10u);
}

TEST(SprayModule, BoundsAndAgeCullAndCount) {
    SpraySetup s;
    s.scene.bounds_min = Vector3d(-1, -1, -1);
    s.scene.bounds_max = Vector3d(1, 1, 1);
    s.config.set("max_age", 0.25);
    s.scene.gravity.setZero();  // so that only the bounds and the age remove them
    ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
    // Two leave sideways within 0.1 s; one stays inside until its age runs out.
    ASSERT_NO_THROW(h.emit({Vector3d(0.9, 0, 0), Vector3d(0, -0.95, 0), Vector3d(0, 0, 0)},
                           {Vector3d(5, 0, 0), Vector3d(0, -2, 0), Vector3d(0, 0, 0)}, {1, 1, 1}));
    size_t bounds = 0, age = 0;
    for (int k = 0; k < 40; ++k) {
        ASSERT_NO_THROW(h.step());
        const StepTally& t = spray_of(h).last_tally();
        EXPECT_EQ(h.last_fates().reported, t.fates());
        bounds += t.culled_bounds;
        age += t.culled_age;
    }
    EXPECT_EQ(bounds, 2u);
    EXPECT_EQ(age, 1u);
    EXPECT_EQ(h.count(), 0u);
}

TEST(SprayModule, HandoverGeometryIsPassedThrough) {
    SpraySetup s;
    s.add_geometry(fountain::testing::plane_mesh("film", 0.0, 2.0));
    s.add_geometry(fountain::testing::plane_mesh("ground", -1.0, 2.0));
    s.scene.handover = {"film"};
    ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
    ASSERT_EQ(spray_of(h).colliders().size(), 1u);
    ASSERT_NO_THROW(h.emit({Vector3d(0, 0, 0.05)}, {Vector3d(0, 0, -10)}, {0.001}));
    ASSERT_NO_THROW(h.step());
    // The step's segment crosses the film, so the film's claim sees it.
    EXPECT_GT(h.position_prev(0).z(), 0.0);
    EXPECT_LT(h.position(0).z(), 0.0);
}

TEST(SprayModule, UnknownColliderIsAnError) {
    SpraySetup s;
    s.add_geometry(fountain::testing::plane_mesh("floor", 0.0, 2.0));
    s.config.set("colliders[0]", "flor");
    const std::string error = s.error();
    EXPECT_NE(error, "");
    EXPECT_NE(error.find("colliders[0]"), std::string::npos) << error;
    EXPECT_NE(error.find("unknown geometry 'flor'"), std::string::npos) << error;
    EXPECT_NE(error.find("floor"), std::string::npos) << error;  // what exists
}

TEST(SprayModule, HandoverGeometryAsColliderIsAnError) {
    SpraySetup s;
    s.add_geometry(fountain::testing::plane_mesh("film", 0.0, 2.0));
    s.scene.handover = {"film"};
    s.config.set("colliders[0]", "film");
    const std::string error = s.error();
    EXPECT_NE(error, "");
    EXPECT_NE(error.find("entry transition"), std::string::npos) << error;
}

TEST(SprayModule, DuplicateColliderIsAnError) {
    SpraySetup s;
    s.add_geometry(fountain::testing::plane_mesh("floor", 0.0, 2.0));
    s.config.set("colliders[0]", "floor");
    s.config.set("colliders[1]", "floor");
    const std::string error = s.error();
    EXPECT_NE(error, "");
    EXPECT_NE(error.find("second time"), std::string::npos) << error;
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
        SpraySetup s;
        ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
        ASSERT_NO_THROW(h.emit({Vector3d(1, 1, 1)}, {Vector3d(0, 0, 0)}, {1.0}));
        // Handed to the module's insert() as written: the host's emit()
        // would refuse these values before the module saw them.
        fountain::ParticleStore& p = h.particles();
        const size_t i = p.append(1);
        p.id()[i] = 2;
        for (int k = 0; k < 3; ++k) p.position()[3 * i + k] = c.x[k], p.velocity()[3 * i + k] = c.v[k];
        p.mass()[i] = c.m;
        std::string error;
        EXPECT_NE(h.insert_unchecked(i, 1, &error), FTN_OK);
        EXPECT_NE(error.find(c.what), std::string::npos) << error;
        EXPECT_NE(error.find("particle id 2"), std::string::npos) << error;
        EXPECT_NE(error.find("emitter 'test'"), std::string::npos) << error;
    }
}

TEST(SprayModule, NaNInTheStateIsReportedWithTheParticleId) {
    SpraySetup s;
    ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
    std::vector<Vector3d> x(10000, Vector3d(0, 0, 1)), v(10000, Vector3d(0, 0, 0));
    ASSERT_NO_THROW(h.emit(x, v, std::vector<double>(10000, 1.0)));
    h.particles().velocity()[3 * 7777 + 1] = kNaN;  // corrupted behind the module's back
    h.particles().position()[3 * 9000] = INFINITY;
    // Stepped through the descriptor: the host's step would refuse the
    // written values before the module saw them.
    std::string error;
    EXPECT_NE(h.step_unchecked(&error), FTN_OK);
    EXPECT_NE(error.find("particle id 7778"), std::string::npos) << error;  // the first one, ids from 1
    EXPECT_NE(error.find("non-finite"), std::string::npos) << error;
    EXPECT_TRUE(std::isnan(h.particles().velocity()[3 * 7777 + 1]));  // left as it was
    EXPECT_EQ(h.channel<double>("age")[7777], 0.0);                     // its age too
    EXPECT_EQ(h.channel<double>("age")[9000], 0.0);
    EXPECT_EQ(h.channel<double>("age")[0], s.scene.dt);                 // the others' advance
}

TEST(SprayModule, AgesAdvanceAlikeOnEveryPathAndCullAtOneStep) {
    // Drops raining onto a bumpy ground (landing, bouncing, resting,
    // sliding: the vectorised flight's pass and the full path) and drops in
    // free flight above it, all emitted at once: every step gives them all
    // the same age, and the age limit culls them all in the same step.
    const fountain::testing::BumpyGround g(20, 2.0, 0.0, 0.1, 3);
    SpraySetup s = ground_scene(g, 0.3, 0.3);
    s.config.set("max_age", 0.5);
    ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
    std::vector<Vector3d> x, v;
    rain(g, 3000, 8, x, v);
    for (size_t i = 0; i < 1000; ++i) {
        x.emplace_back(0.1 * double(i % 20), 0.1 * double(i / 20), 50.0);
        v.emplace_back(0, 0, 0);
    }
    ASSERT_NO_THROW(h.emit(x, v, std::vector<double>(x.size(), 1e-4)));
    int culled_at = -1;
    for (int k = 0; k < 60 && h.count() > 0; ++k) {
        const std::vector<double> before(h.channel<double>("age"), h.channel<double>("age") + h.count());
        for (double a : before) ASSERT_EQ(a, before[0]) << "step " << k;
        ASSERT_NO_THROW(h.step());
        const StepTally& t = spray_of(h).last_tally();
        EXPECT_EQ(t.culled_bounds, 0u);
        if (t.culled_age > 0) {
            EXPECT_EQ(t.culled_age, x.size());
            culled_at = k;
        }
    }
    int expected = 0;  // the first step whose sum of dt exceeds 0.5 s
    for (double age = s.scene.dt; !(age > 0.5); age += s.scene.dt) ++expected;
    EXPECT_EQ(culled_at, expected);
    EXPECT_EQ(h.count(), 0u);
}

TEST(SprayModule, BadGeometryMaterialIsAnError) {
    SpraySetup s;
    auto floor = fountain::testing::plane_mesh("floor", 0.0, 2.0);
    floor.restitution = 1.5;
    s.add_geometry(floor);
    const std::string error = s.error();
    EXPECT_NE(error, "");
    EXPECT_NE(error.find("'floor' has restitution"), std::string::npos) << error;
}
