// Spatial queries on the film's mesh through Bullet's BVH
// (btBvhTriangleMeshShape): the nearest surface point of a new particle, and
// the first crossing of a step segment from the mesh's outer side (the
// spray -> surface entry test). Read-only after construction, so safe to
// call from many threads.
#pragma once

#include "film_mesh.hpp"

#include <memory>

class btTriangleIndexVertexArray;
class btBvhTriangleMeshShape;

namespace fountain::surface {

struct SurfacePoint {
    uint32_t triangle = FTN_NONE;
    double u = 0, v = 0;  // inside the closed triangle
    double distance = 0;
};

class MeshSearch {
public:
    // cells false: first_hit casts every segment (for tests: the same answers).
    explicit MeshSearch(const FilmMesh& mesh, bool cells = true);
    ~MeshSearch();
    MeshSearch(const MeshSearch&) = delete;
    MeshSearch& operator=(const MeshSearch&) = delete;

    // Nearest point of the mesh to p (ties: lowest triangle index).
    SurfacePoint nearest(const Vec3& p) const;

    // First triangle the segment from -> to crosses from its outer (normal)
    // side. A start closer than `min_start_height` to a triangle's plane
    // does not count as outside: a particle that has just left the surface
    // there is never taken back. Returns false if there is no crossing.
    bool first_hit(const Vec3& from, const Vec3& to, double min_start_height, SurfacePoint& hit) const;
    // False where the segment's bounds meet no cell that a triangle's bounds
    // (grown by more than Bullet's edge tolerance) meet: no triangle can be
    // hit there, and first_hit casts nothing.
    bool near(const Vec3& from, const Vec3& to) const;

private:
    // Cells of a grid over the mesh's bounds (about a mean edge a side), one
    // bit each: set where some triangle's grown bounds meet the cell. Most
    // spray drops fly clear of the film's mesh, and a cast through Bullet's
    // BVH costs a few hundred cycles where the bits cost a few loads.
    struct Cells {
        Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // the grown triangles' bounds
        Vec3 per = Vec3::Zero();                      // cells per metre from lo
        int n[3] = {0, 0, 0};
        std::vector<uint64_t> bits;
        // The cells of the box [a, b], clamped to the grid: r0 to r1 on each
        // axis; returns how many.
        size_t range(const Vec3& a, const Vec3& b, int* r0, int* r1) const;
        size_t index(int x, int y, int z) const { return (size_t(z) * n[1] + y) * n[0] + x; }
    };
    void build_cells();

    const FilmMesh& mesh_;
    std::vector<int> bt_indices_;
    std::unique_ptr<btTriangleIndexVertexArray> arrays_;
    std::unique_ptr<btBvhTriangleMeshShape> shape_;
    double start_box_ = 0;  // half size of the first nearest-point query box
    Cells cells_;           // empty: no filter
};

}  // namespace fountain::surface
