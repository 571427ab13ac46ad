// The film's thickness h (m) on the wet-map texels (docs/physics.md): each
// step the particles' water volume m / rho is put into the texel under
// each particle and spread over the surface with a kernel of physical
// radius `kernel_radius` that reaches across triangle edges through the
// welded adjacency, so the field has no seams. The same field drives the
// film laws (film_step.cpp) and is exported as "fountain.film/1".
//
// Determinism: the deposit and the spread sum integers (fixed-point
// volumes, momenta and thicknesses, relaxed atomics; each term rounded on
// its own), and integer sums do not depend on their order.
#pragma once

#include "film_mesh.hpp"

#include <cstdint>
#include <vector>

namespace fountain::surface {

class ThicknessField {
public:
    // Precomputes every texel's stencil (the texels within kernel_radius).
    ThicknessField(const FilmMesh& mesh, uint32_t resolution, double kernel_radius, double density);

    // Builds h and the texel velocities from the particles (tri[i] >=
    // triangle count: not on the mesh yet, skipped). Parallel, deterministic.
    void build(const uint32_t* tri, const double* uv, const double* mass, const double* vel, size_t n);

    uint32_t resolution() const { return res_; }
    uint32_t triangle_count() const { return tris_; }
    double kernel_radius() const { return radius_; }
    double density() const { return rho_; }
    const std::vector<double>& thickness() const { return h_; }
    const std::vector<float>& velocity() const { return vel_; }

    double at(uint32_t texel) const { return h_[texel]; }
    // h that a volume V alone in texel k makes there: V * self_weight(k) (1/m^2).
    double self_weight(uint32_t texel) const { return self_[texel]; }
    // In-plane gradient of h at texel k of triangle f: differences with the
    // neighbouring texels of the triangle (h itself is spread across edges).
    Vec3 gradient(const FilmTriangle& f, uint32_t k) const;

private:
    uint32_t tris_, res_;
    double radius_, rho_;
    std::vector<int64_t> volume_;    // per texel: deposited volume (fixed point)
    std::vector<int64_t> momentum_;  // per texel: deposited momentum x y z (fixed point)
    std::vector<int64_t> spread_;    // per texel: h being summed (fixed point)
    std::vector<uint8_t> occupied_;  // per triangle: some particle on it this step
    std::vector<double> h_;
    std::vector<float> vel_;
    // Row of texel j: the texels to_[s] its water spreads to, with weight
    // w_[s] (1/m^2), s in [start_[j], start_[j + 1]): h_i += w V_j.
    std::vector<uint32_t> start_, to_;
    std::vector<float> w_;
    std::vector<float> self_;  // per texel: its own weight in its stencil
    // Triangles whose texels reach triangle t: t's texels are all zero
    // when none of them holds a particle (nothing to gather).
    std::vector<uint32_t> reach_start_, reach_;
    std::vector<uint8_t> live_;    // per triangle: h may be nonzero (zeroed once when it dries)
    std::vector<uint8_t> moving_;  // per triangle: its velocities may be nonzero
};

}  // namespace fountain::surface
