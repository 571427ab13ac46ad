// The film module's view of its mesh: for every triangle the frame used
// by the (u, v) parametrisation P = A + u (B - A) + v (C - A) (docs/surface.md), and
// the adjacency needed to walk across edges.
#pragma once

#include "edge_crossing.hpp"

#include <fountain/huge_pages.hpp>

#include <fountain/plugin.h>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace fountain::surface {

using Vec3 = Eigen::Vector3d;

// 64-byte aligned (192 B, three whole cache lines) so the step's prefetch
// of a particle's triangle covers the record exactly.
struct alignas(64) FilmTriangle {
    Vec3 a;       // vertex A
    Vec3 e1, e2;  // B - A, C - A
    Vec3 n;       // unit normal from the winding (the film's outer side)
    // Dual basis in the plane: u = (P - A)·b1, v = (P - A)·b2; zero for a
    // degenerate triangle, which then never moves a particle.
    Vec3 b1, b2;
    uint32_t neighbor[3];  // across edge 0 = AB, 1 = BC, 2 = CA; FTN_NONE if open
    uint8_t neighbor_edge[3];
    bool reversed[3];      // the neighbour runs the shared edge the other way (consistent winding)
    bool degenerate;
    // grad g_n for the gravity FilmMesh::use_gravity was last given (the
    // film model's pressure reads it with the rest of the record: no
    // line of its own to fetch).
    Vec3 gn_gradient = Vec3::Zero();
};

class FilmMesh {
public:
    // Copies what it needs from the host's mesh; throws sdk::Error naming
    // `name` if the mesh has no triangles or broken adjacency indices.
    FilmMesh(const ftn_mesh& mesh, const std::string& name);

    const std::string& name() const { return name_; }
    uint32_t triangle_count() const { return static_cast<uint32_t>(tris_.size()); }
    const FilmTriangle& tri(uint32_t t) const { return tris_[t]; }
    const std::vector<double>& vertices() const { return vertices_; }
    const std::vector<uint32_t>& indices() const { return indices_; }
    double mean_edge_length() const { return mean_edge_; }
    Vec3 centroid(uint32_t t) const;
    // The walk's data for crossing edge e of triangle t (an edge with a
    // neighbour; built at load).
    const EdgeCrossing& crossing(uint32_t t, int e) const { return crossings_[3 * size_t(t) + size_t(e)]; }

    Vec3 point(uint32_t t, double u, double v) const {
        const FilmTriangle& f = tris_[t];
        return f.a + u * f.e1 + v * f.e2;
    }
    // In-plane gradient (1/m times g) of the normal gravity g_n = -g . N
    // over triangle t, N the normal interpolated linearly from the vertex
    // normals: zero on a plane, g sin(phi) / R up a sphere of radius R. The
    // film's pressure -grad(g_n h) needs it on curved faces (docs/physics.md).
    Vec3 normal_gravity_gradient(uint32_t t, const Vec3& g) const { return -(normal_gradient_[t].transpose() * g); }
    // The same for every triangle into its record's gn_gradient, for g (the
    // step reads it with the triangle instead of the 72 bytes of dN/dx);
    // only work where g changed. Not thread-safe: call before the parallel
    // pass.
    void use_gravity(const Vec3& g);

    // (u, v) of the projection of p onto the plane of t (not clamped).
    void uv_of(uint32_t t, const Vec3& p, double& u, double& v) const {
        const FilmTriangle& f = tris_[t];
        Vec3 d = p - f.a;
        u = d.dot(f.b1);
        v = d.dot(f.b2);
    }

private:
    void build_normal_gradients();

    std::string name_;
    sdk::HugeVector<FilmTriangle> tris_;
    sdk::HugeVector<EdgeCrossing> crossings_;  // 3 per triangle; open edges' left default
    std::vector<double> vertices_;
    std::vector<uint32_t> indices_;
    double mean_edge_ = 0.0;
    // Per triangle dN/dx: sum over its vertices of N_k (grad lambda_k)^T,
    // N_k the vertex normals (angle-weighted), lambda_k the barycentric
    // coordinates (grad: -b1 - b2, b1, b2). Zero for a degenerate triangle.
    std::vector<Eigen::Matrix3d> normal_gradient_;
    Vec3 gn_gravity_ = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
};

// Clamp (u, v) into the closed triangle u >= 0, v >= 0, u + v <= 1 (the
// nearest point in the (u, v) plane; used only to remove rounding).
inline void clamp_uv(double& u, double& v) {
    if (u < 0) u = 0;
    if (v < 0) v = 0;
    double s = u + v;
    if (s > 1) {
        u /= s;
        v = 1.0 - u;
    }
}

}  // namespace fountain::surface
