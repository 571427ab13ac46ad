// spatial_order: the film's particles sorted by texel, every channel of
// every particle moved alike; the same motion, wet map, field and mass as
// the unsorted film, on 1 and 2 threads.
#include "film_setup.hpp"
#include "geometry/primitives.hpp"
#include "spatial_order.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <string>

using namespace fountain;
using namespace fountain::surface;
using namespace fountain::surface::testing;

namespace {

TEST(SpatialOrder, StableOrderSortsByKeyAndKeepsTiesInIndexOrder) {
    // Keys over three 11-bit digits (the last above 2^22) and ties.
    const std::vector<uint32_t> keys = {5, 3, 5, 0, 3, 70000, 1u << 30, 70000, 0, 2047, 2048};
    const std::vector<uint32_t> perm = stable_order(keys);
    EXPECT_EQ(perm, (std::vector<uint32_t>{3, 8, 1, 4, 0, 2, 9, 10, 5, 7, 6}));
    EXPECT_TRUE(stable_order({}).empty());
    EXPECT_EQ(stable_order({0, 0, 0}), (std::vector<uint32_t>{0, 1, 2}));  // key 0 only: no pass
}

TEST(SpatialOrder, BreaksCountParticlesBelowTheOneBefore) {
    const std::vector<uint32_t> tri = {1, 1, 2, 0, 5, 4, 4, 9};  // breaks at 3 and 5 of 7 pairs
    EXPECT_DOUBLE_EQ(order_breaks(tri.data(), tri.size()), 2.0 / 7.0);
    EXPECT_EQ(order_breaks(tri.data(), 1), 0.0);
}

TEST(SpatialOrder, DueOnceTheBreaksAboveTheFloorSinceTheLastSortReachTheSortCost) {
    SpatialOrder o;
    const double c = SpatialOrder::kSortCost;
    EXPECT_FALSE(o.due(0.4 * c));
    EXPECT_FALSE(o.due(0.4 * c));
    EXPECT_TRUE(o.due(0.4 * c));  // 1.2 times the cost owed (no floor before a first sort)
    EXPECT_FALSE(o.due(0.1));     // the first step after: its breaks are the floor
    EXPECT_FALSE(o.due(0.1 + 0.5 * c));
    EXPECT_FALSE(o.due(0.1 + 0.4 * c));
    EXPECT_FALSE(o.due(0.05));    // under the floor: nothing owed
    EXPECT_TRUE(o.due(0.1 + 0.2 * c));  // 1.1 times the cost above the floor
}

// Every channel of a view (the five standard ones, extras of 4, 16 and 8
// bytes) moves by the one permutation: new j holds what perm[j] held.
TEST(SpatialOrder, PermuteMovesEveryChannelOfEveryParticle) {
    const size_t n = 40000;
    std::vector<double> x(3 * n), v(3 * n), m(n), prev(3 * n), uv(2 * n), h(n);
    std::vector<uint64_t> id(n);
    std::vector<uint32_t> tri(n), fate(n, 0);
    for (size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) x[3 * i + k] = i + 0.1 * k, v[3 * i + k] = -double(i) - k, prev[3 * i + k] = i * 3.0 + k;
        m[i] = 1e-5 * (1 + i % 7), id[i] = 1000 + 3 * i, tri[i] = uint32_t(i * 7919 % 101), h[i] = i * 0.5;
        uv[2 * i] = i * 0.25, uv[2 * i + 1] = i * 0.75;
    }
    std::vector<uint32_t> perm(n);
    for (size_t j = 0; j < n; ++j) perm[j] = uint32_t(j * 15485863ull % n);  // a bijection (coprime with n)
    void* extra[] = {tri.data(), uv.data(), h.data()};
    size_t count = 0;
    ftn_particles p{sizeof p, n, x.data(), v.data(), m.data(), id.data(), prev.data(), fate.data(), &count, extra, 3};
    const auto x0 = x, v0 = v, m0 = m, prev0 = prev, uv0 = uv, h0 = h;
    const auto id0 = id;
    const auto tri0 = tri;
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    permute_particles(p, {4, 16, 8}, perm.data());
    size_t wrong = 0;
    for (size_t j = 0; j < n; ++j) {
        const size_t i = perm[j];
        for (int k = 0; k < 3; ++k)
            wrong += x[3 * j + k] != x0[3 * i + k] || v[3 * j + k] != v0[3 * i + k] || prev[3 * j + k] != prev0[3 * i + k];
        wrong += m[j] != m0[i] || id[j] != id0[i] || tri[j] != tri0[i] || h[j] != h0[i];
        wrong += uv[2 * j] != uv0[2 * i] || uv[2 * j + 1] != uv0[2 * i + 1];
    }
    EXPECT_EQ(wrong, 0u);
    EXPECT_EQ(std::count(fate.begin(), fate.end(), 0u), std::ptrdiff_t(n));  // fates are not the permutation's
}

