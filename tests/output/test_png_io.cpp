#include "output/png_io.hpp"

#include "output/safe_file.hpp"
#include "output_test_util.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <fstream>
#include <iterator>
#include <random>
#include <vector>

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

namespace {

void append(png_structp png, png_bytep data, png_size_t n) {
    auto* out = static_cast<std::vector<uint8_t>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + n);
}
void no_flush(png_structp) {}

// The file libpng 1.6 writes at zlib level 2 with every row SUB-filtered
// (what write_png wrote through libpng before).
std::vector<uint8_t> libpng_bytes(const Image& img) {
    std::vector<uint8_t> out;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    png_set_write_fn(png, &out, append, no_flush);
    png_set_compression_level(png, 2);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    const int type = img.channels == 1 ? PNG_COLOR_TYPE_GRAY : img.channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA;
    png_set_IHDR(png, info, png_uint_32(img.width), png_uint_32(img.height), 8, type, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < img.height; ++y) png_write_row(png, const_cast<png_bytep>(img.at(0, y)));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return out;
}

}  // namespace

// Small images (a window cut down, the zlib header rewritten), one to many
// IDAT chunks, noise and smooth content alike: the same bytes as libpng.
TEST(PngIo, WritesLibpngsBytes) {
    TempDir dir;
    std::mt19937 rng(7);
    const int sizes[][2] = {{1, 1}, {3, 5}, {17, 5}, {64, 64}, {127, 3}, {100, 40}, {90, 61}, {300, 200}, {960, 54}};
    for (int channels : {1, 3, 4})
        for (const auto& size : sizes)
            for (bool noise : {false, true}) {
                Image img(size[0], size[1], channels);
                for (int y = 0; y < img.height; ++y)
                    for (int x = 0; x < img.width; ++x)
                        for (int c = 0; c < channels; ++c)
                            *(img.at(x, y) + c) = noise ? uint8_t(rng()) : uint8_t(x / 7 * 9 + y / 5 * 3 + c * 40);
                const auto path = dir.path() / "a.png";
                write_png(path, img);
                std::ifstream in(path, std::ios::binary);
                const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
                EXPECT_EQ(bytes, libpng_bytes(img)) << size[0] << " x " << size[1] << " x " << channels
                                                    << (noise ? ", noise" : ", smooth");
            }
}
