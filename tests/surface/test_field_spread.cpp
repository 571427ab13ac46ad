// The thickness field's vector spread (field_spread.hpp) gives the bits of
// one term at a time: random runs of every length 1-40 with zero weights in
// them, texel volumes from none to 2^46 quanta (a thousand 0.1 ml drops)
// and weights up to 2^14 /m^2, increases and decreases. Skipped where the
// CPU has no AVX-512.
#include "field_spread.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace fountain::surface;

TEST(FieldSpread, VectorRunsGiveTheBitsOfOneTermAtATime) {
    const SpreadRun wide = spread_run_avx512();
    if (!wide) GTEST_SKIP() << "no AVX-512 on this CPU or build";
    uint64_t key = 0;
    auto uniform = [&key] { return ftn_random_uniform(7, 0, key++, 0, 0); };
    for (uint32_t len = 1; len <= 40; ++len)
        for (int trial = 0; trial < 50; ++trial) {
            std::vector<float> w(len);
            for (float& x : w) x = uniform() < 0.2 ? 0.0f : float(std::ldexp(uniform(), int(18 * uniform()) - 4));
            const double v = std::floor(std::ldexp(uniform(), int(47 * uniform())));
            const double was = std::floor(std::ldexp(uniform(), int(47 * uniform())));
            std::vector<int64_t> one(len + 2), eight(len + 2);
            for (uint32_t e = 0; e < len + 2; ++e) one[e] = eight[e] = int64_t(uniform() * 1e12);
            spread_run_baseline(one.data() + 1, w.data(), len, v, was);
            wide(eight.data() + 1, w.data(), len, v, was);
            ASSERT_EQ(one, eight) << "len " << len << " trial " << trial;  // the texels beside the run stay too
        }
}
