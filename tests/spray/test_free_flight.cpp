// FreeFlight: the vectorised drag-free flight gives Flight's bits, flags the
// particles that need the full path and those that had not moved, and its
// SSE2, AVX and portable paths agree.
#include "free_flight.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

using namespace fountain::spray;

namespace {

struct Flown {
    std::vector<double> x, v, prev, v_old;
    std::vector<uint8_t> flag, still, kept;
};

constexpr uint32_t kAsleepBits = 3u << 30;  // the words' bits of a drop asleep (as the stepper's)

// prev0: the previous positions before the flight; contact: the contact
// words (empty: none).
Flown fly(FreeFlight::Kernel kernel, const std::vector<double>& x0, const std::vector<double>& v0,
          const std::vector<double>& mass, const std::vector<double>& prev0,
          const std::vector<uint32_t>& contact = {}) {
    const FreeFlight f(Vec3(0.1, -0.2, -9.81), 0.01, Vec3(-1, -1, -1), Vec3(1, 1, 0.5), Vec3(-5, -5, -5),
                       Vec3(5, 5, 5), kernel, kAsleepBits);
    Flown r{x0, v0, prev0, std::vector<double>(x0.size()), std::vector<uint8_t>(mass.size() / 4),
            std::vector<uint8_t>(mass.size() / 4), std::vector<uint8_t>(mass.size() / 4, 0xFF)};
    for (size_t i = 0; i < mass.size(); i += FreeFlight::kChunk)
        f.fly(std::min(FreeFlight::kChunk, mass.size() - i), r.x.data() + 3 * i, r.v.data() + 3 * i,
              r.prev.data() + 3 * i, r.v_old.data() + 3 * i, mass.data() + i, r.flag.data() + i / 4,
              r.still.data() + i / 4, contact.empty() ? nullptr : contact.data() + i, r.kept.data() + i / 4);
    return r;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The widest kernel the CPU has, and the portable one other CPUs get, give
// the SSE2 kernel's bits and flags.
void expect_kernels_agree(const Flown& sse, const std::vector<double>& x, const std::vector<double>& v,
                          const std::vector<double>& m, const std::vector<double>& prev,
                          const std::vector<uint32_t>& contact = {}) {
    for (FreeFlight::Kernel k : {FreeFlight::Kernel::Widest, FreeFlight::Kernel::Portable}) {
        const Flown other = fly(k, x, v, m, prev, contact);
        EXPECT_TRUE(same_bits(sse.x, other.x) && same_bits(sse.v, other.v) && same_bits(sse.prev, other.prev) &&
                    same_bits(sse.v_old, other.v_old))
            << int(k);
        EXPECT_EQ(sse.flag, other.flag) << int(k);
        EXPECT_EQ(sse.still, other.still) << int(k);
        EXPECT_EQ(sse.kept, other.kept) << int(k);
    }
}

}  // namespace

TEST(FreeFlight, MatchesFlightAndFlagsTheFullPath) {
    const size_t n = 4092;  // the last chunk ends in a group of four (the AVX-512 path's tail)
    std::vector<double> x(3 * n), v(3 * n), m(n, 1e-4);
    for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
            x[3 * i + k] = 12 * ftn_random_uniform(2, 0, i, 0, k) - 6;
            v[3 * i + k] = 40 * ftn_random_uniform(2, 0, i, 0, 3 + k) - 20;
        }
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    x[3 * 10 + 1] = nan, v[3 * 11 + 2] = inf, m[12] = nan, x[3 * 13] = -inf;
    // Unmoved (previous position equal to the position) for every third,
    // at rest for every fifth: both for every fifteenth (-0 is zero; a
    // position that is NaN never equals its previous one).
    std::vector<double> prev(3 * n);
    for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
            prev[3 * i + k] = i % 3 == 0 ? x[3 * i + k] : x[3 * i + k] + (k == int(i % 3) ? 1e-9 : 0.0);
            if (i % 5 == 0) v[3 * i + k] = i % 2 ? -0.0 : 0.0;
        }
    prev[3 * 30 + 1] = x[3 * 30 + 1] = nan;
    v[3 * 45 + 2] = 1e-300;
    const Flown sse = fly(FreeFlight::Kernel::Baseline, x, v, m, prev);
    for (size_t i = 0; i < n; ++i) {
        const Vec3 x0(x[3 * i], x[3 * i + 1], x[3 * i + 2]), v0(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        const Flight f(x0, v0, Vec3(0.1, -0.2, -9.81), Drag{});
        const Vec3 x1 = f.position(0.01), v1 = f.velocity(0.01);
        const bool flagged = sse.flag[i / 4] >> (i % 4) & 0x11;
        const bool near = (x0.cwiseMax(x1).array() >= Eigen::Array3d(-1, -1, -1)).all() &&
                          (x0.cwiseMin(x1).array() <= Eigen::Array3d(1, 1, 0.5)).all();
        const bool inside = (x1.array() >= -5).all() && (x1.array() <= 5).all();
        const bool finite = std::isfinite(x0.sum() + v0.sum() + m[i]);
        EXPECT_EQ(flagged, near || !inside || !finite) << "particle " << i;
        EXPECT_EQ(bool(sse.flag[i / 4] >> (4 + i % 4) & 1), !inside || !finite) << "particle " << i;
        EXPECT_EQ(bool(sse.still[i / 4] >> (i % 4) & 1), i % 15 == 0 && i != 30 && i != 45) << "particle " << i;
        if (!finite) continue;
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(sse.x[3 * i + k], x1[k]) << "particle " << i;  // the same bits as Flight
            EXPECT_EQ(sse.v[3 * i + k], v1[k]) << "particle " << i;
            EXPECT_EQ(sse.prev[3 * i + k], x0[k]);
            EXPECT_EQ(sse.v_old[3 * i + k], v0[k]);
        }
    }
    EXPECT_TRUE(sse.flag[10 / 4] >> (4 + 10 % 4) & 1);
    EXPECT_TRUE(sse.flag[12 / 4] >> (4 + 12 % 4) & 1);
    expect_kernels_agree(sse, x, v, m, prev);
    for (uint8_t k : sse.kept) EXPECT_EQ(k, 0);  // no contact words: none kept
}

