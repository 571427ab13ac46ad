// Meshes built in code: for tests, benchmarks and simple scenes. Every one
// comes out of build_mesh (welded, with normals and adjacency), wound so the
// normals point outward (closed shapes) or along the stated normal (open
// ones). Bad arguments throw GeometryError naming the function.
#pragma once

#include "geometry/mesh.hpp"

namespace fountain::geometry {

// Square of side `size` centred at `center`, facing `normal`, cut into
// divisions x divisions squares of two triangles. Open: 4 * divisions
// boundary edges. In-plane axes: u = normalise(z x n) (x when n is +-z) and
// v = n x u, so on a tilted plane v points straight up the slope.
Mesh make_plane(double size, const Eigen::Vector3d& center = Eigen::Vector3d::Zero(),
                const Eigen::Vector3d& normal = Eigen::Vector3d::UnitZ(), uint32_t divisions = 1);

// make_plane tilted about the x axis by `tilt_deg` (0..90 and beyond):
// normal (0, -sin, cos); it rises toward +y, so the steepest way down is
// (0, -cos, -sin) and the horizontal direction in it is x.
Mesh make_incline(double size, double tilt_deg, const Eigen::Vector3d& center = Eigen::Vector3d::Zero(),
                  uint32_t divisions = 1);

// Closed axis-aligned box from `min` to `max`, each face cut into
// divisions x divisions squares; outward normals.
Mesh make_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max, uint32_t divisions = 1);

// Table top: the closed box [-width/2, width/2] x [-depth/2, depth/2] x
// [-thickness, 0], so the top face is z = 0 and a film running along +x on
// it reaches a 90-degree convex edge at x = width/2 and can wrap down the
// side face (and round the bottom edge at z = -thickness).
Mesh make_table(double width, double depth, double thickness, uint32_t divisions = 1);

// Sphere from an icosahedron, each face split in four `subdivisions` times
// (20 * 4^subdivisions triangles, at most 9 subdivisions); vertices on the
// sphere of `radius` about `center`. Closed, outward normals.
Mesh make_icosphere(double radius, uint32_t subdivisions, const Eigen::Vector3d& center = Eigen::Vector3d::Zero());

// Torus about the z axis through `center`: tube radius r < R around the
// circle of radius R; nu segments round the axis, nv round the tube (each at
// least 3); 2 * nu * nv triangles. Closed, outward normals.
Mesh make_torus(double R, double r, uint32_t nu, uint32_t nv, const Eigen::Vector3d& center = Eigen::Vector3d::Zero());

// Two planes meeting at an edge along the x axis (the fold line y = 0,
// z = 0). The first face is the horizontal strip x in [-width/2, width/2],
// y in [-length, 0], normal +z. The second leaves the edge in direction
// (0, cos b, -sin b) for `length`, b = bend_deg in (-180, 180): 0 is flat,
// b > 0 bends down (a convex edge seen from above), b < 0 up (concave). Each
// face is cut into divisions x divisions squares. Open mesh; the fold edge
// is shared (welded), its normals (0, sin b, cos b) on the second face.
Mesh make_fold(double length, double width, double bend_deg, uint32_t divisions = 1);

}  // namespace fountain::geometry
