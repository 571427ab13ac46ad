// The contact cache: a segment inside a triangle's contact region gets from
// ColliderSet::contact_hit the very hit (fraction, normal, collider,
// triangle: the same bits) that first_hit's cast gives; scenes of drops
// raining, resting, sliding from triangle to triangle and over folds, and
// kicked into the ground while resting, give the same bits with the cache
// and without it, never end behind a surface, and cast far less.
#include "spray_setup.hpp"
#include "spray_module.hpp"

#include "geometry/primitives.hpp"

#include <fountain/random.h>

#include <Eigen/Geometry>
#include <btBulletCollisionCommon.h>
#include <BulletCollision/NarrowPhaseCollision/btRaycastCallback.h>

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>

using namespace fountain::spray;
using Eigen::Vector3d;

namespace {

ColliderSpec spec(const fountain::geometry::Mesh& m) { return {m.view(), Material{0.3, 0.3, false}}; }

Vector3d vertex(const fountain::geometry::Mesh& m, uint32_t t, int k) {
    const uint32_t v = m.triangles[3 * t + k];
    return {m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2]};
}

bool same(const Hit& a, const Hit& b) {
    return a.fraction == b.fraction && a.normal == b.normal && a.collider == b.collider && a.triangle == b.triangle;
}

// Segments around triangles of `meshes`: from a point on or near the
// triangle (up to `spread` off it along its normal and across its edges) by
// up to `reach` in any direction; contact_hit of that triangle against
// first_hit. Returns how many the cache answered.
size_t compare_segments(const std::vector<fountain::geometry::Mesh>& meshes, double spread, double reach,
                        uint64_t seed, size_t count) {
    std::vector<ColliderSpec> specs;
    for (const auto& m : meshes) specs.push_back(spec(m));
    const ColliderSet set(specs);
    size_t answered = 0, hits = 0;
    for (uint64_t k = 0; k < count; ++k) {
        auto u = [&](int j) { return ftn_random_uniform(seed, 1, k, 0, j); };
        const size_t c = size_t(u(0) * double(meshes.size()));
        const auto& m = meshes[c];
        const uint32_t t = uint32_t(u(1) * double(m.triangles.size() / 3));
        // Barycentric coordinates in [-0.2, 1.2]: also just past the edges.
        double w0 = 1.4 * u(2) - 0.2, w1 = 1.4 * u(3) - 0.2;
        if (u(4) < 0.5) w0 = std::min(w0, 1.0 - w1);
        const Vector3d p0 = vertex(m, t, 0), p1 = vertex(m, t, 1), p2 = vertex(m, t, 2);
        const Vector3d n = (p1 - p0).cross(p2 - p0).normalized();
        const Vector3d a = p0 + w0 * (p1 - p0) + w1 * (p2 - p0) + spread * (2 * u(5) - 1) * n;
        const Vector3d b = a + reach * Vector3d(2 * u(6) - 1, 2 * u(7) - 1, 2 * u(8) - 1);
        Hit cast, cached;
        const bool found = set.first_hit(a, b, cast);
        const ContactQuery q = set.contact_hit(set.regions().first(c) + t, a, b, cached);
        if (q == ContactQuery::Unknown) continue;
        ++answered;
        EXPECT_EQ(q == ContactQuery::Hit, found) << "segment " << k;
        if (found && q == ContactQuery::Hit) {
            ++hits;
            EXPECT_TRUE(same(cast, cached)) << "segment " << k << ": fraction " << cast.fraction << " vs "
                                            << cached.fraction << ", triangle " << cast.triangle << " vs "
                                            << cached.triangle;
        }
    }
    EXPECT_GT(hits, count / 10);  // many real hits among them
    return answered;
}

}  // namespace

TEST(ContactCache, RegionAnswersAreTheCastsOnABumpyGround) {
    const fountain::testing::BumpyGround ground(40, 4.0, 0.0, 0.3, 11);
    const size_t n = 200000;
    // Resting and sliding drops: a few mm off the face, moving by a few mm.
    EXPECT_GT(compare_segments({ground.mesh("ground")}, 2e-3, 5e-3, 3, n), n / 2);
    // Bouncing ones: a few cm.
    EXPECT_GT(compare_segments({ground.mesh("ground")}, 3e-2, 3e-2, 4, n), n / 10);
}

