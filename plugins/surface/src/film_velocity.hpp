// The film's own velocity at the thickness field's scale (docs/physics.md,
// "Film-level separation"): the velocity with which the film, not one of
// its particles, crosses a convex edge. Per triangle t, the mass-weighted
// mean velocity of the particles on the triangles whose centroids lie
// within eps + b_t of t's (eps = kernel_radius, b_t the distance from t's
// centroid to its farthest vertex, so the patch covers the kernel around
// every point of t), each triangle's sums weighted by (1 - d^2 / r^2)^2 of
// its centroid distance d, r = eps + b_t. Reached through the welded
// adjacency, like the field: never a surface near in space but not
// connected.
//
// Built before the parallel pass from the particles' start of step, read
// only in it. Sums run over the particles in their order and over each
// patch in a fixed (sorted) order, each triangle's velocity on its own
// (in parallel): the same bits for any thread count.
#pragma once

#include "film_mesh.hpp"

#include <cstdint>
#include <vector>

namespace fountain::surface {

class FilmVelocity {
public:
    // Keeps a reference to mesh.
    FilmVelocity(const FilmMesh& mesh, double kernel_radius);

    // From the particles' triangles (at or above the triangle count: not on
    // the mesh yet, skipped), masses and velocities (n x 3): the film's
    // velocity on every triangle with water and on their edge neighbours.
    void update(const uint32_t* tri, const double* mass, const double* vel, size_t n);

    // The film's velocity on triangle t (m/s, in space; the caller projects
    // it) and true, or false where the last update gave t none (no water
    // within its patch).
    bool at(uint32_t t, Vec3& v) const {
        if (stamp_[t] != epoch_) return false;
        v = velocity_[t];
        return true;
    }

    // The patch of triangle t: (triangle, weight), sorted by triangle.
    const std::vector<std::pair<uint32_t, double>>& patch(uint32_t t);

private:
    const FilmMesh& mesh_;
    double eps_;
    std::vector<double> mass_;    // this step's mass per triangle (kg)
    std::vector<Vec3> momentum_;  // and momentum (kg m/s)
    std::vector<Vec3> velocity_;
    std::vector<uint32_t> stamp_;  // velocity_[t] is of this epoch
    std::vector<uint32_t> needed_mark_;  // t is in needed_ this epoch
    uint32_t epoch_ = 0;
    std::vector<uint32_t> wet_, needed_;
    std::vector<std::vector<std::pair<uint32_t, double>>> patch_;  // empty until built
};

}  // namespace fountain::surface
