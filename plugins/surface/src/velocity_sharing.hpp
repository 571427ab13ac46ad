// Velocity sharing (model film, docs/physics.md): a depth-averaged film has
// one velocity at a place, so the particles that carry it at one place
// share the field's mean velocity there. Each particle's velocity relaxes
// towards the mass-weighted mean velocity of its texel (the thickness
// field's deposit), dv/dt = -k (v - v_mean), integrated exactly over the
// step, at the rate a gravity wave of the film crosses the thickness
// field's kernel, k = sqrt(g_n h) / eps: the film's pressure, which is what
// evens out its velocity, is resolved on the kernel and acts across it in
// that time.
// Particles of one mass in a texel relax by the same factor towards the
// same mean, so the texel's momentum (and the film's) does not change, and
// a film moving as one is left as it is. (h is the film around the
// particle, its own share taken out as for the drag: particles of other
// masses get rates that differ by that share.)
#pragma once

#include "film_mesh.hpp"

#include <cmath>

namespace fountain::surface {

// k (1/s) in a film of thickness h (m) pressed into the face by g_n
// (m/s^2; none where g_n <= 0), for a kernel of radius eps (m).
inline double sharing_rate(double gn, double h, double eps) {
    return gn > 0 && h > 0 && eps > 0 ? std::sqrt(gn * h) / eps : 0.0;
}

// v after a step of relaxing towards `mean`: mean + (v - mean) decay, decay
// = e^{-k dt} for the rate k and the step dt.
inline Vec3 share_velocity(const Vec3& v, const Vec3& mean, double decay) { return mean + (v - mean) * decay; }

}  // namespace fountain::surface
