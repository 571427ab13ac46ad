// Host-owned particle storage: defaults, removal order, and old buffers
// kept alive while someone holds them.
#include "sim/particle_store.hpp"

#include <fountain/running_sum.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace fountain;

namespace {

TEST(ParticleStore, AppendFillsDefaultsAndRemoveKeepsTheRest) {
    ftn_channel_desc tri{sizeof(ftn_channel_desc), "triangle", FTN_U32, 1, 4294967295.0, ""};
    ParticleStore s({tri});
    size_t first = s.append(5);
    EXPECT_EQ(first, 0u);
    const auto* t = static_cast<const uint32_t*>(s.data(s.find("triangle")));
    EXPECT_EQ(t[4], 4294967295u);
    for (size_t i = 0; i < 5; ++i) {
        s.mass()[i] = double(i);
        s.id()[i] = 10 + i;
    }
    s.remove({1, 3});
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(s.id()[0], 10u);
    EXPECT_EQ(s.id()[1], 14u);  // the last particle filled the first hole
    EXPECT_EQ(s.id()[2], 12u);
    EXPECT_DOUBLE_EQ(s.total_mass(), 0 + 2 + 4);
}

// The store's mass is its particles' to the last bit or two, however many:
// 300,000 drops of 0.1 g, against their product in long double (exact to
// 2^-64 of it). Summed plainly, one after the other, they come out hundreds
// of roundings off: a drift the ledger would show as imbalance.
TEST(ParticleStore, TotalMassCarriesItsRounding) {
    ParticleStore s;
    const size_t n = 300000;
    s.append(n);
    double plain = 0;
    for (size_t i = 0; i < n; ++i) s.mass()[i] = 1e-4, plain += 1e-4;
    const double exact = static_cast<double>(static_cast<long double>(1e-4) * n);
    const double ulp = std::nextafter(exact, 1e9) - exact;
    EXPECT_LE(std::abs(s.total_mass() - exact), ulp);
    EXPECT_GT(std::abs(plain - exact), 100 * ulp);  // what it was
}

// Ten million drops of 0.2 g: a running sum keeps to the exact 2000 kg; a
// plain one falls 3.6e-7 kg (1.8e-10) short, a drift that grows with the
// count of drops.
TEST(RunningSum, TenMillionDropsAddUpToTheirTotal) {
    RunningSum r;
    double plain = 0;
    for (int i = 0; i < 10000000; ++i) r.add(2e-4), plain += 2e-4;
    const double exact = static_cast<double>(static_cast<long double>(2e-4) * 10000000);
    EXPECT_LE(std::abs(r.value() - exact), std::nextafter(exact, 1e9) - exact);
    EXPECT_GT(std::abs(plain - exact) / exact, 1e-10);
}

TEST(ParticleStore, GrowingKeepsOldBuffersAliveForHolders) {
    ParticleStore s;
    s.append(10);
    for (size_t i = 0; i < 10; ++i) s.mass()[i] = 1.5;
    std::shared_ptr<std::byte[]> held = s.buffer(ParticleStore::Mass);
    s.append(100000);  // reallocates
    EXPECT_NE(held.get(), s.buffer(ParticleStore::Mass).get());
    const double* old = reinterpret_cast<const double*>(held.get());
    EXPECT_DOUBLE_EQ(old[9], 1.5);  // still readable
    EXPECT_DOUBLE_EQ(s.mass()[9], 1.5);
}

TEST(ParticleStore, RejectsBadChannels) {
    ftn_channel_desc bad{sizeof(ftn_channel_desc), "x", FTN_F64, 9, 0, ""};
    EXPECT_THROW(ParticleStore({bad}), std::invalid_argument);
    ftn_channel_desc clash{sizeof(ftn_channel_desc), "mass", FTN_F64, 1, 0, ""};
    EXPECT_THROW(ParticleStore({clash}), std::invalid_argument);
}

}  // namespace

namespace {

// remove(): holes take the last staying particles; the same indices always
// give the same order.
TEST(ParticleStore, RemoveFillsHolesFromTheEnd) {
    auto make = [] {
        ParticleStore s;
        s.append(8);
        for (size_t i = 0; i < 8; ++i) {
            s.id()[i] = i;
            s.mass()[i] = 1.0 + double(i);
        }
        return s;
    };
    auto ids = [](const ParticleStore& s) { return std::vector<uint64_t>(s.id(), s.id() + s.size()); };
    ParticleStore a = make();
    a.remove({1, 3, 7});
    EXPECT_EQ(ids(a), (std::vector<uint64_t>{0, 6, 2, 5, 4}));
    EXPECT_DOUBLE_EQ(a.mass()[1], 7.0);  // every channel moved with the id
    ParticleStore b = make();
    b.remove({0, 1, 2, 3, 4, 5, 6, 7});
    EXPECT_EQ(b.size(), 0u);
    ParticleStore c = make();
    c.remove({6, 7});
    EXPECT_EQ(ids(c), (std::vector<uint64_t>{0, 1, 2, 3, 4, 5}));
    ParticleStore d = make();
    d.remove({});
    EXPECT_EQ(d.size(), 8u);
    ParticleStore e = make();
    e.remove({0, 5, 6});
    EXPECT_EQ(ids(e), (std::vector<uint64_t>{7, 1, 2, 3, 4}));
}

}  // namespace
