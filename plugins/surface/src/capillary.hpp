// The film's capillary pressure (docs/physics.md, "Capillary pressure"):
// the free surface's tension sigma on the film's curvature lap h gives the
// pressure p = -sigma lap h of thin-film lubrication theory, and the film
// is pushed along the face by -grad(p) / rho.
//
// The push is the gradient of the surface energy E = (sigma / 2) int |grad h|^2
// with respect to a particle's place, through the kernel that spreads the
// particle's volume into the field: the pressure is averaged over that
// kernel before its gradient is taken,
//
//   a = (sigma / rho) grad(kappa_s),  kappa_s = (kernel average of lap h).
//
// The kernel then enters twice, and a ripple of wavenumber k is flattened
// at a rate proportional to k^4 W(k)^2 (W(k) the kernel's transform), which
// is never negative: no ripple the field can hold is amplified, including
// the texel-scale structure of the particles' deposit (with the kernel once,
// k^4 W(k) changes sign on the kernel's side lobes and those ripples grow).
//
// lap h and the gradient are weighted least-squares fits (a quadratic, a
// plane) in the tangent plane to the texels within the fit radius, across
// triangle edges (the welded adjacency): exact for a quadratic h, resp. a
// linear kappa_s, on a plane, with no seams. The average uses the field's
// kernel weights (1 - d^2/eps^2)^2 over the texel areas. All three depend
// only on the mesh; each triangle's are built the first step water comes
// within reach, before the parallel pass, and are read-only in it.
#pragma once

#include "film_mesh.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace fountain::surface {

class CapillaryPressure {
public:
    // max over k of (k eps)^4 W(k)^2 for the field's kernel (1 - r^2/eps^2)^2
    // in 2D, W(k) its normalised Fourier transform (W(0) = 1), by quadrature
    // of 2 pi int W(r) J0(k r) r dr / (pi eps^2 / 3): 28.27 at k eps = 3.6.
    static constexpr double kKernelStiffness = 28.3;

    // Keeps a reference to mesh. The fits' radius on triangle t is
    // max(kernel_radius / 2, 3 texel spacings of t): the field is smooth at
    // the kernel's scale, and a quadratic needs some 30 texels.
    CapillaryPressure(const FilmMesh& mesh, uint32_t resolution, double kernel_radius);
    ~CapillaryPressure();

    // Before the parallel pass: the curvatures from the texel table h (m)
    // wherever the particles' triangles tri[0, n) (values at or above the
    // triangle count skipped) can read them. Runs its own parallel loops;
    // not safe while push() runs.
    void update(const double* h, const uint32_t* tri, size_t n);

    // grad kappa_s (1/m^2) at texel k, in the plane of its triangle: the
    // capillary acceleration is (sigma / rho) times this. Zero on a
    // triangle no particle was on at the last update, or where a fit has
    // too few independent texels (a sliver, the corner of an open rim).
    Vec3 push(uint32_t texel) const;

    // The largest tension a step of length dt can follow under a film of
    // thickness h (the step, exact drag then the move, is stable for
    // omega dt < 2 at any drag; this keeps the fastest capillary ripple at
    // omega dt <= 1, omega^2 = (sigma h / rho) kKernelStiffness / eps^4).
    double stable_tension(double h, double density, double dt) const;

    double fit_radius(uint32_t t) const;
    double kernel_radius() const { return eps_; }

private:
    struct Stencil;
    const FilmMesh& mesh_;
    uint32_t res_;
    double eps_;
    std::vector<uint32_t> used_;  // per slot of a triangle: its index among the used texels
    std::vector<std::unique_ptr<Stencil>> stencil_;
    std::vector<double> kappa_, smooth_;  // per texel: lap h and its kernel average (valid where marked)
    std::vector<uint8_t> level_;          // per triangle, this update: 3 has particles, 2 within reach, 1 within two
    std::vector<uint32_t> lists_[3];      // the triangles of each level

    std::vector<uint32_t> reach_of(uint32_t t, double radius) const;
    void build(uint32_t t);
};

}  // namespace fountain::surface