TEST(ContactCache, DropsInACreaseAreAnsweredBesideTheEdgeAsCast) {
    // Drops resting in the rim beside an edge (within 4% of the triangle's
    // size from it, a micrometre above the face) and falling or sliding by a
    // few mm: the edge regions answer most of them, with the cast's hit.
    const fountain::testing::BumpyGround ground(40, 4.0, 0.0, 0.3, 11);
    const fountain::geometry::Mesh m = ground.mesh("ground");
    const ColliderSet set({spec(m)});
    const ContactRegions& r = set.regions();
    const size_t n = 100000;
    size_t beside = 0, answered = 0, hits = 0;
    for (uint64_t k = 0; k < n; ++k) {
        auto u = [&](int j) { return ftn_random_uniform(13, 1, k, 0, j); };
        const uint32_t t = uint32_t(u(0) * double(m.triangles.size() / 3));
        const int e = int(3 * u(1));
        // Barycentric: the vertex opposite edge e at 0-4%, the other two
        // sharing the rest.
        double w[3];
        w[(e + 2) % 3] = 0.04 * u(2) - 0.002;
        w[e] = (1 - w[(e + 2) % 3]) * (0.05 + 0.9 * u(3));
        w[(e + 1) % 3] = 1 - w[e] - w[(e + 2) % 3];
        const Vector3d p0 = vertex(m, t, 0), p1 = vertex(m, t, 1), p2 = vertex(m, t, 2);
        const Vector3d nrm = (p1 - p0).cross(p2 - p0).normalized();
        const Vector3d a = w[0] * p0 + w[1] * p1 + w[2] * p2 + 1e-6 * nrm;
        const Vector3d b = a + 3e-3 * Vector3d(2 * u(4) - 1, 2 * u(5) - 1, -u(6));
        beside += r.beside_edge(t, a, b) != nullptr;
        Hit cast, cached;
        const bool found = set.first_hit(a, b, cast);
        const ContactQuery q = set.contact_hit(t, a, b, cached);
        if (q == ContactQuery::Unknown) continue;
        ++answered;
        EXPECT_EQ(q == ContactQuery::Hit, found) << "segment " << k;
        if (found && q == ContactQuery::Hit) {
            ++hits;
            EXPECT_TRUE(same(cast, cached)) << "segment " << k;
        }
    }
    EXPECT_GT(beside, 2 * n / 5);
    EXPECT_GT(answered, n / 2);
    EXPECT_GT(hits, n / 4);
}