// With contact words, an unmoved drop asleep on its face near the colliders
// is kept: left unwritten (the bits its undone flight would give), its near
// flag cleared. Unmoved to the bit only: -0 for 0 is left to the stepper.
TEST(FreeFlight, KeepsUnmovedAsleepDrops) {
    const size_t n = 4092;
    std::vector<double> x(3 * n), v(3 * n, 0.0), m(n, 1e-4);
    std::vector<uint32_t> contact(n);
    for (size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) x[3 * i + k] = (i % 7 == 0 ? 8 : 2.4) * ftn_random_uniform(6, 0, i, 0, k) - 1.2;
        if (i % 3 == 1) v[3 * i + 2] = 0.5;  // in flight
        if (i % 11 == 0) v[3 * i] = -0.0;
        // Asleep (supported and asleep), supported only, asleep only, none.
        const uint32_t words[4] = {kAsleepBits | uint32_t(i), 1u << 31 | uint32_t(i), 1u << 30, ~0u};
        contact[i] = words[i % 5 < 2 ? 0 : i % 4];
    }
    std::vector<double> prev = x;
    for (size_t i = 0; i < n; i += 13) prev[3 * i + 1] += 1e-9;  // moved
    prev[3 * 35] = -0.0, x[3 * 35] = 0.0;                          // unmoved, but not to the bit
    const Flown sse = fly(FreeFlight::Kernel::Baseline, x, v, m, prev, contact);
    const Flown plain = fly(FreeFlight::Kernel::Baseline, x, v, m, prev);
    size_t kept = 0;
    for (size_t i = 0; i < n; ++i) {
        const bool near = plain.flag[i / 4] >> (i % 4) & 1, out = plain.flag[i / 4] >> (4 + i % 4) & 1;
        const bool asleep = (contact[i] & kAsleepBits) == kAsleepBits && contact[i] != ~0u;
        const bool unmoved = i % 3 != 1 && i % 13 != 0 && i % 11 != 0 && i != 35;
        const bool keep = near && !out && asleep && unmoved;
        kept += keep;
        EXPECT_EQ(bool(sse.kept[i / 4] >> (i % 4) & 1), keep) << "particle " << i;
        EXPECT_EQ(bool(sse.flag[i / 4] >> (i % 4) & 1), near && !keep) << "particle " << i;
        EXPECT_EQ(sse.flag[i / 4] >> 4, plain.flag[i / 4] >> 4);
        EXPECT_EQ(sse.still[i / 4], plain.still[i / 4]);
        for (int k = 0; k < 3; ++k) {
            const size_t j = 3 * i + k;
            EXPECT_EQ(sse.x[j], keep ? x[j] : plain.x[j]) << "particle " << i;
            EXPECT_TRUE(same_bits({sse.v[j]}, {keep ? v[j] : plain.v[j]})) << "particle " << i;
            EXPECT_TRUE(same_bits({sse.prev[j]}, {keep ? prev[j] : plain.prev[j]})) << "particle " << i;
            EXPECT_TRUE(same_bits({sse.v_old[j]}, {plain.v_old[j]}));
        }
    }
    EXPECT_GT(kept, n / 10);
    EXPECT_LT(kept, n / 2);
    expect_kernels_agree(sse, x, v, m, prev, contact);
}
