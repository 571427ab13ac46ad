#include "edge_walk.hpp"

#include "film_velocity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fountain::surface {

namespace {

// (u, v) of the point at parameter s along edge e (from its start vertex).
inline void edge_point(int e, double s, double& u, double& v) {
    switch (e) {
        case 0: u = s, v = 0; break;        // A -> B
        case 1: u = 1 - s, v = s; break;    // B -> C
        default: u = 0, v = 1 - s; break;   // C -> A
    }
}

}  // namespace

double edge_radius(double bend, double ell, double sharp, double sharp_angle) {
    if (!(bend > 0)) return std::numeric_limits<double>::infinity();
    const double curved = std::max(sharp, ell / bend);
    double x = sharp_angle > 0 ? std::clamp((bend - 0.5 * sharp_angle) / sharp_angle, 0.0, 1.0) : 1.0;
    double w = x * x * (3 - 2 * x);  // 0: curvature, 1: sharp
    return std::exp((1 - w) * std::log(curved) + w * std::log(sharp));
}

double peel_limit(double capillary, double cos_bend) {
    const double lift = 1 - cos_bend;
    if (!(lift > 0)) return std::numeric_limits<double>::infinity();
    return capillary * (1 + 2 / lift);
}

WalkEnd walk_across(const FilmMesh& mesh, const EdgeHold& hold, uint32_t max_crossings, double dt, FilmState& s) {
    uint32_t crossed = 0;
    double speed = s.vel.norm();
    double len = speed * dt;
    if (!(len > 0)) return WalkEnd::Stay;
    Vec3 dir = s.vel / speed;
    int entry = -1;  // edge we just came through: never an exit right away
    WalkEnd end = WalkEnd::Stay;
    for (;;) {
        const FilmTriangle& f = mesh.tri(s.tri);
        double ru = len * dir.dot(f.b1), rv = len * dir.dot(f.b2);
        double u2 = s.u + ru, v2 = s.v + rv;
        if (u2 >= 0 && v2 >= 0 && u2 + v2 <= 1) {  // Q inside T: done
            s.u = u2, s.v = v2;
            break;
        }
        // Exit edge: the smallest t in [0, 1] among edges moved towards.
        double best = std::numeric_limits<double>::infinity();
        int e = -1;
        if (entry != 0 && rv < 0) best = -s.v / rv, e = 0;
        if (entry != 1 && ru + rv > 0) {
            double t = (1 - s.u - s.v) / (ru + rv);
            if (t < best) best = t, e = 1;
        }
        if (entry != 2 && ru < 0) {
            double t = -s.u / ru;
            if (t < best) best = t, e = 2;
        }
        if (e < 0) {  // only back through the entry edge (rounding at a vertex): stay inside
            s.u = u2, s.v = v2;
            clamp_uv(s.u, s.v);
            break;
        }
        best = std::clamp(best, 0.0, 1.0);
        // Crossing point S, snapped onto the edge; sp = its parameter along the edge.
        double us = s.u + best * ru, vs = s.v + best * rv;
        double sp = e == 0 ? us : (e == 1 ? 0.5 * (vs - us + 1) : 1 - vs);
        sp = std::clamp(sp, 0.0, 1.0);
        edge_point(e, sp, s.u, s.v);
        double rest = (1 - best) * len;

        uint32_t nb = f.neighbor[e];
        if (nb == FTN_NONE) {
            end = WalkEnd::FallOff;
            break;
        }
        if (crossed >= max_crossings) break;  // bound reached: stop at S
        ++crossed;

        int ne = f.neighbor_edge[e];
        // The edge's frame, bend and centroid distance, worked out at load.
        const EdgeCrossing& x = mesh.crossing(s.tri, e);
        const Vec3& edge = x.edge;  // ê, along our winding
        const Vec3& out = x.out;    // d: out of T across the edge
        const Vec3& into = x.into;  // f_n: into T_n across the edge
        const double cos_bend = x.cos_bend;
        double a = dir.dot(edge), b = std::max(0.0, dir.dot(out));

        if (x.convex) {  // T_n falls away from the film's side
            // Rounded edge of radius R needs v_perp^2 / R; adhesion plus the
            // gravity pressing onto T_n supplies it (docs/surface.md).
            const Vec3& n_next = x.n_next;  // T_n's normal on our side
            double R = hold.radius;
            if (hold.blend) {
                R = edge_radius(x.bend, x.ell, hold.stone_radius + hold.radius, hold.sharp_angle);
            } else if (cos_bend > hold.sharp_cos) {  // tessellated curvature, not a sharp edge
                if (x.bend > 0) R = std::max(R, x.curvature);
            }
            double v_perp = speed * b;
            // The film decides whether it turns: its own velocity across the edge.
            if (Vec3 film; hold.film_velocity && hold.film_velocity->at(s.tri, film))
                v_perp = std::max(0.0, film.dot(out));
            double supply = hold.adhesion_accel - hold.gravity.dot(n_next);
            double limit = R * supply;
            if (hold.capillary > 0) limit += peel_limit(hold.capillary, cos_bend);
            if (v_perp * v_perp > limit) {
                end = WalkEnd::FlyOff;
                break;
            }
        }
        // New direction S->R: Q projected onto T_n's plane; past 90 degrees the
        // projection points back, so the move is turned about the edge instead
        // (x.across: cos_bend, or 1 there).
        const double across = b * x.across;
        Vec3 next = a * edge + across * into;
        double nn = next.norm();
        double su = f.reversed[e] ? 1 - sp : sp;
        s.tri = nb;
        edge_point(ne, su, s.u, s.v);
        dir = nn > 1e-12 ? Vec3(next / nn) : into;  // grazing the edge: go straight in
        len = rest;
        entry = ne;
        if (!(len > 0)) break;
    }
    s.vel = dir * speed;
    return end;
}

}  // namespace fountain::surface