TEST(ContactCache, ListBoundsNeverDropATriangleBulletHits) {
    // Segments through listed triangles of a steep ground, many of them at
    // their edges and corners (where Bullet's tolerance reaches past the
    // triangle), up to 5 cm long: every listed triangle that Bullet's
    // ray-triangle test hits passes the bounds test, which rejects most of
    // the others.
    const fountain::testing::BumpyGround ground(40, 4.0, 0.0, 0.3, 11);
    const fountain::geometry::Mesh m = ground.mesh("ground");
    const ColliderSet set({spec(m)});
    const ContactRegions& r = set.regions();
    size_t tested = 0, hits = 0, rejected = 0;
    for (uint64_t k = 0; k < 100000; ++k) {
        auto u = [&](int j) { return ftn_random_uniform(9, 1, k, 0, j); };
        const uint32_t t = uint32_t(u(0) * double(m.triangles.size() / 3));
        if (r.list_size(t) == 0) continue;
        const uint32_t on = r.list(t)[size_t(u(1) * r.list_size(t))].triangle;
        // Barycentric coordinates within 2e-3 of an edge or a corner, or anywhere.
        auto w = [&](int j) {
            return u(j) < 0.3 ? 4e-3 * u(j + 1) - 2e-3 : u(j) < 0.6 ? 1 + 4e-3 * u(j + 1) - 2e-3 : u(j + 1);
        };
        const double w0 = w(2), w1 = u(4) < 0.5 ? w(5) : 1 - w0 + 4e-3 * u(7) - 2e-3;
        const double spread = u(8) < 0.5 ? 1e-6 : u(8) < 0.75 ? 1e-3 : 0.05;
        const Vector3d p0 = vertex(m, on, 0), p1 = vertex(m, on, 1), p2 = vertex(m, on, 2);
        const Vector3d n = (p1 - p0).cross(p2 - p0).normalized();
        const Vector3d p = p0 + w0 * (p1 - p0) + w1 * (p2 - p0);
        const Vector3d side = spread * Vector3d(u(9) - 0.5, u(10) - 0.5, u(11) - 0.5);
        const Vector3d a = p + spread * n + side, b = p - spread * n - side;
        const ContactRegions::Bounds box = r.bounds(t, a, b);
        for (uint32_t e = 0; e < r.list_size(t); ++e) {
            const ContactRegions::Listed& listed = r.list(t)[e];
            btVector3 tri[3];
            for (int j = 0; j < 3; ++j) {
                const Vector3d q = vertex(m, listed.triangle, j);
                tri[j].setValue(q.x(), q.y(), q.z());
            }
            struct Probe : btTriangleRaycastCallback {
                using btTriangleRaycastCallback::btTriangleRaycastCallback;
                bool hit = false;
                btScalar reportHit(const btVector3&, btScalar f, int, int) override { return hit = true, f; }
            } probe(btVector3(a.x(), a.y(), a.z()), btVector3(b.x(), b.y(), b.z()));
            probe.processTriangle(tri, 0, int(listed.triangle));
            ++tested;
            const bool meets = ContactRegions::box_meets(listed, box);
            rejected += !meets;
            if (probe.hit) {
                ++hits;
                EXPECT_TRUE(meets) << "segment " << k << ", triangle " << listed.triangle << " of " << t << "'s list";
            }
        }
    }
    EXPECT_GT(hits, tested / 100);
    EXPECT_GT(rejected, tested / 2);
}

