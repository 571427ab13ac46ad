// Moving a particle across the mesh: the (u, v) exit-edge walk,
// the convex-edge fly-off test and the fall-off at open edges.
#pragma once

#include "film_mesh.hpp"

namespace fountain::surface {

class FilmVelocity;

// What the fly-off test needs about the particle and the world.
struct EdgeHold {
    double adhesion_accel = 0;  // k_a pi r^2 / m, m/s^2
    double radius = 0;          // particle radius r, m
    Vec3 gravity = Vec3::Zero();
    double sharp_cos = 0;       // cos(sharp_edge_angle): bends with cos(bend) <= this are sharp
    // Film model: the edge radius goes over continuously from the
    // tessellation's l / theta to a sharp edge's stone_radius + radius (the
    // stone's rounding plus the film's thickness) around sharp_angle (rad)
    // instead of switching there (edge_radius()).
    bool blend = false;
    double sharp_angle = 0;
    // Film model: sigma / (beta rho h) (m^2/s^2), the squared speed at which
    // the film's momentum flux across an edge equals its surface tension
    // (docs/physics.md, "Convex edges"); 0 (the report model, or
    // surface_tension 0): no capillary hold.
    double capillary = 0;
    // Film model: the radius (m) to which the stone's convex edges are
    // rounded (`edge_radius`); 0: sharp, the film's own thickness.
    double stone_radius = 0;
    // Film model with film_separation: the speed across a convex edge is the
    // film's (FilmVelocity::at on the triangle left), not the particle's;
    // null: the particle's own.
    const FilmVelocity* film_velocity = nullptr;
};

// The capillary hold at a convex edge of bend theta (cos_bend = cos theta):
// the film peels off when its momentum flux less its surface's tension,
// times 1 - cos theta, exceeds the work 2 sigma of parting water from wet
// stone, so it stays while v_perp^2 <= capillary (1 + 2 / (1 - cos theta))
// (docs/physics.md). Added to the adhesion's R (k_a / (rho h) - g . n_next).
double peel_limit(double capillary, double cos_bend);

// The film model's edge radius for a bend `bend` (rad) between triangles
// whose centroids are `ell` apart: the tessellated curvature ell / bend for
// small bends, `sharp` (the stone's rounding plus the film's thickness) for
// sharp ones, and between
// bend = sharp_angle / 2 and 3 sharp_angle / 2 a smoothstep in log R, so R
// is continuous in the bend (docs/physics.md).
double edge_radius(double bend, double ell, double sharp, double sharp_angle);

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

// Moves `s` by dt * s.vel along the surface, when the move leaves the
// triangle (the general case; see walk()). On FlyOff / FallOff, (tri, u, v)
// is the crossing point on the last triangle and vel the velocity it leaves
// with. At most `max_crossings` edges are crossed; a particle that reaches
// the bound stops at its last crossing point (still on the surface).
WalkEnd walk_across(const FilmMesh& mesh, const EdgeHold& hold, uint32_t max_crossings, double dt, FilmState& s);

// Moves `s` by dt * s.vel along the surface. Inline because most moves end
// inside their triangle: that case needs neither the speed nor the direction
// nor the hold, which `hold()` (returning an EdgeHold) makes only for a move
// that leaves the triangle.
template <class MakeHold>
[[gnu::always_inline]] inline WalkEnd walk(const FilmMesh& mesh, MakeHold&& hold, uint32_t max_crossings, double dt,
                                           FilmState& s) {
    const FilmTriangle& f = mesh.tri(s.tri);
    double u2 = s.u + dt * s.vel.dot(f.b1), v2 = s.v + dt * s.vel.dot(f.b2);
    if (u2 >= 0 && v2 >= 0 && u2 + v2 <= 1) {
        s.u = u2, s.v = v2;
        return WalkEnd::Stay;
    }
    // Through a copy: the caller's state then need not live in memory (a
    // reference would put it there, and loading its velocity back after
    // scalar stores stalls on store forwarding).
    FilmState t = s;
    WalkEnd end = walk_across(mesh, hold(), max_crossings, dt, t);
    s = t;
    return end;
}

}  // namespace fountain::surface
