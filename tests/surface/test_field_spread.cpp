// The thickness field's vector spread (field_spread.hpp) gives the bits of
// one term at a time: rows of random runs of every length 1-40 with zero
// weights in them, some starting outside the thread's texels (left alone
// and reported), texel volumes from none to 2^46 quanta (a thousand 0.1 ml
// drops) and weights up to 2^14 /m^2, so that some products pass 2^52
// (where AVX2's rounding trick stops and the terms go one at a time),
// increases and decreases. Each kernel the CPU has (AVX2, AVX-512) is
// checked; a kernel the CPU lacks is skipped.
#include "field_spread.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace fountain::surface;

namespace {

void expect_baseline_bits(SpreadRow wide) {
    uint64_t key = 0;
    auto uniform = [&key] { return ftn_random_uniform(7, 0, key++, 0, 0); };
    size_t past_exact = 0;  // products at or above 2^52
    for (uint32_t len = 1; len <= 40; ++len)
        for (int trial = 0; trial < 50; ++trial) {
            // A row of 1-4 runs: the first of length len, with gaps between.
            const uint32_t runs = 1 + uint32_t(4 * uniform());
            std::vector<RowRun> run;
            std::vector<float> w;
            uint32_t at = 1;
            for (uint32_t s = 0; s < runs; ++s) {
                const uint32_t n = s == 0 ? len : 1 + uint32_t(12 * uniform());
                run.push_back({at, n});
                at += n + uint32_t(3 * uniform());
                for (uint32_t e = 0; e < n; ++e)
                    w.push_back(uniform() < 0.2 ? 0.0f : float(std::ldexp(uniform(), int(18 * uniform()) - 4)));
            }
            const double v = std::floor(std::ldexp(uniform(), int(47 * uniform())));
            const double was = std::floor(std::ldexp(uniform(), int(47 * uniform())));
            for (float x : w) past_exact += std::max(v, was) * double(x) >= 0x1p52;
            w.insert(w.end(), 3, 1000.0f);  // read past the last run, never used
            // The thread's texels: all, or from a point inside the row on;
            // up to the array's end or to the last run's end (where a
            // vector of its last terms would reach past them).
            const uint32_t lo = uniform() < 0.7 ? 0 : uint32_t(at * uniform());
            const uint32_t end = uniform() < 0.5 ? at + 2 : run.back().to + run.back().len;
            const uint32_t count = end > lo ? end - lo : 1;
            std::vector<int64_t> one(at + 2), vec(at + 2);
            for (uint32_t e = 0; e < at + 2; ++e) one[e] = vec[e] = int64_t(uniform() * 1e12);
            const bool out_one = spread_row_baseline(one.data(), run.data(), runs, w.data(), v, was, lo, count);
            const bool out_vec = wide(vec.data(), run.data(), runs, w.data(), v, was, lo, count);
            EXPECT_EQ(out_one, out_vec) << "len " << len << " trial " << trial;
            ASSERT_EQ(one, vec) << "len " << len << " trial " << trial;  // the texels beside the runs stay too
        }
    EXPECT_GT(past_exact, 100u);  // the one-at-a-time fall-back was taken
}

}  // namespace

TEST(FieldSpread, AVX2RowsGiveTheBitsOfOneTermAtATime) {
    const SpreadRow wide = spread_row_avx2();
    if (!wide) GTEST_SKIP() << "no AVX2 on this CPU or build";
    expect_baseline_bits(wide);
}

TEST(FieldSpread, AVX512RowsGiveTheBitsOfOneTermAtATime) {
    const SpreadRow wide = spread_row_avx512();
    if (!wide) GTEST_SKIP() << "no AVX-512 on this CPU or build";
    expect_baseline_bits(wide);
}

TEST(FieldSpread, TheBaselineLeavesRunsOutsideTheThreadsTexels) {
    // Two runs; the thread writes texels [4, 10): the first run (at 1) is
    // left and reported, the second (at 5) added.
    const RowRun run[2] = {{1, 2}, {5, 3}};
    const float w[5] = {1.0f, 2.0f, 0.5f, 0.25f, 4.0f};
    std::vector<int64_t> to(10, 0);
    EXPECT_TRUE(spread_row_baseline(to.data(), run, 2, w, 8.0, 0.0, 4, 6));
    EXPECT_EQ(to, (std::vector<int64_t>{0, 0, 0, 0, 0, 4, 2, 32, 0, 0}));
    EXPECT_FALSE(spread_row_baseline(to.data(), run + 1, 1, w + 2, 0.0, 8.0, 4, 6));
    EXPECT_EQ(to, std::vector<int64_t>(10, 0));
}
