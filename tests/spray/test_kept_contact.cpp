// Kept contact: a drop resting on a face keeps it as its support from step
// to step (spray_step.hpp, kSupported / kAsleep) instead of falling off it
// and being caught again. Checked against closed forms of Coulomb friction
// on an incline (at rest below the friction angle, sliding above it, thrown
// up it and stopping), against the crease of a V groove (held at rest, or
// sliding along it), against the model before (the same laws, so the same
// outcomes within the bounds documented in docs/spray.md), and for the
// same bits on one and two threads.
#include "spray_setup.hpp"

#include "geometry/primitives.hpp"

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>

using namespace fountain::spray;
using Eigen::Vector3d;

namespace {

constexpr double kG = 9.81, kDt = 0.01;

// The mesh turned by R (vertices, normals, bounds).
fountain::geometry::Mesh rotated(fountain::geometry::Mesh m, const Eigen::Matrix3d& R) {
    for (size_t i = 0; i + 2 < m.vertices.size(); i += 3) {
        const Vector3d p = R * Vector3d(m.vertices[i], m.vertices[i + 1], m.vertices[i + 2]);
        for (int d = 0; d < 3; ++d) m.vertices[i + d] = p[d];
    }
    for (size_t i = 0; i + 2 < m.normals.size(); i += 3) {
        const Vector3d n = R * Vector3d(m.normals[i], m.normals[i + 1], m.normals[i + 2]);
        for (int d = 0; d < 3; ++d) m.normals[i + d] = n[d];
    }
    m.bounds_min = Vector3d::Constant(INFINITY);
    m.bounds_max = -m.bounds_min;
    for (size_t i = 0; i + 2 < m.vertices.size(); i += 3) {
        const Vector3d p(m.vertices[i], m.vertices[i + 1], m.vertices[i + 2]);
        m.bounds_min = m.bounds_min.cwiseMin(p);
        m.bounds_max = m.bounds_max.cwiseMax(p);
    }
    return m;
}

struct Track {
    std::vector<Vector3d> x, v;  // particle 0 after each step
    size_t hits = 0, supported = 0;
};

Track run(const SpraySetup& s, const Vector3d& x0, const Vector3d& v0, int steps, bool keep = true) {
    ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
    spray_of(h).set_keep_contact(keep);
    h.emit({x0}, {v0}, {1e-4});
    Track t;
    for (int i = 0; i < steps; ++i) {
        h.step();
        t.hits += spray_of(h).last_tally().hits;
        t.supported += spray_of(h).last_tally().supported;
        t.x.push_back(h.position(0));
        t.v.push_back(h.velocity(0));
    }
    return t;
}

// An incline of `tilt` degrees (make_incline: rises toward +y, normal
// (0, -sin, cos)); `up` is the unit vector up its slope.
struct Incline {
    double tilt;
    Vector3d n, up;
    SpraySetup s;
    Incline(double tilt_deg, double mu) : tilt(tilt_deg * M_PI / 180) {
        n = Vector3d(0, -std::sin(tilt), std::cos(tilt));
        up = Vector3d(0, std::cos(tilt), std::sin(tilt));
        s.add_geometry(with_material(fountain::geometry::make_incline(20.0, tilt_deg), 0.0, mu));
    }
    // A point 1 um above the plane, `along` up the slope from (3, 0, 0).
    Vector3d at(double along) const { return Vector3d(3, 0, 0) + along * up + 1e-6 * n; }
};

}  // namespace

TEST(KeptContact, AtRestBelowTheFrictionAngleExactly) {
    // 10 degrees, mu 0.3 (friction angle 16.7): the drop is caught in its
    // first step, then static friction holds it: the same bits every step
    // after, no hit, and (the model before) no creep down the slope.
    Incline in(10.0, 0.3);
    const Track t = run(in.s, in.at(5.0), Vector3d::Zero(), 100);
    for (int i = 1; i < 100; ++i) {
        EXPECT_EQ(t.x[i], t.x[1]) << "step " << i;
        EXPECT_EQ(t.v[i], Vector3d::Zero()) << "step " << i;
    }
    EXPECT_EQ(t.hits, 1u);
    EXPECT_EQ(t.supported, 99u);
    EXPECT_LT((t.x[0] - in.at(5.0)).norm(), kG * kDt * kDt);  // the first step's slide
    // The model before caught it anew every step and let it creep by
    // g sin(tilt) dt^2 / 2 a step (0.85 mm a second here).
    const Track before = run(in.s, in.at(5.0), Vector3d::Zero(), 100, false);
    EXPECT_EQ(before.hits, 100u);
    EXPECT_GT((before.x[99] - before.x[0]).norm(), 25 * kG * std::sin(in.tilt) * kDt * kDt);
}

