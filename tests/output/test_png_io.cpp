#include "output/png_io.hpp"

#include "output/safe_file.hpp"
#include "output_test_util.hpp"

#include <gtest/gtest.h>

using namespace fountain::output;
using fountain::test::list_files;
using fountain::test::TempDir;

TEST(PngIo, RoundTripsGreyAndRgb) {
    TempDir dir;
    for (int channels : {1, 3, 4}) {
        Image img(17, 5, channels);
        for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = uint8_t(i * 7 % 256);
        const auto path = dir.path() / ("img" + std::to_string(channels) + ".png");
        write_png(path, img);
        const Image back = read_png(path);
        EXPECT_EQ(back.width, 17);
        EXPECT_EQ(back.height, 5);
        EXPECT_EQ(back.channels, channels);
        EXPECT_EQ(back.pixels, img.pixels);
    }
}

TEST(PngIo, TopRowComesFirst) {
    TempDir dir;
    Image img(2, 2, 1);
    *img.at(0, 0) = 200;  // top left
    write_png(dir.path() / "a.png", img);
    EXPECT_EQ(*read_png(dir.path() / "a.png").at(0, 0), 200);
}

TEST(PngIo, InjectedFailureLeavesNoFile) {
    TempDir dir;
    Image img(64, 64, 3);
    inject_write_failure_after(100);
    EXPECT_THROW(write_png(dir.path() / "a.png", img), OutputError);
    inject_write_failure_after(SIZE_MAX);
    EXPECT_TRUE(list_files(dir.path()).empty());
}

TEST(PngIo, BadImageAndMissingFileAreErrors) {
    TempDir dir;
    Image bad(4, 4, 2);
    EXPECT_THROW(write_png(dir.path() / "a.png", bad), OutputError);
    EXPECT_THROW(read_png(dir.path() / "missing.png"), OutputError);
}
