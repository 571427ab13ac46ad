// PNG files: written with zlib (the bytes libpng writes at zlib level 2,
// rows SUB-filtered), read through libpng. Writing goes through SafeFile
// (temporary name, then rename); reading is for tests and tools.
#pragma once

#include "output/image.hpp"

#include <filesystem>

namespace fountain::output {

// Writes an 8-bit grey, RGB or RGBA PNG. OutputError on failure.
void write_png(const std::filesystem::path& path, const Image& image);

// Reads any PNG as 8-bit with its own channel count (palette expanded,
// 16-bit stripped). OutputError naming the file on failure.
Image read_png(const std::filesystem::path& path);

}  // namespace fountain::output
