#include "gradient_noise.hpp"

#include <fountain/random.h>

#include <cmath>

namespace fountain::surface {

namespace {

constexpr uint64_t kNoiseStream = 0x5355524641434531ull;  // "SURFACE1"

// The 12 cube-edge directions, 4 repeated to fill 16 (Perlin 2002).
constexpr double kGrad[16][3] = {{1, 1, 0},  {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0}, {1, 0, 1},  {-1, 0, 1},
                                 {1, 0, -1}, {-1, 0, -1}, {0, 1, 1}, {0, -1, 1},  {0, 1, -1}, {0, -1, -1},
                                 {1, 1, 0},  {0, -1, 1}, {-1, 1, 0}, {0, -1, -1}};

}  // namespace

GradientNoise::GradientNoise(uint64_t seed) {
    std::array<uint8_t, 256> p;
    for (int i = 0; i < 256; ++i) p[i] = uint8_t(i);
    for (int i = 255; i > 0; --i) {  // Fisher-Yates with the counter RNG
        int j = int(ftn_random_u64(seed, kNoiseStream, 0, 0, uint64_t(i)) % uint64_t(i + 1));
        std::swap(p[i], p[j]);
    }
    for (int i = 0; i < 512; ++i) perm_[i] = p[i & 255];
    // Component c of corner hash h uses gradient kGrad[perm[(h + 85 c) & 255] & 15].
    for (int h = 0; h < 256; ++h)
        for (int a = 0; a < 3; ++a) {
            rows_[h][a] = {0, 0, 0, 0};
            for (int c = 0; c < 3; ++c) rows_[h][a][c] = kGrad[perm_[(h + 85 * c) & 255] & 15][a];
        }
}

}  // namespace fountain::surface
