#include "output/safe_file.hpp"

#include "output_test_util.hpp"

#include <gtest/gtest.h>

#include <fstream>

using namespace fountain::output;
using fountain::test::list_files;
using fountain::test::TempDir;

namespace {
std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
struct NoInjection {
    ~NoInjection() { inject_write_failure_after(SIZE_MAX); }
};
}  // namespace

TEST(SafeFile, CommitRenamesAndLeavesNoTemporary) {
    TempDir dir;
    const auto path = dir.path() / "a.txt";
    {
        SafeFile f(path);
        f.write("hello ");
        // Not under its final name until committed.
        EXPECT_FALSE(std::filesystem::exists(path));
        f.write("world");
        f.commit();
    }
    EXPECT_EQ(slurp(path), "hello world");
    EXPECT_EQ(list_files(dir.path()), std::vector<std::string>{"a.txt"});
}

TEST(SafeFile, WithoutCommitNothingRemains) {
    TempDir dir;
    { SafeFile f(dir.path() / "a.txt"); f.write("partial"); }
    EXPECT_TRUE(list_files(dir.path()).empty());
}

TEST(SafeFile, InjectedFailureThrowsAndLeavesNoFile) {
    TempDir dir;
    NoInjection reset;
    const auto path = dir.path() / "big.bin";
    std::vector<char> block(4096, 'x');
    SafeFile f(path);
    f.write(block.data(), block.size());
    inject_write_failure_after(1000);
    try {
        f.write(block.data(), block.size());
        FAIL() << "no error";
    } catch (const OutputError& e) {
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("No space left"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(list_files(dir.path()).empty());
}

TEST(SafeFile, ReplacesAnOldFileOnlyWhenComplete) {
    TempDir dir;
    NoInjection reset;
    const auto path = dir.path() / "a.txt";
    { SafeFile f(path); f.write("old"); f.commit(); }
    inject_write_failure_after(2);
    EXPECT_THROW({ SafeFile f(path); f.write("new content"); f.commit(); }, OutputError);
    EXPECT_EQ(slurp(path), "old");
}

TEST(SafeFile, UnwritableFolderIsAnError) {
    TempDir dir;
    const auto blocker = dir.path() / "not_a_folder";
    { std::ofstream(blocker) << "x"; }
    // A file where a folder should be: cannot be opened or created, even as root.
    EXPECT_THROW(SafeFile(blocker / "a.txt"), OutputError);
    try {
        ensure_directory(blocker / "sub");
        FAIL() << "no error";
    } catch (const OutputError& e) {
        EXPECT_NE(std::string(e.what()).find("not_a_folder"), std::string::npos) << e.what();
    }
}

TEST(SafeFile, ViaTempPathRenamesOrCleansUp) {
    TempDir dir;
    NoInjection reset;
    const auto path = dir.path() / "lib.dat";
    write_via_temp_path(path, [](const std::filesystem::path& t) { std::ofstream(t) << "data"; });
    EXPECT_EQ(slurp(path), "data");
    EXPECT_THROW(write_via_temp_path(dir.path() / "bad.dat",
                                     [](const std::filesystem::path& t) {
                                         std::ofstream(t) << "half";
                                         throw std::runtime_error("library failed");
                                     }),
                 OutputError);
    inject_write_failure_after(1);
    EXPECT_THROW(write_via_temp_path(dir.path() / "full.dat",
                                     [](const std::filesystem::path& t) { std::ofstream(t) << "data"; }),
                 OutputError);
    EXPECT_EQ(list_files(dir.path()), std::vector<std::string>{"lib.dat"});
}