TEST(KeptContact, SlidesDownASteepSlopeAtTheClosedForm) {
    // 30 degrees, mu 0.3: a = g (sin - mu cos) down the slope. After the
    // first step (a fall of 1 um and a catch), the kept contact integrates
    // constant acceleration exactly: the speed is a t, the distance a t^2/2
    // within the first step's error (a few g dt^2).
    const double mu = 0.3;
    Incline in(30.0, mu);
    const double a = kG * (std::sin(in.tilt) - mu * std::cos(in.tilt));
    const Vector3d x0 = in.at(6.0);
    const Track t = run(in.s, x0, Vector3d::Zero(), 100);
    const double T = 100 * kDt;
    EXPECT_NEAR(t.v[99].norm(), a * T, 1e-9 * a * T);
    EXPECT_NEAR(t.v[99].dot(in.up), -a * T, 1e-9 * a * T);
    EXPECT_NEAR((t.x[99] - x0).dot(in.up), -0.5 * a * T * T, kG * kDt * kDt);
    EXPECT_NEAR((t.x[99] - x0).dot(in.n), 0.0, 1e-9);  // on the plane
    EXPECT_EQ(t.hits, 1u);
    // The model before: the same speed, its distance off by ~mu g cos dt/2
    // per unit time (friction left out of the position).
    const Track before = run(in.s, x0, Vector3d::Zero(), 100, false);
    EXPECT_NEAR(before.v[99].norm(), a * T, 1e-6 * a * T);
    const double off = std::abs((before.x[99] - x0).dot(in.up) + 0.5 * a * T * T);
    EXPECT_GT(off, 0.25 * mu * kG * std::cos(in.tilt) * kDt * T);
}

TEST(KeptContact, ThrownUpASlopeStopsAtTheClosedFormDistanceAndStays) {
    // 10 degrees, mu 0.3, 2 m/s up the slope: it stops after
    // v^2 / (2 g (sin + mu cos)) and static friction holds it there.
    const double mu = 0.3, v0 = 2.0;
    Incline in(10.0, mu);
    const double d = v0 * v0 / (2 * kG * (std::sin(in.tilt) + mu * std::cos(in.tilt)));
    const Vector3d x0 = in.at(0.0);
    const Track t = run(in.s, x0, v0 * in.up, 80);
    EXPECT_NEAR((t.x[79] - x0).dot(in.up), d, 2 * kG * kDt * kDt);
    EXPECT_EQ(t.v[79], Vector3d::Zero());
    EXPECT_EQ(t.x[79], t.x[60]);  // at rest since (it stops after 0.43 s)
    EXPECT_EQ(t.hits, 1u);
}

TEST(KeptContact, AKickWakesAResterIntoABounceOrAFlight) {
    // At rest on the 10-degree slope, then kicked: off the face it flies
    // (and lands again), into it it bounces (restitution 0.5 of the normal
    // speed); it never ends behind the face.
    Incline in(10.0, 0.3);
    in.s.meshes[0].restitution = 0.5;
    ModuleHost h(spray_type(), in.s.config, in.s.meshes, in.s.scene);
    h.emit({in.at(5.0)}, {Vector3d::Zero()}, {1e-4});
    for (int i = 0; i < 5; ++i) h.step();
    EXPECT_EQ(h.velocity(0), Vector3d::Zero());
    h.set_velocity(0, 1.0 * in.n);  // off the face
    h.step();
    EXPECT_GT((h.position(0) - in.at(5.0)).dot(in.n), 0.005);
    for (int i = 0; i < 100; ++i) h.step();
    EXPECT_EQ(h.velocity(0), Vector3d::Zero());  // landed and at rest again
    const double kick = 20.0;
    h.set_velocity(0, -kick * in.n);  // into it
    h.step();
    EXPECT_EQ(spray_of(h).last_tally().hits, 1u);
    EXPECT_GT(h.velocity(0).dot(in.n), 0.4 * kick);
    EXPECT_GT((h.position(0) - in.at(5.0)).dot(in.n), 0.0);
}

namespace {

// Eight drops asleep on the incline (through the vectorised flight's pass).
void eight_asleep(ModuleHost& h, const Incline& in) {
    for (int k = 0; k < 8; ++k) h.emit({in.at(5.0 + 0.1 * k)}, {Vector3d::Zero()}, {1e-4});
    for (int i = 0; i < 5; ++i) h.step();
    ASSERT_EQ(spray_of(h).last_tally().supported, 8u);
}

// After the next step the first drop, lifted off its face to `lifted`, is
// woken and falls; the last stays asleep at `other`.
void first_falls(ModuleHost& h, const Vector3d& lifted, const Vector3d& other) {
    h.step();
    EXPECT_EQ(spray_of(h).last_tally().supported, 7u);
    EXPECT_LT(h.position(0).z(), lifted.z());
    EXPECT_LT(h.velocity(0).z(), 0.0);
    EXPECT_EQ(h.position(7), other);
}

}  // namespace

