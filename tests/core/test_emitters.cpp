// Emitters: mass flow, shapes, speeds and timing.
#include "sim/emitter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

using namespace fountain;

namespace {

EmitterDesc base(const std::string& shape) {
    EmitterDesc d;
    d.name = "e";
    d.module = "m";
    d.shape = shape;
    d.rate = 0.5;
    d.particle_mass = 0.001;
    d.velocity = {0, 0, 2};
    d.stop = INFINITY;
    return d;
}

TEST(Emitter, RateGivesMassWithinOneParticle) {
    Emitter e(base("point"), 0);
    EmittedBatch b;
    double total = 0;
    for (int i = 0; i < 1000; ++i) {
        e.emit(i * 0.003, 0.003, 1, 1 + i * 10, b);
        for (double m : b.mass) total += m;
    }
    EXPECT_NEAR(total, 0.5 * 3.0, 0.001 + 1e-12);
}

// Recirculation: only what the pool gives is emitted (the remainder as one
// smaller particle), the shortfall stays owed and is drawn once there is water.
TEST(Emitter, DrawnWaterIsWhatThePoolGaveAndTheRestStaysOwed) {
    Emitter e(base("point"), 0);
    EmittedBatch b;
    double pool = 0.0125, asked = 0, emitted = 0;
    auto draw = [&](double kg) {
        asked += kg;
        const double got = std::min(kg, pool);
        pool -= got;
        return got;
    };
    e.emit(0, 0.1, 1, 1, b, draw);  // owes 0.05 kg, the pool holds 0.0125
    ASSERT_EQ(b.size(), 13u);       // 12 whole particles and the half one
    for (size_t i = 0; i < 12; ++i) EXPECT_EQ(b.mass[i], 0.001);
    EXPECT_NEAR(b.mass[12], 0.0005, 1e-15);
    for (double m : b.mass) emitted += m;
    EXPECT_NEAR(emitted, 0.0125, 1e-15);
    EXPECT_NEAR(e.due(), 0.05 - 0.0125, 1e-12);
    e.emit(0.1, 0.1, 1, 100, b, draw);  // a dry pool: nothing
    EXPECT_EQ(b.size(), 0u);
    EXPECT_NEAR(e.due(), 0.1 - 0.0125, 1e-12);
    pool = 1.0;  // refilled: the debt and this step's share come out
    e.emit(0.2, 0.1, 1, 200, b, draw);
    EXPECT_EQ(b.size(), 137u);
    EXPECT_LT(e.due(), 0.001);
}

TEST(Emitter, RespectsStartAndStop) {
    EmitterDesc d = base("point");
    d.start = 1.0;
    d.stop = 2.0;
    Emitter e(d, 0);
    EmittedBatch b;
    double total = 0;
    for (int i = 0; i < 300; ++i) {
        e.emit(i * 0.01, 0.01, 1, 1, b);
        for (double m : b.mass) total += m;
    }
    EXPECT_NEAR(total, 0.5, 0.001 + 1e-12);
}

TEST(Emitter, ShapesPlaceParticlesOnThem) {
    EmittedBatch b;
    EmitterDesc disk = base("disk");
    disk.center = {1, 2, 3};
    disk.normal = {0, 1, 0};
    disk.radius = 0.25;
    Emitter(disk, 0).emit(0, 1, 3, 1, b);
    ASSERT_EQ(b.size(), 500u);
    for (size_t i = 0; i < b.size(); ++i) {
        Eigen::Vector3d p(&b.position[3 * i]);
        EXPECT_NEAR(p.y(), 2, 1e-12);
        EXPECT_LE((p - disk.center).norm(), 0.25 + 1e-12);
    }
    EmitterDesc seg = base("segment");
    seg.a = {0, 0, 0};
    seg.b = {2, 0, 0};
    Emitter(seg, 1).emit(0, 1, 3, 1, b);
    double mean = 0;
    for (size_t i = 0; i < b.size(); ++i) {
        EXPECT_GE(b.position[3 * i], 0);
        EXPECT_LE(b.position[3 * i], 2);
        EXPECT_EQ(b.position[3 * i + 1], 0);
        mean += b.position[3 * i] / b.size();
    }
    EXPECT_NEAR(mean, 1.0, 0.1);
    EmitterDesc tri = base("triangle");
    tri.a = {0, 0, 0};
    tri.b = {1, 0, 0};
    tri.c = {0, 1, 0};
    Emitter(tri, 2).emit(0, 1, 3, 1, b);
    for (size_t i = 0; i < b.size(); ++i) {
        EXPECT_GE(b.position[3 * i], 0);
        EXPECT_GE(b.position[3 * i + 1], 0);
        EXPECT_LE(b.position[3 * i] + b.position[3 * i + 1], 1 + 1e-12);
    }
}

TEST(Emitter, OutletAreaSetsSpeedFromFlow) {
    EmitterDesc d = base("point");
    d.outlet_area = 0.002;
    d.rate = 0.4;
    d.velocity = {3, 0, 0};  // direction only
    Emitter e(d, 0);
    EXPECT_DOUBLE_EQ(e.speed(), 0.4 / (1000 * 0.002));
    EmittedBatch b;
    e.emit(0, 0.01, 1, 1, b);
    ASSERT_GT(b.size(), 0u);
    EXPECT_DOUBLE_EQ(b.velocity[0], 0.2);
}

TEST(Emitter, SpeedSpreadStaysInBandAndIsDeterministic) {
    EmitterDesc d = base("point");
    d.speed_spread = 0.2;
    EmittedBatch a, b;
    Emitter(d, 0).emit(0, 1, 42, 100, a);
    Emitter(d, 0).emit(0, 1, 42, 100, b);
    EXPECT_EQ(a.velocity, b.velocity);
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_GE(a.velocity[3 * i + 2], 2 * 0.8 - 1e-12);
        EXPECT_LE(a.velocity[3 * i + 2], 2 * 1.2 + 1e-12);
    }
}

}  // namespace
