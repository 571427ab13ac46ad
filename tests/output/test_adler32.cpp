// output::adler32 against zlib's adler32: every length up to a few blocks,
// runs past the modulo's reach, all-0xff bytes (the largest sums) and a
// checksum carried on from one piece to the next.
#include "output/adler32.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <random>
#include <vector>

using fountain::output::adler32;

TEST(Adler32, MatchesZlib) {
    std::mt19937 rng(3);
    std::vector<uint8_t> data(40000);
    for (auto& d : data) d = uint8_t(rng());
    for (size_t n = 0; n <= 100; ++n)
        EXPECT_EQ(adler32(1, data.data(), n), ::adler32(1, data.data(), uInt(n))) << n;
    for (size_t n : {5551, 5552, 5553, 11104, 11120, 20000, 40000})
        EXPECT_EQ(adler32(1, data.data(), n), ::adler32(1, data.data(), uInt(n))) << n;
    const std::vector<uint8_t> ones(30000, 0xff);
    EXPECT_EQ(adler32(1, ones.data(), ones.size()), ::adler32(1, ones.data(), uInt(ones.size())));
    uint32_t mine = 1;
    uLong theirs = 1;
    for (size_t at = 0, piece = 1; at < data.size(); at += piece, piece = piece * 3 % 7001 + 1) {
        const size_t n = std::min(piece, data.size() - at);
        mine = adler32(mine, data.data() + at, n);
        theirs = ::adler32(theirs, data.data() + at, uInt(n));
        ASSERT_EQ(mine, theirs) << at;
    }
}