TEST(KeptContact, AResterMovedByTheHostIsCheckedAgainstItsFace) {
    // Eight drops asleep on the 10-degree slope (through the vectorised
    // flight's pass, which skips unmoved asleep drops); the host moves the
    // first between steps (its position only). Along the face it stays
    // asleep where it was put (no hit); lifted 1 cm off the face it is
    // woken and falls. The others stay where they are.
    Incline in(10.0, 0.3);
    ModuleHost h(spray_type(), in.s.config, in.s.meshes, in.s.scene);
    eight_asleep(h, in);
    const Vector3d other = h.position(7);
    auto move = [&](const Vector3d& by) {
        double* x = h.particles().position();
        for (int d = 0; d < 3; ++d) x[d] += by[d];
        return h.position(0);
    };
    const Vector3d along = move(0.01 * in.up);
    for (int i = 0; i < 3; ++i) {
        h.step();
        EXPECT_EQ(h.position(0), along);
        EXPECT_EQ(spray_of(h).last_tally().hits, 0u);
        EXPECT_EQ(spray_of(h).last_tally().supported, 8u);
    }
    const Vector3d lifted = move(0.01 * in.n);
    first_falls(h, lifted, other);
}

TEST(KeptContact, AResterTeleportedWithItsPreviousPositionWakesAndFalls) {
    // The host lifts an asleep drop 1 cm off its face and writes the same
    // point into position_prev (a move with no swept segment, as a script
    // may do through its views): it has "not moved" since the last step,
    // yet it is no longer on its face. The step is told the particles were
    // edited (FTN_STEP_PARTICLES_EDITED), checks it against its face and
    // lets it fall; the others stay asleep where they are.
    Incline in(10.0, 0.3);
    ModuleHost h(spray_type(), in.s.config, in.s.meshes, in.s.scene);
    eight_asleep(h, in);
    const Vector3d other = h.position(7);
    double *x = h.particles().position(), *prev = h.particles().position_prev();
    for (int d = 0; d < 3; ++d) prev[d] = x[d] = x[d] + 0.01 * in.n[d];
    const Vector3d lifted = h.position(0);
    h.mark_edited();
    first_falls(h, lifted, other);
}

namespace {

// A V groove along x: two faces of 30 degrees meeting at y = 0, z = 0 (a
// fold bent up by 60 degrees, turned 30 degrees about x), then tilted by
// `slope` degrees about y (the crease falls toward +x).
SpraySetup groove(double slope_deg, double mu) {
    const double b = 60.0, r = -b / 2 * M_PI / 180, s = slope_deg * M_PI / 180;
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(s, Vector3d::UnitY()) * Eigen::AngleAxisd(r, Vector3d::UnitX())).matrix();
    SpraySetup set;
    set.add_geometry(
        with_material(rotated(fountain::testing::named("groove", fountain::geometry::make_fold(1.0, 1.0, -b, 8)), R), 0.3,
                      mu));
    return set;
}

}  // namespace