namespace {

// Segments past the broad phase, answered by the grids' lists
// (ColliderSet::grid_hit) and by the cast (first_hit after may_hit):
// through points at, near or on the way to triangles' vertices and edges
// (shared by their neighbours), grazing their faces, and flying over them.
struct GridTally {
    size_t hits = 0, misses = 0, unknown = 0, clear = 0;
    size_t long_hits = 0;  // hits on segments that the cast takes through the BVH's ray walk
};

// Segment lengths 10^(lo + span u), u uniform in [0, 1).
GridTally compare_grid(const std::vector<fountain::geometry::Mesh>& meshes, uint64_t seed, size_t count,
                       double lo = -6.0, double span = 5.0) {
    std::vector<ColliderSpec> specs;
    for (const auto& m : meshes) specs.push_back(spec(m));
    const ColliderSet set(specs);
    GridTally tally;
    for (uint64_t k = 0; k < count; ++k) {
        auto u = [&](int j) { return ftn_random_uniform(seed, 2, k, 0, j); };
        const auto& m = meshes[size_t(u(0) * double(meshes.size()))];
        const uint32_t t = uint32_t(u(1) * double(m.triangles.size() / 3));
        const Vector3d p0 = vertex(m, t, 0), p1 = vertex(m, t, 1), p2 = vertex(m, t, 2);
        const Vector3d n = (p1 - p0).cross(p2 - p0).normalized();
        // A vertex, a point of an edge, within 1e-3 of one (inside or out),
        // or anywhere over the triangle (barycentric coordinates).
        double w0, w1;
        const double kind = u(2);
        if (kind < 0.15) {
            w0 = u(3) < 1.0 / 3 ? 0.0 : u(3) < 2.0 / 3 ? 1.0 : 0.0;
            w1 = u(3) < 2.0 / 3 ? 0.0 : 1.0;
        } else if (kind < 0.35) {
            const double e = u(3);
            w0 = e < 1.0 / 3 ? u(4) : e < 2.0 / 3 ? 0.0 : 1.0 - u(4);
            w1 = e < 1.0 / 3 ? 0.0 : e < 2.0 / 3 ? u(4) : u(4);
        } else if (kind < 0.6) {
            w0 = u(4) < 0.5 ? 2e-3 * u(3) - 1e-3 : u(3);
            w1 = u(4) < 0.5 ? u(5) * (1 - w0) : 1 - w0 + 2e-3 * u(5) - 1e-3;
        } else {
            w0 = 1.2 * u(3) - 0.1;
            w1 = (1.2 - w0) * u(4) - 0.1;
        }
        const Vector3d p = p0 + w0 * (p1 - p0) + w1 * (p2 - p0);
        // Through p (down the normal, or slanted), grazing the face (nearly
        // along it, a hair above or through), or over it (from above, a miss
        // or a landing); lengths from 1e-6 to ~10 cm, some beyond the box
        // query's bound.
        const double len = std::pow(10.0, lo + span * u(6));
        const Vector3d side(2 * u(7) - 1, 2 * u(8) - 1, 2 * u(9) - 1);
        const Vector3d along = (side - side.dot(n) * n).normalized();
        Vector3d a, b;
        const double how = u(10);
        if (how < 0.4) {
            a = p + len * (n + 0.5 * side) * u(11);
            b = p - len * (n - 0.5 * side) * (1 - u(11));
        } else if (how < 0.7) {
            const double lift = (u(11) < 0.5 ? 1e-9 : 1e-6) * (2 * u(12) - 1);
            a = p + lift * n - len * along;
            b = p - lift * n + len * along;
        } else {
            a = p + len * (0.2 + u(11)) * n;
            b = a + len * side;
        }
        Hit grid, cast;
        const ContactQuery q = set.grid_hit(a, b, grid);
        const bool passes = set.may_hit(a, b);
        const bool found = passes && set.first_hit(a, b, cast, nullptr, true);
        if (q == ContactQuery::Unknown) {
            ++tally.unknown;
            EXPECT_TRUE(passes) << "segment " << k;  // the cast's cue
            continue;
        }
        EXPECT_EQ(q == ContactQuery::Hit, found) << "segment " << k;
        if (q == ContactQuery::Hit) {
            ++tally.hits;
            const double cell = set.grid(grid.collider).cell();
            if ((b - a).squaredNorm() >= 16.0 * cell * cell) ++tally.long_hits;
            EXPECT_TRUE(same(grid, cast)) << "segment " << k << ": fraction " << grid.fraction << " vs "
                                          << cast.fraction << ", triangle " << grid.triangle << " vs "
                                          << cast.triangle;
        } else {
            ++(passes ? tally.misses : tally.clear);
        }
    }
    return tally;
}

// The grid tests' scenes: 0 a steep ground, 1 a gentle one under a thin
// box (two colliders, edges and corners in the air).
std::vector<fountain::geometry::Mesh> grid_scene(int scene) {
    if (scene == 0) return {fountain::testing::BumpyGround(40, 4.0, 0.0, 0.3, 11).mesh("ground")};
    return {fountain::testing::BumpyGround(20, 2.0, -0.05, 0.02, 5).mesh("ground"),
            fountain::testing::box_mesh("slab", Vector3d(0.5, 0.5, 0.0), Vector3d(1.5, 1.5, 0.02))};
}

}  // namespace

TEST(ContactCache, GridAnswersAreTheCastsOnABumpyGround) {
    // A steep ground, and a gentle one under a thin box (two colliders,
    // edges and corners in the air): every answer the grids' lists give is
    // the cast's, to the bit; many are hits, many misses past the slabs.
    for (int scene = 0; scene < 2; ++scene) {
        const std::vector<fountain::geometry::Mesh> meshes = grid_scene(scene);
        const size_t n = 200000;
        const GridTally t = compare_grid(meshes, 20 + uint64_t(scene), n);
        EXPECT_GT(t.hits, n / 5) << "scene " << scene;
        EXPECT_GT(t.misses, n / 20) << "scene " << scene;
        EXPECT_GT(t.clear, n / 20) << "scene " << scene;
        EXPECT_LT(t.unknown, n / 3) << "scene " << scene;  // long segments, mostly
        std::printf("scene %d: %zu hits, %zu misses past the slabs, %zu cleared, %zu left to the cast\n", scene,
                    t.hits, t.misses, t.clear, t.unknown);
    }
}

