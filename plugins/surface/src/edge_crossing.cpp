#include "edge_crossing.hpp"

#include "film_mesh.hpp"

#include <algorithm>
#include <cmath>

namespace fountain::surface {

namespace {

// Below this, S->R (the report's projection) no longer points into the
// neighbour: bends of 90 degrees and more (see docs/surface.md).
constexpr double kProjectionMinCos = 1e-6;

inline Vec3 vertex(const FilmTriangle& f, int k) { return k == 0 ? f.a : (k == 1 ? Vec3(f.a + f.e1) : Vec3(f.a + f.e2)); }

}  // namespace

EdgeCrossing edge_crossing(const FilmTriangle& f, int e, const FilmTriangle& g, const Vec3& cf, const Vec3& cg) {
    EdgeCrossing x;
    x.edge = (vertex(f, (e + 1) % 3) - vertex(f, e)).normalized();
    x.out = x.edge.cross(f.n);
    x.into = g.n.cross(f.reversed[e] ? Vec3(-x.edge) : x.edge);
    x.n_next = x.into.cross(x.edge);
    x.cos_bend = x.out.dot(x.into);
    x.across = x.cos_bend > kProjectionMinCos ? x.cos_bend : 1.0;  // b * 1 is b: the same bits as no product
    x.bend = std::acos(std::clamp(x.cos_bend, -1.0, 1.0));
    x.ell = (cf - cg).norm();
    x.curvature = x.bend > 0 ? x.ell / x.bend : 0.0;
    x.convex = x.into.dot(f.n) < -1e-12;
    return x;
}

}  // namespace fountain::surface
