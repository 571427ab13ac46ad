// Each spray drop as a smooth kernel for surfacing: its centre, the linear
// map G that takes x - centre to kernel coordinates (|G (x - c)| = 1 at
// the edge of the support), and its velocity.
//
// Isotropic kernels are spheres. Anisotropic ones follow Yu & Turk (2013):
// the weighted covariance of the drop's neighbours within a search radius
// (weights 1 - (d / h)^3) gives the axes of an ellipsoid; its standard
// deviations, clamped to at least 1/kMaxStretch of the largest, set the
// axis proportions; the axes are scaled so the ellipsoid has the drop's
// own volume (times radius_scale^3); and the centre moves towards the
// neighbours' weighted mean (Laplacian smoothing), so a sheet of drops
// becomes a flat sheet of overlapping discs rather than a row of beads.
// A drop with too few neighbours stays a sphere.
#pragma once

#include "output/snapshot.hpp"

#include <Eigen/Core>

#include <vector>

namespace fountain::vdb {

// Kernel profile P(q) = (1 - q^2)^3 for q < 1; the surface is where the sum
// of the kernels is kIsoLevel. An isolated drop's surface is the sphere
// (or ellipsoid) of its volume: q_iso = sqrt(1 - kIsoLevel^(1/3)).
inline constexpr double kIsoLevel = 0.5;
double iso_q();

inline constexpr double kSearchRadii = 4.0;   // search radius, in drop radii
inline constexpr double kMaxStretch = 4.0;    // largest / smallest axis
inline constexpr int kMinNeighbours = 4;      // fewer: the drop stays a sphere
inline constexpr double kSmoothing = 0.9;     // Laplacian smoothing of the centres

struct DropKernel {
    Eigen::Vector3d centre;
    Eigen::Matrix3d G;          // x - centre -> kernel coordinates (support: |.| < 1)
    Eigen::Vector3d half_box;   // half extents of the support's bounding box, m
    Eigen::Vector3f velocity;   // m/s
    double volume = 0;          // m^3 of water the drop holds
};

// The drops of all sets: radius r = cbrt(3 m / (4 pi rho)) * radius_scale,
// at least min_radius; the iso-surface of an isolated drop is that sphere.
// `reach` (> 0) is the support's radius in units of r: 1 / iso_q() for
// surfacing; the velocity of spheres surfaced otherwise needs only 1.
// OutputError for a particle with a non-finite position or velocity or a
// negative or non-finite mass, or a set without them.
std::vector<DropKernel> isotropic_kernels(const std::vector<const output::ParticleSet*>& sets, double radius_scale,
                                          double min_radius, double reach);

// The same drops with anisotropic kernels (see above), in a spatial
// order (not the input's). Deterministic for any thread count.
std::vector<DropKernel> anisotropic_kernels(const std::vector<const output::ParticleSet*>& sets,
                                            double radius_scale);

}  // namespace fountain::vdb
