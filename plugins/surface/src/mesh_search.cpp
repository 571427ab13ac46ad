#include "mesh_search.hpp"

#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btTriangleIndexVertexArray.h>
#include <BulletCollision/NarrowPhaseCollision/btRaycastCallback.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <cmath>
#include <limits>

namespace fountain::surface {

namespace {

btVector3 bt(const Vec3& p) { return btVector3(p.x(), p.y(), p.z()); }

// Keeps the closest triangle met by an AABB query (Bullet's closest point
// on a triangle gives the barycentric coordinates).
struct NearestCallback : btTriangleCallback {
    btVector3 p;
    SurfacePoint best;
    double best_d2 = std::numeric_limits<double>::infinity();
    const FilmMesh* mesh = nullptr;
    btVoronoiSimplexSolver solver;

    void processTriangle(btVector3* tri, int, int index) override {
        if (mesh->tri(uint32_t(index)).degenerate) return;
        btSubSimplexClosestResult r;
        solver.closestPtPointTriangle(p, tri[0], tri[1], tri[2], r);
        double d2 = (r.m_closestPointOnSimplex - p).length2();
        if (d2 < best_d2 || (d2 == best_d2 && uint32_t(index) < best.triangle)) {
            best_d2 = d2;
            best.triangle = uint32_t(index);
            best.u = r.m_barycentricCoords[1];
            best.v = r.m_barycentricCoords[2];
        }
    }
};

// Bullet's ray-triangle test, entered only from the outer side of a plane
// and from a start clearly off it; keeps the earliest hit (ties: lowest index).
struct HitCallback : btTriangleRaycastCallback {
    double min_height;
    int triangle = -1;
    HitCallback(const btVector3& from, const btVector3& to, double h)
        : btTriangleRaycastCallback(from, to, kF_FilterBackfaces), min_height(h) {}

    void processTriangle(btVector3* tri, int part, int index) override {
        btVector3 n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        double len = n.length();
        if (!(len > 0)) return;
        if ((m_from - tri[0]).dot(n) / len <= min_height) return;
        btTriangleRaycastCallback::processTriangle(tri, part, index);
    }
    // Bullet calls this only for a fraction below the best so far, so the
    // first of equal hits in its (fixed) traversal order wins.
    btScalar reportHit(const btVector3&, btScalar fraction, int, int index) override {
        triangle = index;
        return fraction;
    }
};

}  // namespace

MeshSearch::MeshSearch(const FilmMesh& mesh) : mesh_(mesh) {
    bt_indices_.assign(mesh.indices().begin(), mesh.indices().end());
    arrays_ = std::make_unique<btTriangleIndexVertexArray>(
        int(mesh.triangle_count()), bt_indices_.data(), int(3 * sizeof(int)), int(mesh.vertices().size() / 3),
        const_cast<btScalar*>(mesh.vertices().data()), int(3 * sizeof(btScalar)));
    shape_ = std::make_unique<btBvhTriangleMeshShape>(arrays_.get(), true, true);
    start_box_ = mesh.mean_edge_length();
}

MeshSearch::~MeshSearch() = default;

SurfacePoint MeshSearch::nearest(const Vec3& p) const {
    btVector3 lo, hi;
    shape_->getAabb(btTransform::getIdentity(), lo, hi);
    // Any triangle closer than h overlaps the box p ± h: grow h until the
    // best distance found is within it, or the box holds the whole mesh.
    NearestCallback cb;
    cb.p = bt(p);
    cb.mesh = &mesh_;
    double whole = (hi - lo).length() + (cb.p - lo).length();
    for (double h = start_box_; ; h *= 2) {
        btVector3 half(h, h, h);
        shape_->processAllTriangles(&cb, cb.p - half, cb.p + half);
        if (cb.best.triangle != FTN_NONE && std::sqrt(cb.best_d2) <= h) break;
        if (h > whole) break;
    }
    SurfacePoint out = cb.best;
    if (out.triangle != FTN_NONE) {
        clamp_uv(out.u, out.v);
        out.distance = std::sqrt(cb.best_d2);
    }
    return out;
}

bool MeshSearch::first_hit(const Vec3& from, const Vec3& to, double min_start_height, SurfacePoint& hit) const {
    // Lengthen the segment by a hair: Bullet ignores a segment that ends
    // exactly on a plane, and the next one would start on it.
    Vec3 end = to + 1e-9 * (to - from);
    HitCallback cb(bt(from), bt(end), min_start_height);
    shape_->performRaycast(&cb, cb.m_from, cb.m_to);
    if (cb.triangle < 0) return false;
    uint32_t t = uint32_t(cb.triangle);
    Vec3 q = from + double(cb.m_hitFraction) * (end - from);
    hit.triangle = t;
    mesh_.uv_of(t, q, hit.u, hit.v);
    clamp_uv(hit.u, hit.v);  // Bullet accepts hits a hair outside an edge
    hit.distance = double(cb.m_hitFraction) * (end - from).norm();
    return true;
}

}  // namespace fountain::surface
