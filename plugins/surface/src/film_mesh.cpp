#include "film_mesh.hpp"

#include <fountain/module.hpp>

#include <cmath>

namespace fountain::surface {

FilmMesh::FilmMesh(const ftn_mesh& m, const std::string& name) : name_(name) {
    if (m.triangle_count == 0 || !m.triangles || !m.vertices)
        throw sdk::Error("geometry '" + name + "' has no triangles");
    if (!m.neighbors || !m.neighbor_edges)
        throw sdk::Error("geometry '" + name + "' has no adjacency (the host must weld it)");
    vertices_.assign(m.vertices, m.vertices + 3 * size_t(m.vertex_count));
    indices_.assign(m.triangles, m.triangles + 3 * size_t(m.triangle_count));
    tris_.resize(m.triangle_count);
    double edge_sum = 0.0;
    auto vert = [&](uint32_t i) { return Vec3(m.vertices[3 * i], m.vertices[3 * i + 1], m.vertices[3 * i + 2]); };
    for (uint32_t t = 0; t < m.triangle_count; ++t) {
        FilmTriangle& f = tris_[t];
        const uint32_t* idx = m.triangles + 3 * size_t(t);
        for (int k = 0; k < 3; ++k)
            if (idx[k] >= m.vertex_count)
                throw sdk::Error("geometry '" + name + "': triangle " + std::to_string(t) +
                                 " names vertex " + std::to_string(idx[k]) + " of " +
                                 std::to_string(m.vertex_count));
        f.a = vert(idx[0]);
        f.e1 = vert(idx[1]) - f.a;
        f.e2 = vert(idx[2]) - f.a;
        Vec3 c = f.e1.cross(f.e2);
        double area2 = c.norm();
        edge_sum += f.e1.norm() + f.e2.norm() + (f.e2 - f.e1).norm();
        // Gram matrix of (e1, e2); its inverse gives the dual basis.
        double g11 = f.e1.dot(f.e1), g12 = f.e1.dot(f.e2), g22 = f.e2.dot(f.e2);
        double det = g11 * g22 - g12 * g12;
        f.degenerate = !(area2 > 1e-14 * (g11 + g22)) || !(det > 0);
        if (f.degenerate) {
            f.n = Vec3::UnitZ();
            f.b1 = f.b2 = Vec3::Zero();
        } else {
            f.n = c / area2;
            f.b1 = (g22 * f.e1 - g12 * f.e2) / det;
            f.b2 = (g11 * f.e2 - g12 * f.e1) / det;
        }
        for (int e = 0; e < 3; ++e) {
            uint32_t nb = m.neighbors[3 * size_t(t) + e];
            uint8_t ne = m.neighbor_edges[3 * size_t(t) + e];
            if (nb != FTN_NONE && (nb >= m.triangle_count || ne > 2))
                throw sdk::Error("geometry '" + name + "': bad neighbour of triangle " + std::to_string(t));
            f.neighbor[e] = nb;
            f.neighbor_edge[e] = nb == FTN_NONE ? 0 : ne;
            // Consistent winding: the neighbour's edge starts where ours ends.
            f.reversed[e] = nb != FTN_NONE && m.triangles[3 * size_t(nb) + ne] == idx[(e + 1) % 3];
        }
    }
    // A particle can do nothing on a degenerate triangle: treat edges into
    // one as open, so it falls off there instead of sticking.
    for (FilmTriangle& f : tris_)
        for (int e = 0; e < 3; ++e)
            if (f.neighbor[e] != FTN_NONE && tris_[f.neighbor[e]].degenerate) f.neighbor[e] = FTN_NONE;
    mean_edge_ = edge_sum / (3.0 * m.triangle_count);
    crossings_.resize(3 * size_t(m.triangle_count));
    for (uint32_t t = 0; t < m.triangle_count; ++t)
        for (int e = 0; e < 3; ++e)
            if (const uint32_t nb = tris_[t].neighbor[e]; nb != FTN_NONE)
                crossings_[3 * size_t(t) + e] = edge_crossing(tris_[t], e, tris_[nb], centroid(t), centroid(nb));
    build_normal_gradients();
}

// Vertex normals weighted by the triangles' angles at the vertex (a mesh
// of a smooth surface then gets the surface's normals, whatever its
// triangulation), and from them each triangle's dN/dx.
void FilmMesh::build_normal_gradients() {
    const uint32_t nv = uint32_t(vertices_.size() / 3);
    std::vector<Vec3> vn(nv, Vec3::Zero());
    for (uint32_t t = 0; t < triangle_count(); ++t) {
        const FilmTriangle& f = tris_[t];
        if (f.degenerate) continue;
        const Vec3 p[3] = {f.a, f.a + f.e1, f.a + f.e2};
        for (int k = 0; k < 3; ++k) {
            Vec3 u = p[(k + 1) % 3] - p[k], w = p[(k + 2) % 3] - p[k];
            double angle = std::atan2(u.cross(w).norm(), u.dot(w));
            vn[indices_[3 * size_t(t) + k]] += angle * f.n;
        }
    }
    for (Vec3& n : vn)
        if (double len = n.norm(); len > 0) n /= len;
    normal_gradient_.assign(triangle_count(), Eigen::Matrix3d::Zero());
    for (uint32_t t = 0; t < triangle_count(); ++t) {
        const FilmTriangle& f = tris_[t];
        if (f.degenerate) continue;
        const uint32_t* idx = &indices_[3 * size_t(t)];
        const Vec3 grad[3] = {-(f.b1 + f.b2), f.b1, f.b2};
        for (int k = 0; k < 3; ++k) normal_gradient_[t] += vn[idx[k]] * grad[k].transpose();
    }
}

void FilmMesh::use_gravity(const Vec3& g) {
    if (g != gn_gravity_) {
        for (uint32_t t = 0; t < triangle_count(); ++t) tris_[t].gn_gradient = normal_gravity_gradient(t, g);
        gn_gravity_ = g;
    }
}

Vec3 FilmMesh::centroid(uint32_t t) const {
    const FilmTriangle& f = tris_[t];
    return f.a + (f.e1 + f.e2) / 3.0;
}

}  // namespace fountain::surface
