// The pool module (type wave) through its class and its C ABI, under the real host: mass
// in (absorbed particles) and out (drain, splash, overflow) balances, the
// heightfield capability, and every configuration error.
#include "pool_module.hpp"

#include "pool_setup.hpp"

#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

namespace fountain::wave {
namespace {

using testing::Pool;
using testing::PoolSetup;

constexpr double kDt = 0.005;

// A 2 m x 1 m basin, 41 x 21 nodes (5 cm), flat ground, 0.3 m of water.
void basin(PoolSetup& f) {
    f.set("origin", std::vector<double>{0, 0});
    f.set("size", std::vector<double>{2, 1});
    f.set("resolution", std::vector<double>{41, 21});
    f.set("level", 0.3);
}

Pool make(const PoolSetup& f, const std::vector<std::string>& handover = {}) { return Pool(f, handover); }


std::string error_of(PoolSetup& f) {
    return Pool::error(f);
}

// Candidates as the host hands them over (SoA arrays).
struct Candidates {
    std::vector<double> pos, vel, mass, prev;
    std::vector<uint64_t> id;
    std::vector<uint32_t> fate;
    ftn_particles view{};
    void add(std::array<double, 3> p, std::array<double, 3> v, double m) {
        // (An element at a time: GCC 12 warns, falsely, that a range insert
        // into an empty vector overflows it, -Wstringop-overflow.)
        for (int k = 0; k < 3; ++k) pos.push_back(p[k]), prev.push_back(p[k]), vel.push_back(v[k]);
        mass.push_back(m);
        id.push_back(id.size());
        fate.push_back(0);
    }
    ftn_particles* get() {
        view = {sizeof(ftn_particles), mass.size(), pos.data(), vel.data(), mass.data(), id.data(), prev.data(),
                fate.data(), nullptr, nullptr, 0};
        return &view;
    }
};

ftn_claim_info claim_info() {
    ftn_claim_info c{};
    c.struct_size = sizeof c;
    c.port = PoolModule::kImpact;
    c.source = "spray";
    c.source_type = "spray";
    c.dt = kDt;
    return c;
}

TEST(PoolModule, AbsorbedMassAppearsExactlyAndStartsAWave) {
    PoolSetup f;
    basin(f);
    auto w = make(f);
    const double held0 = w->field_mass().held;
    EXPECT_NEAR(held0, 1000 * 0.3 * 2 * 1 * (41.0 * 21.0) / (40.0 * 20.0), 1e-9);  // nodes own dx*dy each
    Candidates c;
    c.add({1.0, 0.5, 0.25}, {0, 0, -3}, 0.002);    // under the surface: absorbed
    c.add({0.5, 0.5, 0.35}, {0, 0, -3}, 0.001);    // above it: stays
    c.add({5.0, 0.5, 0.0}, {0, 0, -3}, 0.001);     // off the grid: stays
    c.add({0.52, 0.26, 0.1}, {0.1, 0, -1}, 0.003); // absorbed
    std::vector<uint32_t> claims(4, 0);
    sdk::Particles ps(c.get());
    EXPECT_EQ(w->claim(claim_info(), ps, claims.data()), 2u);
    EXPECT_EQ(claims, (std::vector<uint32_t>{1, 0, 0, 1}));
    EXPECT_NEAR(w->field_mass().held - held0, 0.005, 1e-12 * held0);
    EXPECT_DOUBLE_EQ(w->absorbed(), 0.005);
    // The impact's momentum sets the surface moving: it dips, the volume stays.
    const Grid& g = w->params().grid;
    size_t node = *g.cell_at(1.0, 0.5);
    double before = w->solver().height()[node];
    double held1 = w->field_mass().held;
    w.step();
    EXPECT_LT(w->solver().height()[node], before);
    EXPECT_NEAR(w->field_mass().held, held1, 1e-12 * held1);
}

// The same basin 1000 m up (a scene in surveyed coordinates): the same
// drops fall in, and the waves run. Its volume keeps to the rounding of the
// water's own depth, not of its elevation (with the heights stored as z's,
// the jet show 1000 m up lost 1.4e-9 of the water it emitted in 4 s, past
// the ledger's 1e-9), and its surface
// is the low basin's, 1000 m up, but for the rounding of its level
// (1000.3 is 0.3 - 4.5e-14 above 1000).
TEST(PoolModule, ABasinHighUpKeepsItsVolumeAndItsWavesAsAtZero) {
    struct Run {
        Pool pool;
        double held0;
    };
    auto start = [](double z) {
        PoolSetup f;
        basin(f);
        f.set("level", z + 0.3);
        f.set("ground", z);
        auto w = std::make_unique<Run>(Run{make(f), 0});
        // A 3 cm hump of water, set as z's, and six drops falling in.
        const Grid& g = w->pool->params().grid;
        std::vector<double> h(g.cells());
        for (size_t c = 0; c < h.size(); ++c) {
            const double x = g.x(c % g.nx) - 1.0, y = g.y(c / g.nx) - 0.5;
            h[c] = z + 0.3 + 0.03 * std::exp(-(x * x + y * y) / 0.02);
        }
        w->pool->set_height(h.data(), h.size());
        w->held0 = w->pool->field_mass().held;
        Candidates c;
        for (int k = 0; k < 6; ++k) c.add({0.3 + 0.25 * k, 0.4 + 0.03 * k, z + 0.25}, {0, 0, -4}, 0.002);
        std::vector<uint32_t> claims(6, 0);
        sdk::Particles ps(c.get());
        EXPECT_EQ(w->pool->claim(claim_info(), ps, claims.data()), 6u);
        return w;
    };
    auto low = start(0), high = start(1000);
    const Solver& a = low->pool->solver();
    const Solver& b = high->pool->solver();
    EXPECT_EQ(a.datum(), 0.0);
    EXPECT_EQ(b.datum(), 1000.0);
    for (int s = 0; s < 100; ++s) low->pool.step(), high->pool.step();
    double wave = 0, apart = 0;
    for (size_t c = 0; c < a.grid().cells(); ++c) {
        wave = std::max(wave, std::abs(a.height()[c] - 0.3));
        apart = std::max(apart, std::abs((b.height()[c] + b.datum() - 1000) - a.height()[c]));
    }
    // The drops made waves, and the high basin's are the same but for the
    // flows' rounding: they are floats, so a depth's last bit can round a
    // flow to the next float, 6e-8 of it.
    EXPECT_GT(wave, 1e-3);
    EXPECT_LT(apart, 1e-6 * wave);
    for (int s = 0; s < 1900; ++s) low->pool.step(), high->pool.step();
    // What fell in, to the rounding of the water's own height: 5.6e-14 kg at
    // both heights (stored as z's, the high basin was off by 2.6e-11).
    for (Run* r : {low.get(), high.get()})
        EXPECT_NEAR(r->pool->field_mass().held - r->held0, 0.012, 1e-12);
    // Its heightfield is handed out as z's.
    auto* api = static_cast<const ftn_heightfield_api*>(high->pool->capability(FTN_CAP_HEIGHTFIELD));
    ftn_heightfield hf{};
    hf.struct_size = sizeof hf;
    ASSERT_EQ(api->get(&*high->pool, &hf), FTN_OK);
    EXPECT_NEAR(hf.height[100], 1000.3, 1e-3);
    EXPECT_EQ(hf.ground[100], 1000.0);
    EXPECT_EQ(hf.level, 1000.3);
}

// A state saved before the heights had a datum holds them as z's (and no
// datum after them): it resumes as the same water above the datum.
TEST(PoolModule, AStateOfHeightsAsZsResumesAboveTheDatum) {
    PoolSetup f;
    basin(f);
    f.set("level", 1000.3);
    f.set("ground", 1000.0);
    auto w = make(f);
    const Grid& g = w->params().grid;
    std::vector<double> h(g.cells());
    for (size_t c = 0; c < h.size(); ++c) h[c] = 1000.3 + 0.01 * std::sin(3.0 * g.x(c % g.nx));
    w->set_height(h.data(), h.size());
    for (int s = 0; s < 20; ++s) w.step();
    const Solver& sv = w->solver();
    std::vector<unsigned char> bytes;
    ftn_state_writer sw{sizeof sw, &bytes, [](void* ctx, const void* data, size_t n) {
                            auto& b = *static_cast<std::vector<unsigned char>*>(ctx);
                            const size_t at = b.size();
                            b.resize(at + n);
                            std::memcpy(b.data() + at, data, n);
                        }};
    sdk::StateWriter out(&sw);
    const size_t n = g.cells();
    std::vector<double> hz(n), hpz(n), qx(sv.flow_x(), sv.flow_x() + n), qy(sv.flow_y(), sv.flow_y() + n);
    for (size_t c = 0; c < n; ++c) hz[c] = sv.height()[c] + sv.datum(), hpz[c] = sv.height_prev()[c] + sv.datum();
    out.array(hz.data(), n), out.array(hpz.data(), n), out.array(qx.data(), n), out.array(qy.data(), n);
    out.value(sv.limited());
    for (double v : {w->absorbed(), w->drained(), w->splashed(), w->overflowed()}) out.value(v);
    out.array(static_cast<const double*>(nullptr), 0), out.array(static_cast<const double*>(nullptr), 0);
    auto resumed = make(f);
    sdk::StateReader in(bytes.data(), bytes.size());
    resumed->load_state(in);
    in.finish();
    const double held = w->field_mass().held;
    EXPECT_NEAR(resumed->field_mass().held, held, 1e-12 * held);
    for (size_t c = 0; c < n; ++c) ASSERT_NEAR(resumed->solver().height()[c], sv.height()[c], 1e-12) << c;
    // Saved now, the datum follows, and the heights come back bit for bit.
    bytes.clear();
    w->save_state(out);
    auto again = make(f);
    sdk::StateReader in2(bytes.data(), bytes.size());
    again->load_state(in2);
    in2.finish();
    for (size_t c = 0; c < n; ++c) ASSERT_EQ(again->solver().height()[c], sv.height()[c]) << c;
}

TEST(PoolModule, AClaimTakesWhatAnEarlierClaimRaisedTheSurfaceOver) {
    // A small basin (4 x 4 nodes, 0.5 m cells: the claim's test of the
    // highest surface is on, 2 particles * 8 >= 16 nodes), 0.1 m of water. A
    // 20 kg drop at rest just under the surface raises its node's water by
    // about 8 cm (the impact kernel of 5 cm reaches that node alone); a
    // second drop at the same place 5 cm above the old surface is then under
    // the new one: taken, by the same claim.
    PoolSetup f;
    f.set("origin", std::vector<double>{0, 0});
    f.set("size", std::vector<double>{1.5, 1.5});
    f.set("resolution", std::vector<double>{4, 4});
    f.set("level", 0.1);
    auto w = make(f);
    const Grid& g = w->params().grid;
    const size_t node = *g.cell_at(0.5, 0.5);
    const double h0 = w->solver().height()[node];
    Candidates c;
    c.add({0.5, 0.5, 0.09}, {0, 0, 0}, 20.0);
    c.add({0.5, 0.5, 0.15}, {0, 0, 0}, 0.001);
    c.prev[5] = 0.15;
    std::vector<uint32_t> claims(2, 0);
    sdk::Particles ps(c.get());
    EXPECT_EQ(w->claim(claim_info(), ps, claims.data()), 2u);
    EXPECT_EQ(claims, (std::vector<uint32_t>{1, 1}));
    EXPECT_GT(w->solver().height()[node], h0 + 0.07);
}

TEST(PoolModule, MassLeavesOnlyThroughTheDrain) {
    for (bool by_level : {false, true}) {
        PoolSetup f;
        basin(f);
        f.set("drain.region", std::vector<std::array<double, 2>>{{1.8, 0}, {2.1, 1.1}});
        if (by_level)
            f.set("drain.level", 0.28);
        else
            f.set("drain.rate", 0.01);
        auto w = make(f);
        const double held0 = w->field_mass().held;
        double in = 0;
        for (uint64_t k = 0; k < 400; ++k) {
            if (k % 20 == 0) {  // water keeps falling in at the far end
                Candidates c;
                c.add({0.2, 0.5, 0.0}, {0, 0, -2}, 0.05);
                std::vector<uint32_t> claims(1, 0);
                sdk::Particles ps(c.get());
                in += 0.05 * static_cast<double>(w->claim(claim_info(), ps, claims.data()));
            }
            w.step();
        }
        ftn_field_mass m = w->field_mass();
        EXPECT_GT(m.drained, 1.0);
        EXPECT_NEAR(m.held + m.drained, held0 + in, 1e-11 * held0) << (by_level ? "level" : "rate");
        if (by_level) {
            const Grid& g = w->params().grid;
            EXPECT_LE(w->solver().height()[*g.cell_at(1.9, 0.5)], 0.28 + 1e-12);
        }
    }
}

// A pool 1 m square, 2 cm cells, 0.2 m deep, with a 10 cm bump 4 cm wide:
// it collapses and throws up a ring steep enough for drops to leave.
void splash_pool(PoolSetup& f) {
    f.set("origin", std::vector<double>{0, 0});
    f.set("size", std::vector<double>{1, 1});
    f.set("resolution", std::vector<double>{51, 51});
    f.set("level", 0.2);
    f.set("splash.particle_mass", 1e-5);
}
void set_bump(PoolModule& w) {
    const Grid& g = w.params().grid;
    std::vector<double> h(g.cells());
    for (size_t c = 0; c < h.size(); ++c) {
        double x = g.x(c % g.nx) - 0.5, y = g.y(c / g.nx) - 0.5;
        h[c] = 0.2 + 0.1 * std::exp(-(x * x + y * y) / (2 * 0.04 * 0.04));
    }
    w.set_height(h.data(), h.size());
}

// Splashes take their mass from the water, and an unwired port keeps it.
TEST(PoolModule, SplashesConserveMass) {
    for (bool wired : {true, false}) {
        PoolSetup f;
        splash_pool(f);
        if (wired) f.connect(PoolModule::kSplash);
        auto w = make(f);
        set_bump(*w);
        const double held0 = w->field_mass().held;
        for (uint64_t k = 0; k < 60; ++k) w.step();
        double out = w.spawned_mass(PoolModule::kSplash);
        EXPECT_NEAR(w->field_mass().held + out, held0, 1e-12 * held0);
        EXPECT_NEAR(out, w->splashed(), 1e-15);
        if (wired) {
            ASSERT_FALSE(w.spawned.empty());
            const double r = std::cbrt(3 * 1e-5 / (4 * M_PI * 1000));  // the drop's radius
            for (const testing::Spawned& s : w.spawned)
                for (size_t k = 0; k < s.mass.size(); ++k) {
                    EXPECT_DOUBLE_EQ(s.mass[k], 1e-5);
                    // Its ballistic rise clears its own diameter.
                    EXPECT_GE(s.velocity[3 * k + 2] * s.velocity[3 * k + 2] / (2 * 9.81), 2 * r);
                }
        } else {
            EXPECT_TRUE(w.spawned.empty());
            EXPECT_EQ(w->splashed(), 0.0);
        }
    }
}

// No energy from nowhere: two identical pools step in lockstep, one sheds
// drops and the other (port unwired) does not. In each step where drops
// leave, the first pool's field energy falls below the second's by at least
// the drops' mechanical energy (kinetic plus m g z, heights from the same
// z = 0 as the field's), so at least by their kinetic energy.
TEST(PoolModule, SplashDropsTakeTheirEnergyFromTheField) {
    PoolSetup fa, fb;
    splash_pool(fa);
    splash_pool(fb);
    fb.connect(PoolModule::kSplash);
    auto a = make(fa), b = make(fb);
    set_bump(*a);
    set_bump(*b);
    size_t checked = 0;
    for (uint64_t k = 0; k < 60 && checked == 0; ++k) {
        const size_t before = b.spawned.size();
        a.step();
        b.step();
        if (b.spawned.size() == before) {
            ASSERT_EQ(a->solver().energy(1000), b->solver().energy(1000));  // still the same pool
            continue;
        }
        double kinetic = 0, potential = 0;
        for (size_t s = before; s < b.spawned.size(); ++s) {
            const testing::Spawned& d = b.spawned[s];
            for (size_t p = 0; p < d.mass.size(); ++p) {
                const double* v = &d.velocity[3 * p];
                kinetic += 0.5 * d.mass[p] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
                potential += d.mass[p] * 9.81 * d.position[3 * p + 2];
                ++checked;
            }
        }
        const double lost = a->solver().energy(1000) - b->solver().energy(1000);
        EXPECT_GT(kinetic, 0.0);
        EXPECT_GE(lost, (kinetic + potential) * (1 - 1e-9)) << "kinetic " << kinetic << " J, potential " << potential;
        EXPECT_GE(lost, kinetic);
        std::printf("splash: %zu drops carry %.4g J kinetic + %.4g J potential; the field lost %.4g J\n", checked,
                    kinetic, potential, lost);
    }
    EXPECT_GT(checked, 0u);
}

// Old scenes' per-step damping is read as the rate with the same decay at
// the scene's dt, and the warning names that rate.
TEST(PoolModule, PerStepDampingWarnsWithTheEquivalentRate) {
    PoolSetup f;
    basin(f);
    f.set("damping", 0.02);
    auto w = make(f);
    const double rate = -std::log(0.98) / kDt;
    EXPECT_NEAR(w->params().damping_rate, rate, 1e-12 * rate);
    ASSERT_EQ(w.log().size(), 1u);
    EXPECT_NE(w.log()[0].find("damping_rate: 4.04054"), std::string::npos) << w.log()[0];
    EXPECT_NE(w.log()[0].find(testing::location_of(f, "damping") + ": "), std::string::npos) << w.log()[0];
}

// A steady stream of drops (1e-4 kg at 3 m/s, 20 a step over a 10 cm disk)
// into a pool 1 m square and 0.2 m deep, damping_rate 2/s: the mean wave
// energy over the last second of two is the same on 2 cm and 1 cm cells
// within 10%, because the impact kernel has a size in metres. The drops fall
// at the same places on both grids.
TEST(PoolModule, ImpactWaveEnergyDoesNotDependOnTheCells) {
    auto energy = [](size_t nodes) {
        PoolSetup f;
        f.set("origin", std::vector<double>{0, 0});
        f.set("size", std::vector<double>{1, 1});
        f.set("resolution", std::vector<double>{double(nodes), double(nodes)});
        f.set("level", 0.2);
        f.set("damping_rate", 2.0);
        auto w = make(f);
        uint64_t state = 12345;
        auto uniform = [&] {
            state = state * 6364136223846793005ull + 1442695040888963407ull;
            return static_cast<double>(state >> 11) * 0x1.0p-53;
        };
        double sum = 0;
        int samples = 0;
        const int steps = static_cast<int>(std::lround(2.0 / kDt));
        for (int k = 0; k < steps; ++k) {
            Candidates c;
            for (int d = 0; d < 20; ++d) {
                double r = 0.1 * std::sqrt(uniform()), phi = 2 * M_PI * uniform();
                c.add({0.5 + r * std::cos(phi), 0.5 + r * std::sin(phi), 0.19}, {0, 0, -3}, 1e-4);
            }
            std::vector<uint32_t> claims(20, 0);
            sdk::Particles ps(c.get());
            EXPECT_EQ(w->claim(claim_info(), ps, claims.data()), 20u);
            w.step();
            if (k >= steps / 2) sum += w->solver().wave_energy(1000), ++samples;
        }
        return sum / samples;
    };
    const double coarse = energy(51), fine = energy(101);
    std::printf("impact stream: mean wave energy %.5g J on 2 cm cells, %.5g J on 1 cm\n", coarse, fine);
    EXPECT_NEAR(coarse / fine, 1.0, 0.10);
    EXPECT_GT(fine, 0.0);
}

// Water above the rim of a film mesh just outside the mask spills onto
// that mesh as a weir's sheet, and the mass is what the water lost.
TEST(PoolModule, OverflowHandsWaterAboveTheRimToTheFilm) {
    PoolSetup f;
    basin(f);
    f.set("mask", std::vector<std::array<double, 2>>{{-0.01, -0.01}, {1.51, 1.01}});  // x <= 1.5
    f.add_mesh(fountain::testing::quad_mesh("channel", 1.52, 0.3, 2.0, 0.7, 0.29));         // rim 1 cm under the level
    f.connect(PoolModule::kOverflow);
    auto w = make(f, {"channel"});
    ASSERT_EQ(w.log().size(), 1u);  // the rim below the still level is reported
    EXPECT_NE(w.log()[0].find("the lowest rim the water spills over (z = 0.29 m) lies below the still-water level"),
              std::string::npos) << w.log()[0];
    const double held0 = w->field_mass().held;
    for (uint64_t k = 0; k < 50; ++k) w.step();
    double out = w.spawned_mass(PoolModule::kOverflow);
    EXPECT_GT(out, 0.0);
    EXPECT_NEAR(w->field_mass().held + out, held0, 1e-11 * held0);
    const testing::Spawned& s = w.spawned.front();
    for (size_t k = 0; k < s.mass.size(); ++k) {
        EXPECT_NEAR(s.position[3 * k], 1.55, 1e-12);  // along the mask's edge, half a cell out: on the channel
        EXPECT_DOUBLE_EQ(s.position[3 * k + 2], 0.29);
        EXPECT_GE(s.position[3 * k + 1], 0.275 - 1e-12);
        EXPECT_LE(s.position[3 * k + 1], 0.725 + 1e-12);
        EXPECT_GT(s.velocity[3 * k], 0.0);  // leaving over the rim, not at rest on it
        EXPECT_DOUBLE_EQ(s.mass[k], 0.001);
    }
}

// A level typed far above the rim floods the channel: the host refuses the
// particles once its stores would outgrow the memory (here a limit of 200),
// and the step fails with the pool's error, before anything runs out.
TEST(PoolModule, AFloodOverTheRimStopsWithAnErrorNotTheMemory) {
    PoolSetup f;
    basin(f);
    f.set("level", 2.9);  // 2.9 m of water in a bowl whose rim stands at 0.29 m
    f.set("mask", std::vector<std::array<double, 2>>{{-0.01, -0.01}, {1.51, 1.01}});
    f.add_mesh(fountain::testing::quad_mesh("channel", 1.52, 0.3, 2.0, 0.7, 0.29));
    f.connect(PoolModule::kOverflow);
    f.max_particles = 200;
    auto w = make(f, {"channel"});
    try {
        w.step();
        ADD_FAILURE() << "the flood was taken";
    } catch (const std::exception& e) {
        EXPECT_NE(std::string(e.what()).find("overflow particles (more particles than this machine's memory holds"),
                  std::string::npos)
            << e.what();
    }
}

TEST(PoolModule, GeometryGroundAndMask) {
    PoolSetup f;
    basin(f);
    // Floor: a box whose top is at z = 0.1 under x in [0.5, 1.5]; mask the same.
    f.add_mesh(fountain::testing::box_mesh("floor", Eigen::Vector3d(0.5, -0.5, -1), Eigen::Vector3d(1.5, 1.5, 0.1)));
    f.set("ground", std::string("floor"));
    f.set("mask", std::string("floor"));
    auto w = make(f);
    const Grid& g = w->params().grid;
    size_t inside = *g.cell_at(1.0, 0.5), outside = *g.cell_at(0.2, 0.5);
    EXPECT_EQ(w->solver().mask()[inside], 1);
    EXPECT_EQ(w->solver().mask()[outside], 0);
    EXPECT_DOUBLE_EQ(w->solver().ground()[inside], 0.1);
    EXPECT_NEAR(w->field_mass().held, 1000 * 0.2 * 21 * 21 * g.cell_area(), 1e-9);
    f.set("mask", std::string("nothing"));
    EXPECT_NE(error_of(f).find("unknown geometry 'nothing'"), std::string::npos);
}

TEST(PoolModule, HeightfieldCapabilityThroughTheAbi) {
    PoolSetup f;
    basin(f);
    const ftn_module_desc* d = sdk::module_descriptor<PoolModule>();
    EXPECT_STREQ(d->id, "org.fountain.wave");
    EXPECT_STREQ(d->type, "wave");
    EXPECT_EQ(d->kind, static_cast<uint32_t>(FTN_MODULE_FIELD));
    ASSERT_EQ(d->port_count, 3u);
    EXPECT_STREQ(d->ports[0].name, "impact");
    EXPECT_EQ(d->ports[0].kind, static_cast<uint32_t>(FTN_PORT_ENTRY));
    EXPECT_STREQ(d->ports[0].default_peers, "fountain.film/1,fountain.drops/1");
    Pool pool(f);  // created by the host through the descriptor
    void* inst = pool.host().module().instance();
    char err[256] = "";
    auto* api = static_cast<const ftn_heightfield_api*>(d->get_capability(inst, FTN_CAP_HEIGHTFIELD));
    ASSERT_NE(api, nullptr);
    EXPECT_EQ(d->get_capability(inst, "fountain.heightfield/2"), nullptr);
    ftn_heightfield hf{};
    hf.struct_size = sizeof hf;
    ASSERT_EQ(api->get(inst, &hf), FTN_OK);
    EXPECT_EQ(hf.nx, 41u);
    EXPECT_EQ(hf.ny, 21u);
    EXPECT_DOUBLE_EQ(hf.dx, 0.05);
    EXPECT_DOUBLE_EQ(hf.height[5], 0.3);
    std::vector<double> h(41 * 21, 0.32);
    ASSERT_EQ(api->set_height(inst, h.data(), h.size(), err, sizeof err), FTN_OK) << err;
    ASSERT_NO_THROW(pool.step());  // the host steps it through the descriptor
    ASSERT_EQ(api->get(inst, &hf), FTN_OK);
    EXPECT_NEAR(hf.height[100], 0.32, 1e-14);  // set at rest: still water stays
    ftn_field_mass m{};
    m.struct_size = sizeof m;
    ASSERT_EQ(d->field_mass(inst, &m), FTN_OK);
    EXPECT_NEAR(m.held, 1000 * 0.32 * 41 * 21 * 0.05 * 0.05, 1e-9);
    h[3] = -1;
    EXPECT_EQ(api->set_height(inst, h.data(), h.size(), err, sizeof err), FTN_ERROR);
    EXPECT_NE(std::string(err).find("node (i=3, j=0) height -1 is below the ground 0 (negative depth)"),
              std::string::npos) << err;
    EXPECT_EQ(api->set_height(inst, h.data(), 7, err, sizeof err), FTN_ERROR);
    EXPECT_NE(std::string(err).find("needs 21 x 41 = 861 heights, got 7"), std::string::npos) << err;
}

TEST(PoolModule, PluginFileExportsTheEntry) {
    void* lib = dlopen(WAVE_PLUGIN_PATH, RTLD_NOW | RTLD_LOCAL);
    ASSERT_NE(lib, nullptr) << dlerror();
    auto* entry = static_cast<const ftn_plugin_entry*>(dlsym(lib, FTN_ENTRY_SYMBOL));
    ASSERT_NE(entry, nullptr);
    EXPECT_EQ(entry->abi.major, static_cast<uint32_t>(FTN_ABI_MAJOR));
    ASSERT_EQ(entry->module_count, 1u);
    EXPECT_STREQ(entry->modules[0]->id, "org.fountain.wave");
    dlclose(lib);
}

TEST(PoolModule, ConfigurationErrorsAreClear) {
    auto expect = [](const std::function<void(PoolSetup&)>& change, const std::string& text) {
        PoolSetup f;
        basin(f);
        change(f);
        std::string e = error_of(f);
        EXPECT_NE(e.find(text), std::string::npos) << "got: " << e;
        EXPECT_TRUE(testing::located_error(e)) << e;
    };
    expect([](PoolSetup& f) { f.set("resolution", std::vector<double>{0, 10}); },
           "'resolution' must be two whole numbers >= 2 (got 0");
    // The host's schema refuses what is not a whole number, and values out of
    // the declared range, before the module reads them.
    auto expect_schema = [](const std::function<void(PoolSetup&)>& change, const std::string& text) {
        PoolSetup f;
        basin(f);
        change(f);
        std::string e = error_of(f);
        EXPECT_TRUE(testing::located_error(e, text, "modules.basin.")) << e;
    };
    expect_schema([](PoolSetup& f) { f.set("resolution", std::vector<double>{10, 2.5}); },
                  "resolution[1]: expected a whole number, got '2.5'");
    expect([](PoolSetup& f) { f.set("resolution", std::vector<double>{100000, 100000}); },
           "asks for 100000 x 100000 nodes, which would need 429153 MiB; that is above max_cells = 16777216");
    expect([](PoolSetup& f) { f.set("size", std::vector<double>{0, 1}); }, "'size' must be positive in x and y");
    expect([](PoolSetup& f) { f.set("size", std::vector<double>{2, -1}); }, "dy = -0.05");
    // Cells too small for their area to be a double: every mass would be 0.
    expect([](PoolSetup& f) { f.set("size", std::vector<double>{1e-300, 1}); }, "whose area a double cannot hold");
    expect([](PoolSetup& f) { f.set("ground", 0.5); }, "'level' is below the flat ground");
    expect([](PoolSetup& f) { f.set("mask", std::vector<std::array<double, 2>>{{0, 0}, {1, 1}, {2, 2}}); },
           "'mask': the polygon has zero area");
    expect([](PoolSetup& f) { f.set("mask", std::vector<std::array<double, 2>>{{5, 5}, {6, 6}}); },
           "the mask leaves no node of the grid for water");
    expect([](PoolSetup& f) { f.set("drain.region", std::vector<std::array<double, 2>>{{0, 0}, {1, 1}}); },
           "'drain' needs exactly one of 'rate' (m/s) or 'level' (m)");
    expect([](PoolSetup& f) { f.set("drain.rate", 0.1); }, "'drain' has a rate or level but no 'region'");
    expect([](PoolSetup& f) { f.set("damping", 1.0); }, "'damping' must be in [0, 1)");
    expect_schema([](PoolSetup& f) { f.set("damping_rate", -1.0); }, "damping_rate: -1 is out of range [0, 1000000] 1/s");
    expect([](PoolSetup& f) { f.set("damping_rate", 2.0), f.set("damping", 0.1); },
           "'damping' and 'damping_rate' are both given");
    expect_schema([](PoolSetup& f) { f.set("impact.radius", 0.0); }, "impact.radius: 0 is out of range [1e-06, 1000] m");
    expect([](PoolSetup& f) { f.set("splash.threshold", -1.0); }, "'splash.threshold' must be >= 0 m/s");
    expect([](PoolSetup& f) { f.set("ground", std::string("missing")); }, "unknown geometry 'missing'");
    // Gravity along x: refused, not projected.
    PoolSetup f;
    basin(f);
    f.gravity = Eigen::Vector3d(-9.81, 0, 0);
    const std::string e = Pool::error(f);
    EXPECT_NE(e, "") << "sideways gravity accepted";
    EXPECT_NE(e.find("gravity must point along -z (got [-9.81, 0, 0])"), std::string::npos) << e;
}

}  // namespace
}  // namespace fountain::wave