TEST(ContactCache, GridAnswersAreTheRayWalksOfLongSegments) {
    // Segments of 2 to 13 cm (the steep ground's cells are 7.8 mm: past the
    // box query's four cells, so the cast walks the BVH along the ray) through
    // vertices, edges and faces, grazing and flying over them: the lists
    // answer those whose hit lies inside its triangle's bounds, and every
    // answer is the ray walk's, to the bit.
    for (int scene = 0; scene < 2; ++scene) {
        const std::vector<fountain::geometry::Mesh> meshes = grid_scene(scene);
        const size_t n = 100000;
        const GridTally t = compare_grid(meshes, 40 + uint64_t(scene), n, -1.7, 0.8);
        EXPECT_GT(t.long_hits, n / 10) << "scene " << scene;
        std::printf("scene %d: %zu hits (%zu by the ray walk), %zu misses past the slabs, %zu cleared, %zu left to "
                    "the cast\n",
                    scene, t.hits, t.long_hits, t.misses, t.clear, t.unknown);
    }
}

TEST(ContactCache, RegionAnswersAreTheCastsOnAThinBoxOverAGround) {
    // Two colliders, thin box edges, a gentle ground under the box.
    const fountain::testing::BumpyGround ground(20, 2.0, -0.05, 0.02, 5);
    std::vector<fountain::geometry::Mesh> meshes{
        ground.mesh("ground"), fountain::testing::box_mesh("slab", Vector3d(0.5, 0.5, 0.0), Vector3d(1.5, 1.5, 0.02))};
    const size_t n = 200000;
    EXPECT_GT(compare_segments(meshes, 5e-3, 5e-3, 6, n), n / 4);
}

namespace {

struct Outcome {
    std::vector<double> state;  // positions, then velocities
    size_t casts = 0, cached = 0, hits = 0, supported = 0, grid = 0;
};

// `steps` steps of the scene, with or without the contact cache; `between`
// runs after each step (it may change velocities).
template <class Between>
Outcome run(const SpraySetup& s, const std::vector<Vector3d>& x, const std::vector<Vector3d>& v, int steps, bool cache,
        Between between) {
    ModuleHost h(spray_type(), s.config, s.meshes, s.scene);
    spray_of(h).set_contact_cache(cache);
    h.emit(x, v, std::vector<double>(x.size(), 1e-4));
    Outcome r;
    for (int i = 0; i < steps; ++i) {
        h.step();
        const StepTally& t = spray_of(h).last_tally();
        r.casts += t.casts;
        r.cached += t.contact_queries;
        r.hits += t.hits;
        r.supported += t.supported;
        r.grid += t.grid_queries;
        between(h, i);
    }
    for (size_t i = 0; i < h.count(); ++i)
        for (int d = 0; d < 3; ++d) r.state.push_back(h.position(i)[d]);
    for (size_t i = 0; i < h.count(); ++i)
        for (int d = 0; d < 3; ++d) r.state.push_back(h.velocity(i)[d]);
    return r;
}

Outcome run(const SpraySetup& s, const std::vector<Vector3d>& x, const std::vector<Vector3d>& v, int steps, bool cache) {
    return run(s, x, v, steps, cache, [](ModuleHost&, int) {});
}

// Drops that went from above the ground to below it in the last step, over
// its area (a drop that flew off its edge and passes beneath is not one).
size_t tunnelled(const ModuleHost& h, const fountain::testing::BumpyGround& g) {
    auto depth = [&](const Vector3d& p) {
        const bool over = p.x() > 0 && p.y() > 0 && p.x() < g.size() && p.y() < g.size();
        return over ? g.height(p.x(), p.y()) - p.z() : NAN;
    };
    size_t n = 0;
    for (size_t i = 0; i < h.count(); ++i)
        if (depth(h.position_prev(i)) <= 1e-9 && depth(h.position(i)) > 1e-9) ++n;
    return n;
}

}  // namespace

