#include "output/png_io.hpp"

#include "output/adler32.hpp"
#include "output/safe_file.hpp"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace fountain::output {
namespace {

// libpng (reading) reports errors by longjmp; we keep the message to
// throw after the jump.
struct PngContext {
    std::string error;
};

void on_error(png_structp png, png_const_charp message) {
    auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
    if (ctx && ctx->error.empty()) ctx->error = message;
    png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

int color_type_for(int channels) {
    switch (channels) {
        case 1: return PNG_COLOR_TYPE_GRAY;
        case 3: return PNG_COLOR_TYPE_RGB;
        case 4: return PNG_COLOR_TYPE_RGBA;
        default: return -1;
    }
}

void put_be32(uint8_t* p, uint32_t v) {
    for (int k = 0; k < 4; ++k) p[k] = uint8_t(v >> (24 - 8 * k));
}

// A chunk: length, type, data, CRC of type and data.
void put_chunk(std::vector<uint8_t>& out, const char* type, const uint8_t* data, size_t bytes) {
    uint8_t head[8];
    put_be32(head, uint32_t(bytes));
    std::memcpy(head + 4, type, 4);
    out.insert(out.end(), head, head + 8);
    if (bytes) out.insert(out.end(), data, data + bytes);
    uLong crc = crc32(0, head + 4, 4);
    if (bytes) crc = crc32(crc, data, uInt(bytes));
    uint8_t tail[4];
    put_be32(tail, uint32_t(crc));
    out.insert(out.end(), tail, tail + 4);
}

// libpng's rewrite of the zlib header of a small image's stream: the
// smallest window that holds the image (the stream is the same).
void optimize_cmf(uint8_t* data, uint64_t data_size) {
    if (data_size > 16384) return;
    const unsigned cmf = data[0];
    if ((cmf & 0x0f) != 8 || (cmf & 0xf0) > 0x70) return;
    unsigned cinfo = cmf >> 4, half = 1u << (cinfo + 7);
    if (data_size > half) return;
    do {
        half >>= 1;
        --cinfo;
    } while (cinfo > 0 && data_size <= half);
    const unsigned new_cmf = (cmf & 0x0f) | (cinfo << 4);
    unsigned flg = data[1] & 0xe0;
    flg += 0x1f - ((new_cmf << 8) + flg) % 0x1f;
    data[0] = uint8_t(new_cmf);
    data[1] = uint8_t(flg);
}

}  // namespace

// Written without libpng, byte for byte as libpng 1.6 writes it with the
// settings the previews always had (zlib level 2, every row SUB-filtered):
// its filter loop and row handling were a third of the encoding, and the
// files stay the same bytes. deflate() gives one stream however its input
// and output are cut, so the rows go in one at a time; zlib's header and
// checksum are added here (the checksum with SSE2, adler32.hpp), and the
// stream goes out in libpng's 8 KiB IDAT chunks.
void write_png(const std::filesystem::path& path, const Image& image) {
    const int color_type = color_type_for(image.channels);
    if (color_type < 0 || image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != size_t(image.width) * size_t(image.height) * size_t(image.channels))
        throw OutputError(path.string() + ": cannot write PNG: image is empty or has an inconsistent size");
    const size_t bpp = size_t(image.channels), stride = size_t(image.width) * bpp;
    const uint64_t data_size = (stride + 1) * uint64_t(image.height);

    // libpng's zlib settings: a filtered image's strategy, and a window cut
    // down to the image when it is small (never under 512 bytes).
    int window_bits = 15;
    if (data_size <= 16384)
        for (unsigned half = 1u << (window_bits - 1); data_size + 262 <= half; half >>= 1) --window_bits;
    z_stream z{};
    if (deflateInit2(&z, 2, Z_DEFLATED, -window_bits, 8, Z_FILTERED) != Z_OK)
        throw OutputError(path.string() + ": cannot write PNG: zlib initialisation failed");
    // zlib's header for the window and level 2 (FLEVEL 1), then the raw stream.
    const unsigned cmf = unsigned(window_bits - 8) << 4 | 8, flg = 1u << 6;
    std::vector<uint8_t> stream = {uint8_t(cmf), uint8_t(flg + 31 - (cmf << 8 | flg) % 31)};
    std::vector<uint8_t> row(stride + 1), zbuf(8192);
    uint32_t adler = 1;
    int ret = Z_OK;
    for (int y = 0; y <= image.height && ret == Z_OK; ++y) {
        const bool last = y == image.height;
        if (!last) {
            const uint8_t* src = image.pixels.data() + size_t(y) * stride;
            uint8_t* dst = row.data() + 1;
            // SUB: each byte less the one a pixel to its left (libpng says
            // NONE for a row of one pixel: the same bytes).
            row[0] = image.width > 1 ? 1 : 0;
            for (size_t i = 0; i < bpp; ++i) dst[i] = src[i];
            for (size_t i = bpp; i < stride; ++i) dst[i] = uint8_t(src[i] - src[i - bpp]);
            adler = adler32(adler, row.data(), row.size());
            z.next_in = row.data();
            z.avail_in = uInt(row.size());
        }
        do {
            z.next_out = zbuf.data();
            z.avail_out = uInt(zbuf.size());
            ret = deflate(&z, last ? Z_FINISH : Z_NO_FLUSH);
            stream.insert(stream.end(), zbuf.data(), zbuf.data() + (zbuf.size() - z.avail_out));
        } while (ret == Z_OK && (last || z.avail_in > 0 || z.avail_out == 0));
    }
    deflateEnd(&z);
    if (ret != Z_STREAM_END) throw OutputError(path.string() + ": cannot write PNG: zlib failed");
    for (int k = 3; k >= 0; --k) stream.push_back(uint8_t(adler >> (8 * k)));
    optimize_cmf(stream.data(), data_size);

    std::vector<uint8_t> out = {137, 80, 78, 71, 13, 10, 26, 10};
    uint8_t ihdr[13] = {};
    put_be32(ihdr, uint32_t(image.width));
    put_be32(ihdr + 4, uint32_t(image.height));
    ihdr[8] = 8;
    ihdr[9] = uint8_t(color_type);
    put_chunk(out, "IHDR", ihdr, sizeof ihdr);
    for (size_t at = 0; at < stream.size(); at += 8192)
        put_chunk(out, "IDAT", stream.data() + at, std::min<size_t>(8192, stream.size() - at));
    put_chunk(out, "IEND", nullptr, 0);
    SafeFile file(path);
    file.write(out.data(), out.size());
    file.commit();
}

Image read_png(const std::filesystem::path& path) {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
    if (!f) throw OutputError(path.string() + ": cannot open PNG for reading");
    PngContext ctx;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, on_error, on_warning);
    if (!png) throw OutputError(path.string() + ": cannot read PNG: libpng initialisation failed");
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_read_struct(&png, nullptr, nullptr);
        throw OutputError(path.string() + ": cannot read PNG: libpng initialisation failed");
    }
    Image image;
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw OutputError(path.string() + ": cannot read PNG: " + ctx.error);
    }
    png_init_io(png, f.get());
    png_read_info(png, info);
    png_set_expand(png);
    png_set_strip_16(png);
    png_read_update_info(png, info);
    image.width = int(png_get_image_width(png, info));
    image.height = int(png_get_image_height(png, info));
    image.channels = int(png_get_channels(png, info));
    image.pixels.resize(size_t(image.width) * size_t(image.height) * size_t(image.channels));
    for (int y = 0; y < image.height; ++y) png_read_row(png, image.at(0, y), nullptr);
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
    return image;
}

}  // namespace fountain::output