// Every channel's bytes of a store, by id.
std::map<uint64_t, std::vector<unsigned char>> by_id(const ParticleStore& s) {
    std::map<uint64_t, std::vector<unsigned char>> out;
    for (size_t i = 0; i < s.size(); ++i) {
        std::vector<unsigned char>& b = out[s.id()[i]];
        for (size_t c = 0; c < s.channel_count(); ++c) {
            const size_t st = s.channel(c).stride();
            const auto* d = static_cast<const unsigned char*>(s.data(c)) + i * st;
            b.insert(b.end(), d, d + st);
        }
    }
    return out;
}

struct Outcome {
    std::map<uint64_t, std::vector<unsigned char>> particles;
    std::vector<uint64_t> order;  // ids in store order
    std::map<uint64_t, std::vector<double>> left;
    std::vector<float> wet;
    std::vector<double> thickness;
    double mass_by_id = 0, alive = 0, imbalance = 0;
    size_t sorts = 0;
    bool sorts_restore_order = true;  // each step that sorted left fewer breaks than it found
};

Outcome run(const char* model, bool sorted, int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    FilmSetup setup;
    setup.set("model", model);
    setup.set("spatial_order", sorted);
    setup.add_geometry("sphere", geometry::make_icosphere(1.0, 3));
    setup.set("roughness.amplitude", 0.5);
    setup.set("adhesion", 20.0);  // some detach, some fly off: the store's removals reorder it
    Film film(setup, 1e-3, Eigen::Vector3d(0, 0, -9.81), 11);
    Outcome r;
    for (int step = 0; step < 60; ++step) {
        if (step % 20 == 0)  // new particles at the end, on random triangles
            for (int i = 0; i < 3000; ++i) {
                const int k = step * 1000 + i;
                film.emit(Eigen::Vector3d(ftn_random_normal(2, 0, k, 0, 0), ftn_random_normal(2, 0, k, 0, 2),
                                          ftn_random_normal(2, 0, k, 0, 4)),
                          Eigen::Vector3d(ftn_random_normal(2, 1, k, 0, 0), ftn_random_normal(2, 1, k, 0, 2), 0),
                          1e-5 * (1 + k % 5));
            }
        const size_t before = film.module().sorts();
        const double breaks = order_breaks(film.channel<uint32_t>("triangle"), film.count());
        film.step();
        // Sorted at the step's start, then moved, and the leavers' holes
        // filled with the last particles: fewer breaks than before.
        if (film.module().sorts() != before)
            r.sorts_restore_order =
                r.sorts_restore_order && order_breaks(film.channel<uint32_t>("triangle"), film.count()) < breaks;
    }
    const ParticleStore& s = film.particles();
    r.particles = by_id(s);
    for (size_t i = 0; i < s.size(); ++i) r.order.push_back(s.id()[i]);
    for (const Left& l : film.left())
        r.left[l.id] = {double(l.fate), l.position.x(), l.position.y(), l.position.z(), l.velocity.x(), l.mass};
    r.wet = std::vector<float>(film.module().wet_map().texels().begin(), film.module().wet_map().texels().end());
    if (std::string(model) == "film")
        r.thickness = std::vector<double>(film.module().field().thickness().begin(), film.module().field().thickness().end());
    for (const auto& [id, bytes] : r.particles) {
        double mass;
        std::memcpy(&mass, bytes.data() + 48, sizeof mass);  // after position and velocity
        r.mass_by_id += mass;
    }
    const Ledger l = film.sim().ledger();
    r.alive = l.alive, r.imbalance = l.imbalance();
    r.sorts = film.module().sorts();
    return r;
}

TEST(SpatialOrder, SortedFilmMovesEveryParticleAsTheUnsortedOne) {
    for (const char* model : {"report", "film"}) {
        const Outcome plain = run(model, false, 2), a = run(model, true, 1), b = run(model, true, 2);
        EXPECT_EQ(plain.sorts, 0u) << model;
        EXPECT_GE(a.sorts, 3u) << model;  // the emitted random order, each batch of new ones
        EXPECT_TRUE(a.sorts_restore_order) << model;
        EXPECT_NE(a.order, plain.order) << model;
        for (const Outcome* r : {&a, &b}) {
            EXPECT_EQ(r->particles.size(), plain.particles.size()) << model;
            EXPECT_TRUE(r->particles == plain.particles) << model;  // every channel's bytes, ids included
            EXPECT_TRUE(r->left == plain.left) << model;            // the same particles left, alike
            EXPECT_TRUE(r->wet == plain.wet) << model;
            EXPECT_TRUE(r->thickness == plain.thickness) << model;
            EXPECT_EQ(r->mass_by_id, plain.mass_by_id) << model;
            // The ledger's float sums are in store order: the same up to
            // their rounding, balanced as the unsorted film's (the imbalance
            // is relative to what was emitted).
            EXPECT_NEAR(r->alive, plain.alive, 1e-13 * plain.alive) << model;
            EXPECT_LT(std::abs(r->imbalance), 1e-13) << model;
            EXPECT_LT(std::abs(plain.imbalance), 1e-13) << model;
        }
        EXPECT_EQ(a.order, b.order) << model;  // the same sorts on 1 and 2 threads
        EXPECT_GT(plain.left.size(), 100u) << model;
    }
}

}  // namespace
