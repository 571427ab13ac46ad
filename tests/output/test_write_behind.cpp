#include "output/write_behind.hpp"

#include "output/safe_file.hpp"
#include "output_test_util.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

using namespace fountain::output;
using fountain::test::TempDir;

namespace {

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Bytes that differ from one position to the next (a dropped page read back
// wrong would show).
std::string pattern(size_t bytes, unsigned seed) {
    std::string s(bytes, '\0');
    for (size_t i = 0; i < bytes; ++i) s[i] = char((i * 2654435761u + seed) >> 11);
    return s;
}

std::filesystem::path written(const std::filesystem::path& path, const std::string& bytes) {
    SafeFile f(path);
    f.write(bytes);
    f.commit();
    return path;
}

size_t open_descriptors() {
    size_t n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
    return n;
}

}  // namespace

TEST(WriteBehind, LargeFilesKeepTheirBytesAndOnlyTheLastFewStayOpen) {
    TempDir dir;
    const size_t before = open_descriptors();
    std::vector<std::string> contents;
    {
        WriteBehind behind;
        for (unsigned n = 0; n < WriteBehind::kPending + 3; ++n) {
            contents.push_back(pattern(WriteBehind::kMinBytes + 4097 * n, n));
            behind.add(written(dir.path() / ("f" + std::to_string(n)), contents.back()));
            EXPECT_EQ(behind.pending(), std::min<size_t>(n + 1, WriteBehind::kPending));
        }
        EXPECT_EQ(open_descriptors(), before + WriteBehind::kPending);
        for (unsigned n = 0; n < contents.size(); ++n)
            EXPECT_EQ(slurp(dir.path() / ("f" + std::to_string(n))), contents[n]) << n;
    }
    EXPECT_EQ(open_descriptors(), before);  // all closed with it
    for (unsigned n = 0; n < contents.size(); ++n)
        EXPECT_EQ(slurp(dir.path() / ("f" + std::to_string(n))), contents[n]) << n;
}

TEST(WriteBehind, SmallMissingAndNonRegularFilesAreLeftAlone) {
    TempDir dir;
    WriteBehind behind;
    const std::string small = pattern(WriteBehind::kMinBytes - 1, 7);
    behind.add(written(dir.path() / "small", small));
    behind.add(dir.path() / "missing");
    behind.add(dir.path());
    EXPECT_EQ(behind.pending(), 0u);
    EXPECT_EQ(slurp(dir.path() / "small"), small);
}
