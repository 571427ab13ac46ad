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
    explicit MeshSearch(const FilmMesh& mesh);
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

private:
    const FilmMesh& mesh_;
    std::vector<int> bt_indices_;
    std::unique_ptr<btTriangleIndexVertexArray> arrays_;
    std::unique_ptr<btBvhTriangleMeshShape> shape_;
    double start_box_ = 0;  // half size of the first nearest-point query box
};

}  // namespace fountain::surface
