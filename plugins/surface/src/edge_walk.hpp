// Moving a particle across the mesh (§2.2-2.3): the (u, v) exit-edge walk,
// the convex-edge fly-off test and the fall-off at open edges.
#pragma once

#include "film_mesh.hpp"

namespace fountain::surface {

// What the fly-off test needs about the particle and the world.
struct EdgeHold {
    double adhesion_accel = 0;  // k_a pi r^2 / m, m/s^2
    double radius = 0;          // particle radius r, m
    Vec3 gravity = Vec3::Zero();
    double sharp_cos = 0;       // cos(sharp_edge_angle): bends with cos(bend) <= this are sharp
};

// A particle on the surface: triangle, (u, v) inside it, tangential velocity.
struct FilmState {
    uint32_t tri = 0;
    double u = 0, v = 0;
    Vec3 vel = Vec3::Zero();
};

enum class WalkEnd {
    Stay,     // still on the surface
    FlyOff,   // too fast for a convex edge: leaves at the crossing point
    FallOff,  // reached an open edge: leaves at the crossing point
};

// Moves `s` by dt * s.vel along the surface. On FlyOff / FallOff, (tri, u, v)
// is the crossing point on the last triangle and vel the velocity it leaves
// with. At most `max_crossings` edges are crossed; a particle that reaches
// the bound stops at its last crossing point (still on the surface).
// `crossings`, if given, receives the number of edges crossed.
WalkEnd walk(const FilmMesh& mesh, const EdgeHold& hold, uint32_t max_crossings, double dt, FilmState& s,
             uint32_t* crossings = nullptr);

}  // namespace fountain::surface
