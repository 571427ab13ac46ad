// Roughness noise: deterministic per seed, zero on the lattice, smooth
// (small steps give small changes), bounded, and without a mean drift.
#include "gradient_noise.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>

#include <cstring>
#include <limits>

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

// The step's form: a run of points through one Cell (most in the cell
// before them), lane 3 of the point any value.
__attribute__((target("avx2"))) Vector3d wide_run(const GradientNoise& n, const Vector3d& p, double lane3,
                                                  GradientNoise::Cell& cell) {
    return n.eval_lanes(fountain::surface::lanes::Wide{p.x(), p.y(), p.z(), lane3}, cell);
}

bool same_bits(const Vector3d& a, const Vector3d& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0; }

}  // namespace

TEST(GradientNoise, WideLanesThroughOneCellGiveTheSameBits) {
    if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this CPU";
    GradientNoise n(7);
    GradientNoise::Cell cell;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    Vector3d p(0.3, -0.2, 5.1);
    for (int i = 0; i < 100000; ++i) {
        // Small steps (the same cell mostly), jumps, cells 256 apart (the
        // same X, Y, Z), signed zeros, lattice points, huge and tiny values.
        const double r = ftn_random_uniform(4, 0, i, 0, 0);
        if (r < 0.7) p += 0.05 * Vector3d(ftn_random_uniform(4, 0, i, 0, 1) - 0.5, ftn_random_uniform(4, 0, i, 0, 2) - 0.5,
                                         ftn_random_uniform(4, 0, i, 0, 3) - 0.5);
        else if (r < 0.8) p += Vector3d(256, 0, -512);
        else if (r < 0.85) p = Vector3d(-0.0, 0.0, -1e-300);
        else if (r < 0.9) p = p.array().round();
        else if (r < 0.92) p = Vector3d(1e15 * r, -3e9, 1e-310);
        else p = Vector3d(60 * ftn_random_uniform(4, 0, i, 0, 4) - 30, 60 * ftn_random_uniform(4, 0, i, 0, 5) - 30,
                          60 * ftn_random_uniform(4, 0, i, 0, 6) - 30);
        const double lane3 = i % 3 == 0 ? nan : i % 3 == 1 ? 1e300 : -7.5;
        ASSERT_TRUE(same_bits(wide_run(n, p, lane3, cell), n(p))) << p.transpose();
    }
}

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