TEST(ContactCache, RainOnBumpyGroundsGivesTheSameBitsAsCasting) {
    // Gentle and steep grounds without drag (the vectorised flight first),
    // and the gentle one with drag (every drop through the full path).
    for (auto [amplitude, drag] : {std::pair{0.05, false}, std::pair{0.3, false}, std::pair{0.05, true}}) {
        const fountain::testing::BumpyGround g(30, 3.0, 0.0, amplitude, 19);
        SpraySetup s;
        if (drag) {
            s.config.map("drag");
            s.config.set("drag.linear", 0.1);
            s.config.set("drag.quadratic", 0.05);
        }
        s.add_geometry(with_material(g.mesh("ground"), 0.3, 0.3));
        std::vector<Vector3d> x, v;
        rain(g, 3000, 8, x, v);
        const Outcome cast = run(s, x, v, 150, false), cached = run(s, x, v, 150, true);
        ASSERT_EQ(cast.state.size(), cached.state.size());
        EXPECT_TRUE(cast.state == cached.state) << "amplitude " << amplitude << ", drag " << drag;
        EXPECT_EQ(cast.hits, cached.hits);
        EXPECT_EQ(cast.supported, cached.supported);
        // Collision-heavy: most drops rest or slide, caught every step with
        // drag; without it, most keep their face (kept contact) and the
        // rest are caught.
        EXPECT_GT(cast.hits + cast.supported, 3000u * 100);
        if (drag) {
            EXPECT_LT(cached.casts, cast.casts / 5) << "amplitude " << amplitude;
            EXPECT_GT(cached.cached, cast.hits / 2);
        } else {
            EXPECT_LT(cached.casts, cast.casts / 2) << "amplitude " << amplitude;
            EXPECT_GT(cached.cached, cast.hits / 4) << "amplitude " << amplitude;
        }
    }
}

TEST(ContactCache, SameBitsForOneAndTwoThreads) {
    const fountain::testing::BumpyGround g(30, 3.0, 0.0, 0.1, 21);
    auto go = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        SpraySetup s;
        s.add_geometry(with_material(g.mesh("ground"), 0.3, 0.3));
        std::vector<Vector3d> x, v;
        rain(g, 5000, 9, x, v);
        return run(s, x, v, 100, true).state;
    };
    EXPECT_TRUE(go(1) == go(2));
}

TEST(ContactCache, SlidesOffACachedTriangleOntoItsNeighboursAndOverAFold) {
    // Folds of 8 x 8 squares a face: drops slide along the flat face over
    // many triangles, then to the edge: bent up, they climb the bent face
    // and slide back through the crease; bent down, they stop at the edge
    // (what casting does too: Bullet's edge tolerance lets the bent face's
    // plane, which rises just behind the edge, catch a drop sliding 1 um
    // over the flat face).
    for (double bend : {25.0, -25.0}) {
        SpraySetup s;
        s.add_geometry(with_material(fountain::testing::named("fold", fountain::geometry::make_fold(2.0, 1.0, bend, 8)),
                                     0.0, 0.05));
        const double b = bend * M_PI / 180.0;
        // Height above the surface under (y, z): the flat face for y <= 0,
        // the bent one's plane beyond.
        auto height = [&](const Vector3d& p) { return p.y() <= 0 ? p.z() : p.z() * std::cos(b) + p.y() * std::sin(b); };
        const std::vector<Vector3d> x{Vector3d(0.1, -1.8, 1e-4), Vector3d(-0.2, -1.5, 2e-3)};
        const std::vector<Vector3d> v{Vector3d(0, 2.0, 0), Vector3d(0.1, 3.0, -0.1)};
        double lowest = INFINITY, slid = 0;  // the farthest along y in contact with the flat face
        bool crossed = false;
        auto check = [&](ModuleHost& h, int) {
            for (size_t i = 0; i < h.count(); ++i) {
                const Vector3d p = h.position(i);
                if (std::abs(p.x()) < 0.5 && p.y() > -2.0 && p.y() < 2.0 * std::cos(b)) lowest = std::min(lowest, height(p));
                if (p.y() > 0.05 && height(p) < 1e-3) crossed = true;
                if (p.y() < 0 && height(p) < 1e-3) slid = std::max(slid, p.y() - x[i].y());
            }
        };
        const Outcome cached = run(s, x, v, 150, true, check), cast = run(s, x, v, 150, false);
        EXPECT_TRUE(cast.state == cached.state) << "bend " << bend;
        EXPECT_GE(lowest, 0.0) << "bend " << bend;  // never behind a face
        EXPECT_GT(slid, 1.4) << "bend " << bend;     // over ~10 triangles of the flat face
        if (bend < 0) EXPECT_TRUE(crossed) << "bend " << bend;  // and up the bent one
        EXPECT_GT(cached.cached, cached.hits / 2) << "bend " << bend;
        EXPECT_LT(cached.casts, cast.casts / 2) << "bend " << bend;
        EXPECT_GT(cached.supported, 50u) << "bend " << bend;  // slides on its face, kept
    }
}

