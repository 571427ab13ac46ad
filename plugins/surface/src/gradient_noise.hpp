// Roughness (§2.4): a smooth, deterministic 3D vector noise. Improved
// Perlin gradient noise (Perlin 2002: quintic fade, 16 edge gradients), with
// three components that share the lattice hash but pick their own gradient,
// so one evaluation costs little more than a scalar one. The permutation
// comes from the counter RNG, so a seed gives the same field everywhere.
//
// Evaluated once per particle and step, so it is inline: the corner hashes
// index a table that holds, per hash, the three components' gradients
// directly (built from the permutation once), which saves the second
// permutation look-up and the gradient-table indirection per corner. Same
// values, bit for bit, as the per-component look-up it replaces.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>

namespace fountain::surface {

class GradientNoise {
public:
    explicit GradientNoise(uint64_t seed);
    // Each component roughly in [-1, 1]; zero at lattice points; continuous
    // with continuous first derivatives.
    Eigen::Vector3d operator()(const Eigen::Vector3d& q) const {
        double fx = std::floor(q.x()), fy = std::floor(q.y()), fz = std::floor(q.z());
        int X = int(int64_t(fx) & 255), Y = int(int64_t(fy) & 255), Z = int(int64_t(fz) & 255);
        double x = q.x() - fx, y = q.y() - fy, z = q.z() - fz;
        double u = fade(x), v = fade(y), w = fade(z);

        const uint8_t* P = perm_.data();
        // Hash of the 8 cell corners, corner bit order (dx, dy, dz).
        int A = P[X] + Y, AA = P[A] + Z, AB = P[A + 1] + Z;
        int B = P[X + 1] + Y, BA = P[B] + Z, BB = P[B + 1] + Z;
        const int h[8] = {P[AA], P[BA], P[AB], P[BB], P[AA + 1], P[BA + 1], P[AB + 1], P[BB + 1]};

        // Every gradient has two entries +-1 and one 0, so its dot product with
        // the corner offset d is the sum of two of +-d: no multiplications.
        // The 12 candidate terms: +-x, +-y, +-z for offset 0 and offset 1.
        const double x1 = x - 1, y1 = y - 1, z1 = z - 1;
        const double d[12] = {x, y, z, -x, -y, -z, x1, y1, z1, -x1, -y1, -z1};
        double g[3][8];
        for (int k = 0; k < 8; ++k) {
            const uint8_t* sel = pick_[h[k]][k].data();
            for (int c = 0; c < 3; ++c) g[c][k] = d[sel[2 * c]] + d[sel[2 * c + 1]];
        }
        Eigen::Vector3d out;
        for (int c = 0; c < 3; ++c)
            out[c] = lerp(w, lerp(v, lerp(u, g[c][0], g[c][1]), lerp(u, g[c][2], g[c][3])),
                          lerp(v, lerp(u, g[c][4], g[c][5]), lerp(u, g[c][6], g[c][7])));
        return out;
    }

private:
    static double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
    static double lerp(double t, double a, double b) { return a + t * (b - a); }

    std::array<uint8_t, 512> perm_;
    // Per corner hash, corner (bit order dx, dy, dz) and component, the two
    // terms of the gradient's dot product with the corner offset, as indices
    // into the 12 candidate terms of operator().
    std::array<std::array<std::array<uint8_t, 6>, 8>, 256> pick_;
};

}  // namespace fountain::surface
