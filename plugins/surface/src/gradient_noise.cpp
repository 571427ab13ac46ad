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

inline double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
inline double lerp(double t, double a, double b) { return a + t * (b - a); }

}  // namespace

GradientNoise::GradientNoise(uint64_t seed) {
    std::array<uint8_t, 256> p;
    for (int i = 0; i < 256; ++i) p[i] = uint8_t(i);
    for (int i = 255; i > 0; --i) {  // Fisher-Yates with the counter RNG
        int j = int(ftn_random_u64(seed, kNoiseStream, 0, 0, uint64_t(i)) % uint64_t(i + 1));
        std::swap(p[i], p[j]);
    }
    for (int i = 0; i < 512; ++i) perm_[i] = p[i & 255];
}

Eigen::Vector3d GradientNoise::operator()(const Eigen::Vector3d& q) const {
    double fx = std::floor(q.x()), fy = std::floor(q.y()), fz = std::floor(q.z());
    int X = int(int64_t(fx) & 255), Y = int(int64_t(fy) & 255), Z = int(int64_t(fz) & 255);
    double x = q.x() - fx, y = q.y() - fy, z = q.z() - fz;
    double u = fade(x), v = fade(y), w = fade(z);

    const uint8_t* P = perm_.data();
    // Hash of the 8 cell corners, corner bit order (dx, dy, dz).
    int A = P[X] + Y, AA = P[A] + Z, AB = P[A + 1] + Z;
    int B = P[X + 1] + Y, BA = P[B] + Z, BB = P[B + 1] + Z;
    const int h[8] = {P[AA], P[BA], P[AB], P[BB], P[AA + 1], P[BA + 1], P[AB + 1], P[BB + 1]};

    Eigen::Vector3d out;
    for (int c = 0; c < 3; ++c) {
        double g[8];
        for (int k = 0; k < 8; ++k) {
            // Each component draws its gradient from a different slot of the table.
            const double* d = kGrad[P[(h[k] + 85 * c) & 255] & 15];
            double dx = x - (k & 1), dy = y - ((k >> 1) & 1), dz = z - ((k >> 2) & 1);
            g[k] = d[0] * dx + d[1] * dy + d[2] * dz;
        }
        out[c] = lerp(w, lerp(v, lerp(u, g[0], g[1]), lerp(u, g[2], g[3])),
                      lerp(v, lerp(u, g[4], g[5]), lerp(u, g[6], g[7])));
    }
    return out;
}

}  // namespace fountain::surface
