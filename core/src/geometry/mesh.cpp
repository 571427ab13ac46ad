// build_mesh: weld, clean, normals, bounds, adjacency; Mesh::view.
#include "geometry/mesh.hpp"

#include "geometry/adjacency.hpp"
#include "geometry/weld.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstring>
#include <utility>

namespace fountain::geometry {
namespace {

Eigen::Vector3d vertex(const std::vector<double>& v, uint32_t i) { return {v[3 * i], v[3 * i + 1], v[3 * i + 2]}; }

// A triangle whose doubled area is below this fraction of its longest edge
// squared has no usable normal (its height is ~1e-12 of its length).
constexpr double kDegenerateRatio = 1e-12;

// Drops every triangle on the same three vertices as an earlier one (any
// order or winding); returns how many. Sorting keeps it deterministic.
size_t remove_duplicates(std::vector<uint32_t>& tris) {
    const size_t n = tris.size() / 3;
    std::vector<std::pair<std::array<uint32_t, 3>, uint32_t>> keys(n);
    for (size_t t = 0; t < n; ++t) {
        std::array<uint32_t, 3> k = {tris[3 * t], tris[3 * t + 1], tris[3 * t + 2]};
        std::sort(k.begin(), k.end());
        keys[t] = {k, static_cast<uint32_t>(t)};
    }
    std::sort(keys.begin(), keys.end());
    std::vector<bool> drop(n, false);
    for (size_t i = 1; i < n; ++i)
        if (keys[i].first == keys[i - 1].first) drop[keys[i].second] = true;  // the first in input order survives
    size_t out = 0;
    for (size_t t = 0; t < n; ++t) {
        if (drop[t]) continue;
        std::copy_n(&tris[3 * t], 3, &tris[3 * out]);
        ++out;
    }
    tris.resize(3 * out);
    return n - out;
}

}  // namespace

Mesh build_mesh(std::string name, const std::vector<double>& vertices, const std::vector<uint32_t>& triangles,
                double tolerance) {
    const std::string label = "mesh '" + name + "'";
    if (triangles.size() % 3 != 0)
        throw GeometryError(label + ": triangle index array length " + std::to_string(triangles.size()) +
                            " is not a multiple of 3");
    const WeldResult weld = weld_vertices(label, vertices, tolerance);
    const size_t input_vertices = weld.remap.size();

    Mesh mesh;
    mesh.name = std::move(name);
    mesh.report.input_vertices = input_vertices;

    // Remap to welded indices; drop degenerate triangles.
    std::vector<uint32_t> kept;
    kept.reserve(triangles.size());
    for (size_t t = 0; t < triangles.size() / 3; ++t) {
        std::array<uint32_t, 3> c;
        for (int k = 0; k < 3; ++k) {
            const uint32_t i = triangles[3 * t + k];
            if (i >= input_vertices)
                throw GeometryError(label + ": triangle " + std::to_string(t) + " refers to vertex " +
                                    std::to_string(i) + " but there are only " + std::to_string(input_vertices));
            c[k] = weld.remap[i];
        }
        const Eigen::Vector3d a = vertex(weld.vertices, c[0]), b = vertex(weld.vertices, c[1]),
                              d = vertex(weld.vertices, c[2]);
        const double longest2 = std::max({(b - a).squaredNorm(), (d - b).squaredNorm(), (a - d).squaredNorm()});
        const double area2 = (b - a).cross(d - a).norm();
        if (c[0] == c[1] || c[1] == c[2] || c[2] == c[0] || !(area2 > kDegenerateRatio * longest2)) {
            ++mesh.report.degenerate_triangles;
            continue;
        }
        kept.insert(kept.end(), c.begin(), c.end());
    }
    mesh.report.duplicate_triangles = remove_duplicates(kept);
    if (kept.empty())
        throw GeometryError(label + ": no usable triangle (" + std::to_string(triangles.size() / 3) +
                            " given, " + std::to_string(mesh.report.degenerate_triangles) + " degenerate)");

    // Keep only vertices that a triangle uses, in order of first use.
    std::vector<uint32_t> compact(weld.vertices.size() / 3, FTN_NONE);
    for (uint32_t& i : kept) {
        if (compact[i] == FTN_NONE) {
            compact[i] = static_cast<uint32_t>(mesh.vertices.size() / 3);
            mesh.vertices.insert(mesh.vertices.end(), &weld.vertices[3 * i], &weld.vertices[3 * i] + 3);
        }
        i = compact[i];
    }
    mesh.triangles = std::move(kept);
    mesh.report.welded_vertices = mesh.vertex_count();

    const uint32_t nt = mesh.triangle_count();
    mesh.normals.resize(3 * size_t(nt));
    for (uint32_t t = 0; t < nt; ++t) {
        const Eigen::Vector3d a = vertex(mesh.vertices, mesh.triangles[3 * t]);
        const Eigen::Vector3d b = vertex(mesh.vertices, mesh.triangles[3 * t + 1]);
        const Eigen::Vector3d c = vertex(mesh.vertices, mesh.triangles[3 * t + 2]);
        const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
        std::memcpy(&mesh.normals[3 * size_t(t)], n.data(), 3 * sizeof(double));
    }
    const auto pts = Eigen::Map<const Eigen::Matrix3Xd>(mesh.vertices.data(), 3, mesh.vertex_count());
    mesh.bounds_min = pts.rowwise().minCoeff();
    mesh.bounds_max = pts.rowwise().maxCoeff();

    Adjacency adj = build_adjacency(mesh.triangles);
    mesh.neighbors = std::move(adj.neighbors);
    mesh.neighbor_edges = std::move(adj.neighbor_edges);
    MeshReport& r = mesh.report;
    r.open_edges = adj.open_edges;
    r.nonmanifold_edges = adj.nonmanifold_edges;
    r.inconsistent_edges = adj.inconsistent_edges;
    const std::pair<size_t, const char*> findings[] = {
        {r.degenerate_triangles, "degenerate triangles (zero area or a repeated vertex after welding) removed"},
        {r.duplicate_triangles, "duplicate triangles (same three vertices as an earlier one) removed"},
        {r.open_edges, "open edges (used by one triangle): particles fall off there"},
        {r.nonmanifold_edges, "non-manifold edges (shared by three or more triangles) treated as open"},
        {r.inconsistent_edges, "edges where the winding flips (normals on either side disagree)"},
    };
    for (const auto& [count, what] : findings)
        if (count) r.warnings.push_back(label + ": " + std::to_string(count) + " " + what);
    return mesh;
}

ftn_mesh Mesh::view() const {
    ftn_mesh m{};
    m.struct_size = sizeof(ftn_mesh);
    m.name = name.c_str();
    m.vertex_count = vertex_count();
    m.vertices = vertices.data();
    m.triangle_count = triangle_count();
    m.triangles = triangles.data();
    m.neighbors = neighbors.data();
    m.neighbor_edges = neighbor_edges.data();
    m.normals = normals.data();
    for (int k = 0; k < 3; ++k) {
        m.bounds_min[k] = bounds_min[k];
        m.bounds_max[k] = bounds_max[k];
    }
    m.restitution = restitution;
    m.friction = friction;
    m.sink = sink ? 1u : 0u;
    return m;
}

}  // namespace fountain::geometry
