// Welded triangle meshes with edge adjacency: what every module sees of the
// scene's geometry (as ftn_mesh views).
#pragma once

#include <fountain/plugin.h>

#include <Eigen/Core>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fountain::geometry {

// A mesh file that cannot be used; the message starts with the file name.
struct GeometryError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Scene transform: scale, then rotate about x, then y, then z (degrees),
// then translate: p' = T + Rz Ry Rx (S p).
struct Transform {
    Eigen::Vector3d translate = Eigen::Vector3d::Zero();
    Eigen::Vector3d rotate_deg = Eigen::Vector3d::Zero();
    Eigen::Vector3d scale = Eigen::Vector3d::Ones();
    Eigen::Vector3d apply(const Eigen::Vector3d& p) const;
    Eigen::Matrix3d linear() const;  // Rz Ry Rx S
    bool mirrors() const { return linear().determinant() < 0; }  // flips winding
};

// What welding and adjacency found; warnings are human-readable lines.
struct MeshReport {
    size_t input_vertices = 0;
    size_t welded_vertices = 0;
    size_t degenerate_triangles = 0;  // removed
    size_t duplicate_triangles = 0;   // same three vertices as an earlier one: removed
    size_t open_edges = 0;            // neighbour FTN_NONE, particles fall off
    size_t nonmanifold_edges = 0;     // more than two triangles: treated as open
    size_t inconsistent_edges = 0;    // both triangles run it the same way: winding flips there
    std::vector<std::string> warnings;
};

struct Mesh {
    std::string name;
    std::string source;               // file it came from ("" if built in code)
    std::vector<double> vertices;     // 3 per vertex, world space
    std::vector<uint32_t> triangles;  // 3 per triangle
    std::vector<uint32_t> neighbors;  // 3 per triangle, FTN_NONE if none
    std::vector<uint8_t> neighbor_edges;
    std::vector<double> normals;      // unit, 3 per triangle, from winding
    Eigen::Vector3d bounds_min = Eigen::Vector3d::Zero();
    Eigen::Vector3d bounds_max = Eigen::Vector3d::Zero();
    double restitution = 0.2;
    double friction = 0.3;
    bool sink = false;
    MeshReport report;

    uint32_t vertex_count() const { return static_cast<uint32_t>(vertices.size() / 3); }
    uint32_t triangle_count() const { return static_cast<uint32_t>(triangles.size() / 3); }
    // A view for the ABI; valid while this Mesh lives and is not modified.
    // Moving the Mesh (e.g. a std::vector<Mesh> growing) can invalidate
    // `name` (short-string storage): take views once the meshes are placed.
    ftn_mesh view() const;
};

// Weld vertices closer than `tolerance` (by quantised position), drop
// degenerate triangles, compute normals, bounds and adjacency.
Mesh build_mesh(std::string name, const std::vector<double>& vertices, const std::vector<uint32_t>& triangles,
                double tolerance = 1e-7);

// The mesh moved by `transform` and rebuilt (normals, bounds, adjacency);
// a mirroring transform reverses the winding so normals keep their side.
Mesh transform_mesh(const Mesh& mesh, const Transform& transform, double tolerance = 1e-7);

// Load with assimp (OBJ, PLY, STL, glTF, ...), apply the transform, weld.
// Throws GeometryError naming the file for a missing, empty, unreadable,
// non-mesh, NaN-vertex or zero-triangle file.
Mesh load_mesh(const std::string& name, const std::string& path, const Transform& transform,
               double tolerance = 1e-7);

}  // namespace fountain::geometry
