// Roughness (§2.4): a smooth, deterministic 3D vector noise. Improved
// Perlin gradient noise (Perlin 2002: quintic fade, 16 edge gradients), with
// three components that share the lattice hash but pick their own gradient,
// so one evaluation costs little more than a scalar one. The permutation
// comes from the counter RNG, so a seed gives the same field everywhere.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace fountain::surface {

class GradientNoise {
public:
    explicit GradientNoise(uint64_t seed);
    // Each component roughly in [-1, 1]; zero at lattice points; continuous
    // with continuous first derivatives.
    Eigen::Vector3d operator()(const Eigen::Vector3d& p) const;

private:
    std::array<uint8_t, 512> perm_;
};

}  // namespace fountain::surface