TEST(ContactCache, RestingDropsKickedIntoTheGroundDoNotTunnel) {
    // Drops come to rest (or slide into pits) for 80 steps, then every few
    // steps are kicked down and sideways into the bumps at up to 30 m/s:
    // segments inside and far outside their cached contact regions.
    const fountain::testing::BumpyGround g(30, 3.0, 0.0, 0.2, 31);
    const SpraySetup s = ground_scene(g, 0.3, 0.3);
    std::vector<Vector3d> x, v;
    rain(g, 3000, 10, x, v);
    size_t worst = 0;
    auto kick = [&](ModuleHost& h, int step) {
        worst = std::max(worst, tunnelled(h, g));
        if (step < 80 || step % 5 != 0) return;
        for (size_t i = 0; i < h.count(); ++i) {
            auto u = [&](int k) { return ftn_random_uniform(12, uint64_t(step), i, 0, k); };
            const double speed = i % 3 == 0 ? 30.0 : i % 3 == 1 ? 3.0 : 0.3;
            h.set_velocity(i, h.velocity(i) + speed * Vector3d(2 * u(0) - 1, 2 * u(1) - 1, -u(2)));
        }
    };
    const Outcome cached = run(s, x, v, 120, true, kick);
    EXPECT_EQ(worst, 0u);
    const Outcome cast = run(s, x, v, 120, false, kick);
    EXPECT_TRUE(cast.state == cached.state);
    EXPECT_GT(cached.cached, cached.hits / 2);
}

TEST(ContactCache, HighBouncesAreLeftToTheBroadPhaseLowHopsToTheRegion) {
    // Restitution 0.9: every landing sends the drop off higher than its
    // face's region reaches, so it forgets the contact and flies (and lands
    // again) through the broad phase and the cast (or the grids' lists,
    // which answer as it would), as without the cache (only the rest of the
    // bounce's step, which starts on the face, is the region's).
    // Restitution 0.8 from 1 cm over a flat ground: hops of a few mm, each
    // within the band of the face's region, whose flight and landing the
    // region answers: only the first landing of a drop is cast. Both give
    // the same bits as casting every segment.
    for (const bool low : {false, true}) {
        const fountain::testing::BumpyGround g(30, 3.0, 0.0, low ? 0.0 : 0.05, 21);
        SpraySetup s;
        s.add_geometry(with_material(g.mesh("ground"), low ? 0.8 : 0.9, 0.0));
        std::vector<Vector3d> x, v;
        const size_t n = 2000;
        for (size_t i = 0; i < n; ++i) {
            auto u = [&](int k) { return ftn_random_uniform(13, 0, i, 0, k); };
            const double px = 0.5 + 2.0 * u(0), py = 0.5 + 2.0 * u(1);
            x.emplace_back(px, py, g.height(px, py) + (low ? 0.01 : 0.2 + u(2)));
            v.emplace_back(0.2 * (u(3) - 0.5), 0.2 * (u(4) - 0.5), 0.0);
        }
        const Outcome cached = run(s, x, v, 90, true), cast = run(s, x, v, 90, false);
        EXPECT_TRUE(cast.state == cached.state) << "low " << low;
        EXPECT_EQ(cast.hits, cached.hits) << "low " << low;
        EXPECT_GT(cached.hits, (low ? 5 : 1) * n) << "low " << low;  // every drop has landed (and hopped)
        EXPECT_LE(cached.casts, cast.casts) << "low " << low;
        if (low) {
            EXPECT_LT(cached.casts, n + n / 10);  // about one a drop
            EXPECT_GT(cached.cached, cached.hits);  // the hops' steps and landings
        } else {
            // Nearly every landing: cast, or answered by the grids' lists.
            EXPECT_GT(cached.casts + cached.grid, cast.casts - cast.casts / 5);
            EXPECT_GT(cached.grid, cast.casts / 4);
        }
    }
}
