#include "mesh_search.hpp"

#include <BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <BulletCollision/CollisionShapes/btTriangleIndexVertexArray.h>
#include <BulletCollision/NarrowPhaseCollision/btRaycastCallback.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include <algorithm>
#include <array>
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

MeshSearch::MeshSearch(const FilmMesh& mesh, bool cells) : mesh_(mesh) {
    bt_indices_.assign(mesh.indices().begin(), mesh.indices().end());
    arrays_ = std::make_unique<btTriangleIndexVertexArray>(
        int(mesh.triangle_count()), bt_indices_.data(), int(3 * sizeof(int)), int(mesh.vertices().size() / 3),
        const_cast<btScalar*>(mesh.vertices().data()), int(3 * sizeof(btScalar)));
    shape_ = std::make_unique<btBvhTriangleMeshShape>(arrays_.get(), true, true);
    start_box_ = mesh.mean_edge_length();
    if (cells) build_cells();
}

namespace {

// Cells of a coordinate (clamped): floor((x - lo) * per), the same map for
// the triangles' bounds and the segments', so bounds that meet (in the
// reals) give cell ranges that meet.
int cell_of(double x, double lo, double per, int n) {
    return int(std::clamp(std::floor((x - lo) * per), 0.0, double(n - 1)));
}

}  // namespace

size_t MeshSearch::Cells::range(const Vec3& a, const Vec3& b, int* r0, int* r1) const {
    size_t cells = 1;
    for (int d = 0; d < 3; ++d) {
        r0[d] = cell_of(a[d], lo[d], per[d], n[d]), r1[d] = cell_of(b[d], lo[d], per[d], n[d]);
        cells *= size_t(r1[d] - r0[d] + 1);
    }
    return cells;
}

void MeshSearch::build_cells() {
    const std::vector<double>& v = mesh_.vertices();
    const std::vector<uint32_t>& idx = mesh_.indices();
    if (idx.empty() || !(start_box_ > 0)) return;
    // Each triangle's bounds grown by a thousandth of their size, more than
    // the distance outside an edge that Bullet's ray test accepts (1e-4 of
    // the triangle's height; beyond a sliver's sharp corner 2e-4 of its
    // longest edge) and the rounding of its hit point, and by a billionth of
    // the mesh's size and of its coordinates' (a far mesh's hit point
    // rounds by more).
    std::vector<std::array<Vec3, 2>> box(idx.size() / 3);
    Vec3 lo = Vec3::Constant(INFINITY), hi = -lo;
    for (size_t t = 0; t < box.size(); ++t) {
        Vec3 a = Vec3::Constant(INFINITY), b = -a;
        for (int k = 0; k < 3; ++k) {
            const Vec3 p(v[3 * idx[3 * t + k]], v[3 * idx[3 * t + k] + 1], v[3 * idx[3 * t + k] + 2]);
            a = a.cwiseMin(p), b = b.cwiseMax(p);
        }
        const double grow = 1e-3 * (b - a).maxCoeff();
        box[t] = {a - Vec3::Constant(grow), b + Vec3::Constant(grow)};
        lo = lo.cwiseMin(box[t][0]), hi = hi.cwiseMax(box[t][1]);
    }
    if (!lo.allFinite() || !hi.allFinite()) return;
    const double grow = 1e-9 * ((hi - lo).norm() + lo.cwiseAbs().cwiseMax(hi.cwiseAbs()).maxCoeff());
    for (auto& b : box) b[0] -= Vec3::Constant(grow), b[1] += Vec3::Constant(grow);
    lo -= Vec3::Constant(grow), hi += Vec3::Constant(grow);
    // About a mean edge a side, at most 2^22 cells (512 KiB of bits), and
    // coarser while marking the triangles' cells would take more than 2^24
    // steps (a few long triangles among many short ones).
    Cells c;
    c.lo = lo, c.hi = hi;
    for (double side = start_box_;; side *= 2) {
        const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(side));
        if ((extent / side).array().ceil().prod() > double(1 << 22)) continue;
        for (int d = 0; d < 3; ++d) {
            c.n[d] = std::max(1, int(std::ceil(extent[d] / side)));
            c.per[d] = c.n[d] / extent[d];
        }
        size_t steps = 0;
        int r0[3], r1[3];
        for (const auto& b : box) steps += c.range(b[0], b[1], r0, r1);
        if (steps <= size_t(1) << 24 || (c.n[0] == 1 && c.n[1] == 1 && c.n[2] == 1)) break;
    }
    c.bits.assign((size_t(c.n[0]) * c.n[1] * c.n[2] + 63) / 64, 0);
    for (const auto& b : box) {
        int r0[3], r1[3];
        c.range(b[0], b[1], r0, r1);
        for (int z = r0[2]; z <= r1[2]; ++z)
            for (int y = r0[1]; y <= r1[1]; ++y)
                for (int x = r0[0]; x <= r1[0]; ++x) {
                    const size_t i = c.index(x, y, z);
                    c.bits[i / 64] |= uint64_t(1) << (i % 64);
                }
    }
    cells_ = std::move(c);
}

bool MeshSearch::near(const Vec3& from, const Vec3& to) const {
    const Cells& c = cells_;
    if (c.bits.empty() || !from.allFinite() || !to.allFinite()) return true;  // (Bullet's answer)
    const Vec3 a = from.cwiseMin(to), b = from.cwiseMax(to);
    if ((b.array() < c.lo.array()).any() || (a.array() > c.hi.array()).any()) return false;  // beside every triangle
    int r0[3], r1[3];
    if (c.range(a, b, r0, r1) > 64) return true;  // a long segment: Bullet's walk
    for (int z = r0[2]; z <= r1[2]; ++z)
        for (int y = r0[1]; y <= r1[1]; ++y)
            for (int x = r0[0]; x <= r1[0]; ++x) {
                const size_t i = c.index(x, y, z);
                if (c.bits[i / 64] >> (i % 64) & 1) return true;
            }
    return false;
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
    if (!near(from, end)) return false;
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
