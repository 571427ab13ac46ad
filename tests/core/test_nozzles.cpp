// Nozzles and pump programs at the emitter: delivered mass against the
// flow (and a curve's exact integral), exit speeds from the outlet area or
// the head, and each type's geometry (fan opening, ring symmetry, bell
// exit angle and radius, drop sizes).
#include "scene/emitter_desc.hpp"
#include "sim/curve.hpp"
#include "sim/emitter.hpp"

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace fountain;

namespace {

constexpr double kDt = 1.0 / 240, kG = 9.81;

EmitterDesc parse_one(const std::string& body) {
    YAML::Node root = YAML::Load(std::string("simulation: {dt: 0.004166666666666667") +
                                 ", gravity: [0, 0, -9.81]}\nemitters:\n  e: " + body + "\n");
    return parse_emitters("test.yaml", root).at(0);
}

struct Emitted {
    double mass = 0;
    size_t count = 0;
    std::vector<Eigen::Vector3d> x, v;
    std::vector<uint64_t> id;
    std::vector<double> diameter, drag_scale, breakup_age, white_water;
};

Emitted emit_for(const EmitterDesc& d, double seconds, uint64_t seed = 7) {
    Emitter e(d, 0);
    EmittedBatch b;
    Emitted r;
    uint64_t next = 1;
    const int steps = int(std::lround(seconds / kDt));
    for (int s = 0; s < steps; ++s) {
        e.emit(s * kDt, kDt, seed, next, b);
        for (size_t i = 0; i < b.size(); ++i) {
            r.mass += b.mass[i];
            r.x.emplace_back(&b.position[3 * i]);
            r.v.emplace_back(&b.velocity[3 * i]);
            r.id.push_back(next + i);
            if (!b.diameter.empty()) {
                r.diameter.push_back(b.diameter[i]);
                r.drag_scale.push_back(b.drag_scale[i]);
                r.breakup_age.push_back(b.breakup_age[i]);
                r.white_water.push_back(b.white_water[i]);
            }
        }
        next += b.size();
        r.count += b.size();
    }
    return r;
}

// Where a drag-free flight from (x, v) comes down to height z.
Eigen::Vector3d landing(const Eigen::Vector3d& x, const Eigen::Vector3d& v, double z) {
    const double t = (v.z() + std::sqrt(v.z() * v.z() + 2 * kG * (x.z() - z))) / kG;
    return x + v * t + Eigen::Vector3d(0, 0, -0.5 * kG * t * t);
}

TEST(Curve, IntegralsAreExactForEveryInterpolation) {
    for (auto ip : {Curve::Interpolation::Step, Curve::Interpolation::Linear, Curve::Interpolation::Smooth}) {
        Curve c({0.5, 1.5, 4.0}, {0.2, 1.0, 0.0}, ip);
        // Midpoint rule on a grid whose cells end at the keys (the curve is
        // smooth inside each cell; cells of 1e-5 s).
        const double a = 0.2, b = 4.7;
        double sum = 0;
        const int n = 450000;
        for (int i = 0; i < n; ++i) sum += c.at(a + (i + 0.5) * (b - a) / n) * (b - a) / n;
        EXPECT_NEAR(c.integral(a, b), sum, 1e-8) << int(ip);
        EXPECT_NEAR(c.integral(a, 1.0) + c.integral(1.0, b), c.integral(a, b), 1e-14);
    }
    Curve step({0, 1}, {2, 5}, Curve::Interpolation::Step);
    EXPECT_EQ(step.at(0.99), 2);
    EXPECT_EQ(step.at(1.0), 5);
    Curve smooth({0, 1}, {0, 1}, Curve::Interpolation::Smooth);
    EXPECT_DOUBLE_EQ(smooth.at(0.5), 0.5);
    EXPECT_NEAR(smooth.at(0.25), 0.15625, 1e-15);
}

TEST(Nozzle, EveryTypeDeliversItsFlowWithinOneParticle) {
    const char* nozzles[] = {
        "{type: jet, diameter: 0.008}",
        "{type: foam, diameter: 0.02}",
        "{type: fan, diameter: 0.006, angle: 90}",
        "{type: ring, diameter: 0.004, count: 6, radius: 0.3, tilt: 10}",
        "{type: bell, radius: 0.1, gap: 0.003, exit_angle: 20}",
        "{type: mist, diameter: 0.002}",
        "{type: weir, length: 0.8, direction: [1, 0, 0]}",
    };
    for (const char* nz : nozzles) {
        EmitterDesc d = parse_one(std::string("{module: s, position: [0, 0, 1], rate: 0.37, particle_mass: 3e-4, "
                                              "nozzle: ") +
                                  nz + "}");
        Emitted r = emit_for(d, 10.0);
        EXPECT_NEAR(r.mass, 0.37 * 10, 3e-4 + 1e-9) << nz;
        for (const Eigen::Vector3d& v : r.v) ASSERT_TRUE(v.allFinite()) << nz;
    }
    // Flow in L/min: 30 L/min of water is 0.5 kg/s.
    Emitted r = emit_for(parse_one("{module: s, position: [0, 0, 0], flow: 30, particle_mass: 1e-3, "
                               "nozzle: {type: jet, diameter: 0.01}}"),
                     10.0);
    EXPECT_NEAR(r.mass, 5.0, 1e-3 + 1e-9);
}

TEST(Nozzle, KeyframedRateDeliversTheCurvesIntegral) {
    for (const char* ip : {"step", "linear", "smooth"}) {
        EmitterDesc d = parse_one(std::string("{module: s, position: [0, 0, 0], particle_mass: 2e-4, rate: {keys: "
                                              "[[0, 0], [1, 0.4], [2.5, 0.1], [3, 0.6], [7, 0]], interpolation: ") +
                                  ip + "}, nozzle: {type: jet, diameter: 0.01}}");
        Emitted r = emit_for(d, 10.0);
        EXPECT_NEAR(r.mass, d.rate.integral(0, 10), 2e-4 + 1e-9) << ip;
        EXPECT_GT(d.rate.integral(0, 10), 1.0);
    }
}

TEST(Nozzle, ExitSpeedFollowsAreaOrHead) {
    // v = Q / (rho A): 0.2 kg/s through 8 mm is 3.979 m/s.
    Emitted jet = emit_for(parse_one("{module: s, position: [0, 0, 0], rate: 0.2, particle_mass: 1e-4, "
                                 "nozzle: {type: jet, diameter: 0.008}}"),
                       0.1);
    const double v = 0.2 / (1000 * M_PI * 0.008 * 0.008 / 4);
    for (const Eigen::Vector3d& u : jet.v) EXPECT_NEAR(u.norm(), v, 1e-12);
    // v = cv sqrt(2 g H), whatever the flow.
    Emitted head = emit_for(parse_one("{module: s, position: [0, 0, 0], rate: 0.2, particle_mass: 1e-4, "
                                  "nozzle: {type: jet, head: 2.0, cv: 0.95, direction: [0, 1, 1]}}"),
                        0.1);
    for (const Eigen::Vector3d& u : head.v) {
        EXPECT_NEAR(u.norm(), 0.95 * std::sqrt(2 * kG * 2.0), 1e-12);
        EXPECT_NEAR(u.normalized().dot(Eigen::Vector3d(0, 1, 1).normalized()), 1.0, 1e-12);
    }
    // A pump program on the head: the speed follows it.
    EmitterDesc d = parse_one("{module: s, position: [0, 0, 0], rate: 0.2, particle_mass: 1e-4, "
                              "nozzle: {type: jet, head: {keys: [[0, 1], [1, 4]]}}}");
    Emitter e(d, 0);
    EXPECT_NEAR(e.speed(0.2, 0.5), 0.97 * std::sqrt(2 * kG * 2.5), 1e-12);
    // A weir without a thickness leaves at the critical speed (g q)^(1/3).
    EmitterDesc w = parse_one("{module: s, position: [0, 0, 0], rate: 2.0, particle_mass: 1e-3, "
                              "nozzle: {type: weir, length: 0.5, direction: [1, 0, 0]}}");
    EXPECT_NEAR(Emitter(w, 0).speed(2.0, 0), std::cbrt(kG * 2.0 / 1000 / 0.5), 1e-12);
}

TEST(Nozzle, FanKeepsDropsInItsPlaneAndOpening) {
    Emitted r = emit_for(parse_one("{module: s, position: [0, 0, 0], rate: 0.5, particle_mass: 1e-4, "
                               "nozzle: {type: fan, diameter: 0.005, angle: 60, direction: [1, 0, 0], "
                               "sheet_normal: [0, 0, 1]}}"),
                     1.0);
    ASSERT_GT(r.count, 4000u);
    size_t inside = 0, left = 0;
    for (const Eigen::Vector3d& v : r.v) {
        EXPECT_NEAR(v.z(), 0, 1e-9);  // in the sheet's plane
        const double a = std::atan2(v.y(), v.x()) * 180 / M_PI;
        if (std::abs(a) <= 30 + 1e-9) ++inside;
        if (a < 0) ++left;
    }
    EXPECT_GE(inside, size_t(0.95 * r.count));
    EXPECT_NEAR(double(left) / r.count, 0.5, 0.03);  // spread over the whole opening
}

TEST(Nozzle, RingLandingPointsAreNFoldSymmetric) {
    const int n = 5;
    for (double tilt : {15.0, -12.0}) {  // outwards, and inwards (a crown: the jets cross the middle)
        Emitted r = emit_for(parse_one("{module: s, position: [0, 0, 0.5], rate: 0.3, particle_mass: 1e-4, "
                                       "nozzle: {type: ring, count: 5, radius: 0.4, diameter: 0.004, tilt: " +
                                       std::to_string(tilt) + "}}"),
                             2.0);
        std::vector<Eigen::Vector3d> land(n, Eigen::Vector3d::Zero()), start(n, Eigen::Vector3d::Zero());
        std::vector<int> count(n, 0);
        for (size_t i = 0; i < r.count; ++i) {
            const int k = int(r.id[i] % n);
            land[k] += landing(r.x[i], r.v[i], 0.0);
            start[k] += r.x[i];
            ++count[k];
        }
        // Each jet: v = Q / (N rho A), landing R + v sin(tilt) T along its radius.
        const double v = 0.3 / n / (1000 * M_PI * 0.004 * 0.004 / 4), a = tilt * M_PI / 180;
        const double vz = v * std::cos(a), flight = (vz + std::sqrt(vz * vz + 2 * kG * 0.5)) / kG;
        for (int k = 0; k < n; ++k) {
            EXPECT_LE(std::abs(count[k] - count[0]), 1);
            land[k] /= count[k];
            start[k] /= count[k];
            // Rotated back by 2 pi k / n, every jet lands where jet 0 does.
            Eigen::Vector3d back = Eigen::AngleAxisd(-2 * M_PI * k / n, Eigen::Vector3d::UnitZ()) * land[k];
            EXPECT_NEAR((back - land[0]).norm(), 0, 2e-3) << "tilt " << tilt << " jet " << k;
            const Eigen::Vector2d radial = Eigen::Vector2d(start[k].x(), start[k].y()).normalized();
            EXPECT_NEAR(start[k].head<2>().norm(), 0.4, 2e-3);
            EXPECT_NEAR(radial.dot(land[k].head<2>()), 0.4 + v * std::sin(a) * flight, 2e-3) << "tilt " << tilt;
        }
    }
}

TEST(Nozzle, BellLeavesTheGapAtItsRadiusAndExitAngle) {
    Emitted r = emit_for(parse_one("{module: s, position: [1, 2, 0.3], rate: 0.5, particle_mass: 1e-4, "
                               "nozzle: {type: bell, radius: 0.12, gap: 0.004, exit_angle: 25}}"),
                     1.0);
    ASSERT_GT(r.count, 4000u);
    const double v = 0.5 / (1000 * 2 * M_PI * 0.12 * 0.004);
    for (size_t i = 0; i < r.count; ++i) {
        const Eigen::Vector3d rel = r.x[i] - Eigen::Vector3d(1, 2, 0.3);
        const double radius = std::hypot(rel.x(), rel.y());
        EXPECT_NEAR(radius, 0.12, 0.002 + 1e-12);
        const Eigen::Vector3d& u = r.v[i];
        EXPECT_NEAR(std::atan2(u.z(), std::hypot(u.x(), u.y())) * 180 / M_PI, 25, 1e-9);
        EXPECT_NEAR(u.norm(), v, 1e-12);
        // Outwards: the horizontal velocity points along the radius.
        EXPECT_NEAR(Eigen::Vector2d(u.x(), u.y()).normalized().dot(Eigen::Vector2d(rel.x(), rel.y()).normalized()),
                    1.0, 1e-9);
    }
}

TEST(Nozzle, DropsFollowTheirDistributionAndFoamIsWhiteWater) {
    Emitted jet = emit_for(parse_one("{module: s, position: [0, 0, 0], rate: 0.4, particle_mass: 1e-4, "
                                 "nozzle: {type: jet, diameter: 0.008, drop_diameter: 0.003, breakup_length: 0.6}}"),
                       1.0);
    double mean = 0;
    for (double d : jet.diameter) mean += d / jet.diameter.size();
    EXPECT_NEAR(mean, 0.003, 0.003 * 0.03);  // Rosin-Rammler around the mean (clamped tails change little)
    const double v = 0.4 / (1000 * M_PI * 0.008 * 0.008 / 4);
    for (size_t i = 0; i < jet.count; ++i) {
        EXPECT_NEAR(jet.breakup_age[i], 0.6 / v, 1e-12);
        EXPECT_NEAR(jet.drag_scale[i] * jet.diameter[i], 0.003, 1e-12);  // drag per mass as 1 / d
        EXPECT_EQ(jet.white_water[i], 0.0);
    }
    Emitted foam = emit_for(parse_one("{module: s, position: [0, 0, 0], rate: 0.4, particle_mass: 1e-4, "
                                  "nozzle: {type: foam, diameter: 0.03, spread_deg: 8}}"),
                        0.5);
    for (size_t i = 0; i < foam.count; ++i) {
        EXPECT_EQ(foam.white_water[i], 1.0);
        EXPECT_LE(std::acos(std::min(1.0, foam.v[i].normalized().z())) * 180 / M_PI, 8 + 1e-9);
    }
}

TEST(Nozzle, TiltTurnsTheJetAndIsTheSameForAnySplit) {
    Emitted r = emit_for(parse_one("{module: s, position: [0, 0, 0], rate: 0.2, particle_mass: 1e-4, "
                               "nozzle: {type: jet, diameter: 0.008, tilt: 30}}"),
                     0.1);
    for (const Eigen::Vector3d& v : r.v)  // vertical jet, default axis y: leans towards +x
        EXPECT_NEAR(std::atan2(v.x(), v.z()) * 180 / M_PI, 30, 1e-9);
    Emitted a = emit_for(parse_one("{module: s, position: [0, 0, 0], rate: 0.2, particle_mass: 1e-4, "
                               "nozzle: {type: mist, diameter: 0.001}}"),
                     0.5, 3);
    Emitted b = emit_for(parse_one("{module: s, position: [0, 0, 0], rate: 0.2, particle_mass: 1e-4, "
                               "nozzle: {type: mist, diameter: 0.001}}"),
                     0.5, 3);
    ASSERT_EQ(a.count, b.count);
    for (size_t i = 0; i < a.count; ++i) EXPECT_EQ(a.v[i], b.v[i]);
}

// The bad nozzle, curve, wind and emitter-rate scenes, run (not only
// checked) by the CLI: exit code 2, the file:line:col of the corpus's
// expectation, and no output folder.
TEST(Nozzle, BadScenesExitWithCode2AndWriteNothing) {
    namespace fs = std::filesystem;
    const fs::path out = fs::temp_directory_path() / ("fountain_nozzle_cli_" + std::to_string(getpid()));
    int seen = 0;
    for (const auto& e : fs::directory_iterator(test::scene("bad"))) {
        const std::string name = e.path().filename().string();
        if (name.rfind("nozzle_", 0) != 0) continue;
        ++seen;
        std::ifstream in(e.path());
        std::string first;
        std::getline(in, first);  // "# expect: LINE:COL: message"
        const std::string where = first.substr(10, first.find(": ", 10) - 10);
        fs::remove_all(out);
        const fs::path log = out.string() + ".log";
        const std::string cmd = std::string(FOUNTAIN_ENGINE) + " --plugins " + test::plugin("test_ballistic") +
                                " --quiet --out " + out.string() + " " + e.path().string() + " > " + log.string() +
                                " 2>&1";
        const int status = std::system(cmd.c_str());
        std::stringstream text;
        text << std::ifstream(log).rdbuf();
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << name << ": " << text.str();
        EXPECT_NE(text.str().find(e.path().string() + ":" + where + ": error: "), std::string::npos)
            << name << ": " << text.str();
        EXPECT_FALSE(fs::exists(out)) << name;
        fs::remove(log);
    }
    EXPECT_GE(seen, 14);
}

}  // namespace
