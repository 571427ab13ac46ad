#include "output/png_io.hpp"

#include "output/safe_file.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <memory>
#include <string>

namespace fountain::output {
namespace {

// libpng reports errors by longjmp; we keep the message and the C++
// exception (from SafeFile) to rethrow after the jump.
struct PngContext {
    SafeFile* file = nullptr;
    std::string error;
    std::exception_ptr exception;
};

void on_error(png_structp png, png_const_charp message) {
    auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
    if (ctx && ctx->error.empty()) ctx->error = message;
    png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

void on_write(png_structp png, png_bytep data, png_size_t length) {
    auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
    try {
        ctx->file->write(data, length);
    } catch (...) {
        ctx->exception = std::current_exception();
        png_error(png, "write failed");
    }
}
void on_flush(png_structp) {}

int color_type_for(int channels) {
    switch (channels) {
        case 1: return PNG_COLOR_TYPE_GRAY;
        case 3: return PNG_COLOR_TYPE_RGB;
        case 4: return PNG_COLOR_TYPE_RGBA;
        default: return -1;
    }
}

}  // namespace

void write_png(const std::filesystem::path& path, const Image& image) {
    const int color_type = color_type_for(image.channels);
    if (color_type < 0 || image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != size_t(image.width) * size_t(image.height) * size_t(image.channels))
        throw OutputError(path.string() + ": cannot write PNG: image is empty or has an inconsistent size");

    SafeFile file(path);
    PngContext ctx;
    ctx.file = &file;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &ctx, on_error, on_warning);
    if (!png) throw OutputError(path.string() + ": cannot write PNG: libpng initialisation failed");
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        throw OutputError(path.string() + ": cannot write PNG: libpng initialisation failed");
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        if (ctx.exception) std::rethrow_exception(ctx.exception);
        throw OutputError(path.string() + ": cannot write PNG: " + ctx.error);
    }
    png_set_write_fn(png, &ctx, on_write, on_flush);
    // Fast compression and one cheap filter: previews are written every
    // frame, and adaptive filtering costs more than it saves here.
    png_set_compression_level(png, 2);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8, color_type, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    const size_t stride = size_t(image.width) * size_t(image.channels);
    for (int y = 0; y < image.height; ++y)
        png_write_row(png, const_cast<png_bytep>(image.pixels.data() + size_t(y) * stride));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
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
