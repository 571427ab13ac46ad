// A particle walked straight across a fold's edge (at y = 0, from 1 mm
// before it on the horizontal face) with a given edge hold, for the tests
// of the convex-edge laws (test_film_peel.cpp, test_edge_radius.cpp).
#pragma once

#include "edge_walk.hpp"

namespace fountain::surface::testing {

// True if a particle at speed v flies off the fold's edge.
inline bool flies_across_fold(const FilmMesh& mesh, double v, const EdgeHold& hold) {
    uint32_t tri = 0;
    const Vec3 p(0.013, -0.001, 0);  // on the horizontal face, near the fold
    double u = 0, w = 0;
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
        mesh.uv_of(t, p, u, w);
        if (mesh.tri(t).n.z() > 0.99 && u >= 0 && w >= 0 && u + w <= 1) {
            tri = t;
            break;
        }
    }
    mesh.uv_of(tri, p, u, w);
    FilmState s{tri, u, w, Vec3(0, v, 0)};
    return walk_across(mesh, hold, 64, 0.002 / v, s) == WalkEnd::FlyOff;
}

}  // namespace fountain::surface::testing
