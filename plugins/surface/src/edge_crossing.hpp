// What the walk needs at a mesh edge, worked out once per edge at load
// (FilmMesh builds the table): the crossing's frame, the bend between the
// two faces and their centroids' distance. A crossing then reads them
// instead of normalising the edge, taking cross products, an acos and two
// centroids; computed by the same expressions, so the same bits.
#pragma once

#include <Eigen/Core>

namespace fountain::surface {

using Vec3 = Eigen::Vector3d;
struct FilmTriangle;

struct EdgeCrossing {
    Vec3 edge;       // ê: the edge's unit vector along T's winding
    Vec3 out;        // d = ê × n: out of T across the edge
    Vec3 into;       // f_n: into T_n across the edge, in T_n's plane
    Vec3 n_next;     // T_n's normal on our side (f_n × ê)
    double cos_bend = 1;  // d · f_n
    // The projection's factor onto T_n (cos_bend; 1 past 90 degrees, where
    // the move is turned about the edge instead: see walk_across).
    double across = 1;
    double bend = 0;       // acos(cos_bend), rad
    double ell = 0;        // distance of the two triangles' centroids
    double curvature = 0;  // ell / bend: the tessellation's edge radius (0 if bend is 0)
    bool convex = false;   // T_n falls away from the film's side
};

// The crossing from triangle f (centroid cf) over its edge e into g
// (centroid cg).
EdgeCrossing edge_crossing(const FilmTriangle& f, int e, const FilmTriangle& g, const Vec3& cf, const Vec3& cg);

}  // namespace fountain::surface