TEST(KeptContact, HeldAtRestInAGrooveOrSlidingAlongIt) {
    // Drops let go on both faces slide (30 > the friction angle) into the
    // crease. Its two faces press with normal forces summing to
    // g cos(slope) / cos(30); their friction holds the drop while
    // tan(slope) <= mu / cos(30) (mu 0.3: 19 degrees). At 10 degrees every
    // drop ends at rest in the crease (asleep: no hits, the same bits
    // step after step); at 30 it slides down the crease (the closed form
    // accelerates it at g (sin - mu cos / cos(30))).
    const double mu = 0.3;
    for (double slope : {10.0, 30.0}) {
        const SpraySetup s = groove(slope, mu);
        ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
        std::vector<Vector3d> x, v;
        for (int i = 0; i < 20; ++i) {
            const double side = i % 2 ? 1.0 : -1.0, across = 0.1 + 0.015 * i;  // up either face
            // The groove before its tilt: z = |y| tan 30; then the tilt.
            const Vector3d p(-0.3 + 0.02 * i, side * across, across * std::tan(M_PI / 6) + 2e-3);
            x.push_back(Eigen::AngleAxisd(slope * M_PI / 180, Vector3d::UnitY()) * p);
            v.push_back(Vector3d::Zero());
        }
        h.emit(x, v, std::vector<double>(x.size(), 1e-4));
        for (int i = 0; i < (slope < 19 ? 150 : 50); ++i) h.step();
        const std::vector<double> mid = positions(h);
        std::vector<Vector3d> v_mid;
        for (size_t i = 0; i < h.count(); ++i) v_mid.push_back(h.velocity(i));
        size_t hits = 0;
        for (int i = 0; i < 10; ++i) {
            h.step();
            hits += spray_of(h).last_tally().hits;
        }
        const Vector3d e = Eigen::AngleAxisd(slope * M_PI / 180, Vector3d::UnitY()) * Vector3d::UnitX();  // down the crease
        const Vector3d w = e.cross(Vector3d::UnitZ()).normalized();  // across it, level
        ASSERT_EQ(h.count(), x.size()) << "slope " << slope;
        if (slope < 19) {
            EXPECT_TRUE(positions(h) == mid) << "slope " << slope;  // asleep
            EXPECT_EQ(hits, 0u) << "slope " << slope;
            for (size_t i = 0; i < h.count(); ++i) {
                EXPECT_EQ(h.velocity(i), Vector3d::Zero()) << i;
                EXPECT_LT(std::abs(h.position(i).dot(w)), 2e-3) << i;  // in the crease
            }
        } else {
            const double a = kG * (std::sin(slope * M_PI / 180) - mu * std::cos(slope * M_PI / 180) / std::cos(M_PI / 6));
            size_t sliding = 0;
            double dv = 0;
            for (size_t i = 0; i < h.count(); ++i) {
                if (h.position(i).dot(e) > 0.4 || std::abs(h.position(i).dot(w)) > 2e-3) continue;  // not in the crease
                ++sliding;
                dv += (h.velocity(i) - v_mid[i]).dot(e);
            }
            ASSERT_GE(sliding, 5u);
            // Ten steps along the crease: the mean speed grows, by less
            // than a 10 dt: the crease is not kept as a contact, a drop is
            // caught back and forth between its faces, up to max_bounces a
            // step, and waits out the step's rest once there (docs/spray.md;
            // ~70% of the closed form here).
            dv /= double(sliding);
            EXPECT_GT(dv, 0.5 * 10 * a * kDt);
            EXPECT_LT(dv, 1.0 * 10 * a * kDt);
        }
    }
}

TEST(KeptContact, RainComesToRestAsBeforeAndTheSameOnOneAndTwoThreads) {
    // Rain on a bumpy ground: the model before and the kept contacts follow
    // the same laws, so as many drops end at rest on the ground, none behind
    // it; kept contacts leave them where static friction holds them instead
    // of letting them creep on (so they stay higher, in no pit). One and two
    // threads give the same bits.
    const fountain::testing::BumpyGround g(30, 3.0, 0.0, 0.05, 19);
    const SpraySetup s = ground_scene(g, 0.3, 0.3);
    std::vector<Vector3d> x, v;
    rain(g, 3000, 8, x, v);
    struct End {
        std::vector<double> state;
        size_t resting = 0, below = 0, hits = 0;
        double height = 0;  // mean height of the drops
    };
    auto go = [&](bool keep, int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
        spray_of(h).set_keep_contact(keep);
        h.emit(x, v, std::vector<double>(x.size(), 1e-4));
        End e;
        for (int i = 0; i < 150; ++i) {
            h.step();
            if (i >= 140) e.hits += spray_of(h).last_tally().hits;
        }
        for (size_t i = 0; i < h.count(); ++i) {
            const Vector3d p = h.position(i);
            for (int d = 0; d < 3; ++d) e.state.push_back(p[d]);
            if (p.x() < 0 || p.y() < 0 || p.x() > g.size() || p.y() > g.size()) continue;  // fell off its edge
            const double above = p.z() - g.height(p.x(), p.y());
            if (above < -1e-9) ++e.below;
            if (above < 1e-3 && h.velocity(i).norm() < 0.01) ++e.resting;
            e.height += p.z() / double(h.count());
        }
        return e;
    };
    const End kept = go(true, 1), kept2 = go(true, 2), before = go(false, 1);
    EXPECT_TRUE(kept.state == kept2.state);
    EXPECT_EQ(kept.below, 0u);
    EXPECT_EQ(before.below, 0u);
    EXPECT_GT(kept.resting, 2900u);
    EXPECT_GT(before.resting, 2900u);
    EXPECT_GT(kept.height, before.height);  // no creep into the pits
    EXPECT_LT(kept.hits, before.hits / 20);  // at rest costs no hit
}
