// Roughness noise: deterministic per seed, zero on the lattice, smooth
// (small steps give small changes), bounded, and without a mean drift.
#include "gradient_noise.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <iterator>

using fountain::surface::GradientNoise;
using Eigen::Vector3d;

TEST(GradientNoise, DeterministicAndSeeded) {
    GradientNoise a(1), b(1), c(2);
    Vector3d p(0.37, -1.21, 5.5);
    EXPECT_EQ(a(p), b(p));
    EXPECT_NE(a(p), c(p));
    EXPECT_EQ(a(Vector3d(3, -4, 7)), Vector3d::Zero());  // gradient noise vanishes on lattice points
}

TEST(GradientNoise, SmoothBoundedAndCentred) {
    GradientNoise n(42);
    Vector3d mean = Vector3d::Zero();
    double max_abs = 0, max_jump = 0;
    const int count = 20000;
    for (int i = 0; i < count; ++i) {
        Vector3d p(100 * ftn_random_uniform(1, 0, i, 0, 0), 100 * ftn_random_uniform(1, 0, i, 0, 1),
                   100 * ftn_random_uniform(1, 0, i, 0, 2));
        Vector3d v = n(p);
        mean += v;
        max_abs = std::max(max_abs, v.cwiseAbs().maxCoeff());
        max_jump = std::max(max_jump, (n(p + Vector3d(1e-4, 1e-4, 1e-4)) - v).norm());
    }
    mean /= count;
    EXPECT_LT(mean.norm(), 0.02);
    EXPECT_LE(max_abs, 1.5);
    EXPECT_LT(max_jump, 1e-3);  // gradient bounded: Lipschitz
}

namespace {

// The step evaluates the noise on AVX lanes where the CPU has AVX2: it must
// give the scalar-pair values bit for bit, so results match on every machine.
__attribute__((target("avx2"))) Vector3d wide(const GradientNoise& n, const Vector3d& p) {
    return n.eval<fountain::surface::lanes::Wide>(p);
}

}  // namespace

TEST(GradientNoise, WideLanesGiveTheSameBits) {
    if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
    GradientNoise n(7);
    for (int i = 0; i < 100000; ++i) {
        Vector3d p(60 * ftn_random_uniform(3, 0, i, 0, 0) - 30, 60 * ftn_random_uniform(3, 0, i, 0, 1) - 30,
                   60 * ftn_random_uniform(3, 0, i, 0, 2) - 30);
        if (i % 5 == 0) p = p.array().round();  // lattice points and cell faces
        ASSERT_EQ(wide(n, p), n(p)) << p.transpose();
    }
}

namespace {

// The bits of a double (so +0 and -0, which compare equal, are told apart).
uint64_t bits(double v) { return std::bit_cast<uint64_t>(v); }

}  // namespace

// The step evaluates the noise for 8 particles at once, one per AVX-512
// lane, where the CPU has it: each lane must give operator()'s values bit
// for bit (signed zeros included), also where the lattice index wraps
// (& 255) for negative and large coordinates, on lattice points and cell
// faces, and where q - floor(q) rounds to 1 (tiny negative q).
TEST(GradientNoise, BatchGivesTheSameBits) {
    GradientNoise n(11);
    if (!n.has_batch()) GTEST_SKIP() << "no AVX-512 on this CPU: batch() is operator() point by point";
    constexpr size_t L = GradientNoise::kLanes;
    const double scales[] = {1, 30, 300, 3e4, 3e9, 5e15, 3e18, 1e30};  // wraps, int32 and int64 range ends
    for (int round = 0; round < 40000; ++round) {
        double q[3][L], out[3][L];
        for (size_t k = 0; k < L; ++k)
            for (int a = 0; a < 3; ++a) {
                const uint64_t i = uint64_t(round) * L + k;
                const double s = scales[(i / 7 + size_t(a)) % std::size(scales)];
                double v = s * (2 * ftn_random_uniform(5, 0, i, 0, uint64_t(a)) - 1);
                switch ((i + size_t(a)) % 6) {
                    case 0: v = std::round(v); break;                              // lattice planes
                    case 1: v = std::round(v * 4) / 4; break;                      // cell halves and quarters
                    case 2: v = -1e-20 * ftn_random_uniform(5, 1, i, 0, uint64_t(a)); break;  // q - floor(q) = 1
                    default: break;
                }
                q[a][k] = v;
            }
        n.batch(q, out);
        for (size_t k = 0; k < L; ++k) {
            const Vector3d p(q[0][k], q[1][k], q[2][k]), v = n(p);
            for (int c = 0; c < 3; ++c) ASSERT_EQ(bits(out[c][k]), bits(v[c])) << "component " << c << " at " << p.transpose();
        }
    }
}
