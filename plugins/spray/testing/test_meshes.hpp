// Meshes for spray tests and benchmarks, built by hand (shared vertices,
// normals from winding, bounds), so the tests do not follow changes in the
// core's mesh loader. Spray needs no adjacency: neighbours are FTN_NONE.
#pragma once

#include <fountain/plugin.h>

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace fountain::spray::kit {

struct TestMesh {
    std::string name;
    std::vector<double> vertices;     // 3 per vertex
    std::vector<uint32_t> triangles;  // 3 per triangle
    std::vector<double> normals;      // 3 per triangle
    std::vector<uint32_t> neighbors;
    std::vector<uint8_t> neighbor_edges;
    double restitution = 0.2, friction = 0.3;
    bool sink = false;
    TestMesh(std::string name, std::vector<double> vertices, std::vector<uint32_t> triangles);
    // A view for the ABI, valid while this mesh lives unchanged.
    ftn_mesh view() const;
};

// Square [-half, half]^2 at height z, normal +z.
TestMesh plane_mesh(const std::string& name, double z, double half);

// Square of side 2 half through the origin, tilted by `angle` (rad) about
// the y axis: it descends towards +x.
TestMesh incline_mesh(const std::string& name, double angle, double half);

// Closed box [lo, hi], 12 triangles, normals outwards.
TestMesh box_mesh(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

// A random heightfield surface over [0, size]^2: n x n cells, heights
// base + amplitude * u with u uniform in [0, 1) per node (fountain RNG).
class BumpyGround {
public:
    BumpyGround(int n, double size, double base, double amplitude, uint64_t seed);
    TestMesh mesh(const std::string& name) const;
    // Height of the triangulated surface at (x, y) inside [0, size]^2.
    double height(double x, double y) const;
    double size() const { return size_; }

private:
    double node(int i, int j) const { return z_[size_t(j) * (n_ + 1) + i]; }
    int n_;
    double size_, cell_;
    std::vector<double> z_;
};

}  // namespace fountain::spray::kit
