// An 8-bit image in memory, rows top to bottom (as PNG stores them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fountain::output {

struct Image {
    int width = 0, height = 0;
    int channels = 4;  // 1 grey, 3 RGB, 4 RGBA
    std::vector<uint8_t> pixels;  // width * height * channels, top row first

    Image() = default;
    Image(int w, int h, int c) : width(w), height(h), channels(c), pixels(size_t(w) * size_t(h) * size_t(c), 0) {}
    uint8_t* at(int x, int y) { return &pixels[(size_t(y) * size_t(width) + size_t(x)) * size_t(channels)]; }
    const uint8_t* at(int x, int y) const {
        return &pixels[(size_t(y) * size_t(width) + size_t(x)) * size_t(channels)];
    }
};

}  // namespace fountain::output
