#include "collider_set.hpp"

#include "hot_clones.hpp"

#include <fountain/module.hpp>

#include <btBulletCollisionCommon.h>
#include <BulletCollision/NarrowPhaseCollision/btRaycastCallback.h>

#include <cmath>

static_assert(sizeof(btScalar) == sizeof(double), "spray needs double-precision Bullet (bullet-float64)");

namespace fountain::spray {

namespace {

// Keeps the closest triangle; returning the fraction clips the ray there, so
// farther triangles are skipped.
struct ClosestTriangle : btTriangleRaycastCallback {
    ClosestTriangle(const btVector3& from, const btVector3& to, double best)
        : btTriangleRaycastCallback(from, to, kF_None) {
        m_hitFraction = best;
    }
    btScalar reportHit(const btVector3& normal, btScalar fraction, int, int triangle) override {
        hit_normal = normal;
        hit_triangle = triangle;
        return fraction;
    }
    btVector3 hit_normal{0, 0, 0};
    int hit_triangle = -1;
};

void check_mesh(const ftn_mesh& m) {
    const std::string name = m.name ? m.name : "?";
    if (m.triangle_count == 0 || !m.triangles || !m.vertices)
        throw sdk::Error("spray: collider geometry '" + name + "' has no triangles");
    for (uint32_t i = 0; i < 3 * m.triangle_count; ++i)
        if (m.triangles[i] >= m.vertex_count)
            throw sdk::Error("spray: collider geometry '" + name + "' has a triangle with vertex index " +
                             std::to_string(m.triangles[i]) + " >= vertex count " + std::to_string(m.vertex_count));
    for (uint32_t i = 0; i < 3 * m.vertex_count; ++i)
        if (!std::isfinite(m.vertices[i]))
            throw sdk::Error("spray: collider geometry '" + name + "' has a non-finite vertex coordinate");
}

}  // namespace

ColliderSet::Entry::Entry(const ColliderSpec& spec)
    : name(spec.mesh.name ? spec.mesh.name : ""), material(spec.material), mesh(spec.mesh),
      grid((check_mesh(spec.mesh), spec.mesh)) {
    const ftn_mesh& m = spec.mesh;
    btIndexedMesh part;
    part.m_numTriangles = int(m.triangle_count);
    part.m_triangleIndexBase = reinterpret_cast<const unsigned char*>(m.triangles);
    part.m_triangleIndexStride = 3 * sizeof(uint32_t);
    part.m_numVertices = int(m.vertex_count);
    part.m_vertexBase = reinterpret_cast<const unsigned char*>(m.vertices);
    part.m_vertexStride = 3 * sizeof(double);
    part.m_indexType = PHY_INTEGER;  // uint32 indices, all < 2^31 (checked by the vertex count)
    part.m_vertexType = PHY_DOUBLE;
    arrays = std::make_unique<btTriangleIndexVertexArray>();
    arrays->addIndexedMesh(part, PHY_INTEGER);
    shape = std::make_unique<btBvhTriangleMeshShape>(arrays.get(), /*useQuantizedAabbCompression=*/true);
    object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape.get());
    object->setWorldTransform(btTransform::getIdentity());
}

ColliderSet::Entry::~Entry() = default;

ColliderSet::ColliderSet(const std::vector<ColliderSpec>& specs) {
    config_ = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
    broadphase_ = std::make_unique<btDbvtBroadphase>();
    world_ = std::make_unique<btCollisionWorld>(dispatcher_.get(), broadphase_.get(), config_.get());
    lo_ = Eigen::Vector3d::Constant(INFINITY);
    hi_ = Eigen::Vector3d::Constant(-INFINITY);
    for (const ColliderSpec& spec : specs) {
        if (spec.mesh.vertex_count >= (1u << 31))
            throw sdk::Error(std::string("spray: collider geometry '") + spec.mesh.name + "' has too many vertices");
        auto e = std::make_unique<Entry>(spec);
        world_->addCollisionObject(e->object.get(), btBroadphaseProxy::StaticFilter, btBroadphaseProxy::AllFilter);
        lo_ = lo_.cwiseMin(e->grid.lo());
        hi_ = hi_.cwiseMax(e->grid.hi());
        entries_.push_back(std::move(e));
    }
    size_t triangles = 0;
    for (const auto& e : entries_) triangles += e->mesh.triangle_count;
    if (triangles > kContactTriangle)  // contact words hold a triangle in 30 bits
        throw sdk::Error("spray: the colliders have " + std::to_string(triangles) + " triangles, more than " +
                         std::to_string(kContactTriangle));
    // Far above the rounding of a hit point and of Bullet's ray-box test
    // (answer()).
    if (!entries_.empty())
        ray_margin_ = 1e-9 * ((hi_ - lo_).maxCoeff() + lo_.cwiseAbs().cwiseMax(hi_.cwiseAbs()).maxCoeff());
    std::vector<ContactRegions::Source> sources;
    for (size_t i = 0; i < entries_.size(); ++i) sources.push_back({&entries_[i]->mesh, entries_[i]->shape.get(), short2(i)});
    regions_ = std::make_unique<ContactRegions>(sources, entries_.empty() ? 0.0 : (hi_ - lo_).maxCoeff());
}

ColliderSet::~ColliderSet() {
    for (auto& e : entries_) world_->removeCollisionObject(e->object.get());
}

bool ColliderSet::first_hit(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Hit& hit, size_t* queries,
                            bool may_hit_passed) const {
    const Eigen::Vector3d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    const btVector3 from(a.x(), a.y(), a.z()), to(b.x(), b.y(), b.z());
    double best = 1.0;
    bool found = false;
    for (size_t i = 0; i < entries_.size(); ++i) {
        const Entry& e = *entries_[i];
        if (may_hit_passed ? (hi.array() < e.grid.lo().array()).any() || (lo.array() > e.grid.hi().array()).any()
                           : !e.grid.may_touch(a, b))
            continue;
        if (queries) ++*queries;
        ClosestTriangle cb(from, to, best);
        // Short segments: the BVH's box query over the segment's bounds is
        // ~1.8x faster than its ray walk (measured, bench/RESULTS.md); long
        // ones would gather too many triangles that way. (ContactRegions'
        // short2 is this bound.)
        if ((b - a).squaredNorm() < short2(i))
            e.shape->processAllTriangles(&cb, btVector3(lo.x(), lo.y(), lo.z()), btVector3(hi.x(), hi.y(), hi.z()));
        else
            e.shape->performRaycast(&cb, from, to);
        if (cb.hit_triangle >= 0 && cb.m_hitFraction < best) {
            best = cb.m_hitFraction;
            hit.fraction = best;
            hit.normal = {cb.hit_normal.x(), cb.hit_normal.y(), cb.hit_normal.z()};
            hit.collider = uint32_t(i);
            hit.triangle = uint32_t(cb.hit_triangle);
            found = true;
        }
    }
    return found;
}

// (Inlined: contact_hit's loop runs several times a drop-step.)
__attribute__((always_inline)) inline void ColliderSet::nearest(uint32_t u, const Eigen::Vector3d& a,
                                                                 const Eigen::Vector3d& b, Nearest& n) const {
    const ContactRegions& r = *regions_;
    const uint32_t c = r.collider_of(u);
    const ftn_mesh& m = entries_[c]->mesh;
    const uint32_t local = u - r.first(c);
    // The vertices as the BVH hands them over (mesh scaling 1).
    btVector3 tri[3];
    for (int j = 0; j < 3; ++j) {
        const double* p = m.vertices + 3 * size_t(m.triangles[3 * size_t(local) + j]);
        tri[j].setValue(p[0], p[1], p[2]);
    }
    ClosestTriangle cb(btVector3(a.x(), a.y(), a.z()), btVector3(b.x(), b.y(), b.z()), 1.0);
    cb.btTriangleRaycastCallback::processTriangle(tri, 0, int(local));
    if (cb.hit_triangle < 0) return;
    if (cb.m_hitFraction < n.best) {
        n.best = cb.m_hitFraction;
        n.winner = u;
        n.normal = {cb.hit_normal.x(), cb.hit_normal.y(), cb.hit_normal.z()};
        n.tie = false;
    } else if (cb.m_hitFraction == n.best) {
        n.tie = true;
    }
}

FOUNTAIN_SPRAY_HOT ContactQuery ColliderSet::answer(const Nearest& n, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                        Hit& hit) const {
    if (n.winner == kNoContact) return ContactQuery::Miss;
    if (n.tie) return ContactQuery::Unknown;
    const ContactRegions& r = *regions_;
    const uint32_t c = r.collider_of(n.winner);
    const ftn_mesh& m = entries_[c]->mesh;
    const uint32_t local = n.winner - r.first(c);
    Eigen::Vector3d tlo = Eigen::Vector3d::Constant(INFINITY), thi = -tlo;
    for (int j = 0; j < 3; ++j) {
        const double* p = m.vertices + 3 * size_t(m.triangles[3 * size_t(local) + j]);
        const Eigen::Vector3d q(p[0], p[1], p[2]);
        tlo = tlo.cwiseMin(q);
        thi = thi.cwiseMax(q);
    }
    if ((b - a).squaredNorm() < short2(c)) {
        // Bullet's box query meets the winner only if the bounds overlap.
        if ((a.cwiseMax(b).array() < tlo.array()).any() || (a.cwiseMin(b).array() > thi.array()).any())
            return ContactQuery::Unknown;
    } else {
        // The ray walk reaches the winner's leaf if the hit point lies
        // inside its triangle's bounds by more than rounding: every box on
        // the way holds those bounds (quantised outwards), so the ray meets
        // each of them there.
        const Eigen::Vector3d p = a + n.best * (b - a);
        if (((p.array() - ray_margin_) <= tlo.array()).any() || ((p.array() + ray_margin_) >= thi.array()).any())
            return ContactQuery::Unknown;
    }
    hit.fraction = n.best;
    hit.normal = n.normal;
    hit.collider = c;
    hit.triangle = local;
    return ContactQuery::Hit;
}

FOUNTAIN_SPRAY_HOT ContactQuery ColliderSet::contact_hit(uint32_t t, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      Hit& hit) const {
    const ContactRegions& r = *regions_;
    if (!((b - a).squaredNorm() < r.short2(t))) return ContactQuery::Unknown;
    r.prefetch_list(t);
    // Inside the inner region t alone is tested.
    if (r.inside_inner(t, a, b)) {
        Nearest n;
        if (r.may_hit_own(t, a, b)) nearest(t, a, b, n);
        return answer(n, a, b, hit);
    }
    // Beside one of t's edges (inside the full region) t and the few
    // others there: no other listed triangle can be hit. Else the list, the
    // triangles whose bounds the segment's meet. (One loop for both: the
    // hot code stays small.)
    const ContactRegions::Listed* list = nullptr;
    uint32_t count = 0, few[1 + ContactRegions::kEdgeOthers];
    ContactRegions::Bounds bounds{};
    if (const uint32_t* others = r.beside_edge(t, a, b)) {
        few[count++] = t;
        for (uint32_t k = 0; k < ContactRegions::kEdgeOthers; ++k)
            if (others[k] != ContactRegions::kNoTriangle) few[count++] = others[k];
    } else {
        if (!r.inside(t, a, b)) return ContactQuery::Unknown;
        list = r.list(t);
        count = r.list_size(t);
        bounds = r.bounds(t, a, b);
    }
    Nearest n;
    for (uint32_t k = 0; k < count; ++k) {
        uint32_t u;
        if (list) {
            if (!ContactRegions::box_meets(list[k], bounds)) continue;
            u = list[k].triangle;
        } else {
            u = few[k];
        }
        // (t's plane from its region, read already.)
        if (u == t ? r.may_hit_own(t, a, b) : r.may_hit(u, a, b)) nearest(u, a, b, n);
    }
    return answer(n, a, b, hit);
}

FOUNTAIN_SPRAY_HOT ContactQuery ColliderSet::grid_hit(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Hit& hit,
                                   size_t* answered) const {
    if (!near_bounds(a, b)) return ContactQuery::Miss;
    const ContactRegions& r = *regions_;
    Nearest n;
    bool listed = false;
    for (size_t i = 0; i < entries_.size(); ++i) {
        uint32_t t[kGridList];
        size_t count;
        const OccupancyGrid::Reach reach = entries_[i]->grid.touched(a, b, t, kGridList, count);
        if (reach == OccupancyGrid::Reach::Clear) continue;
        if (reach == OccupancyGrid::Reach::Unsure) return ContactQuery::Unknown;
        listed = true;
        for (size_t k = 0; k < count; ++k) nearest(r.first(i) + t[k], a, b, n);
    }
    const ContactQuery q = answer(n, a, b, hit);
    if (answered && listed && q != ContactQuery::Unknown) ++*answered;
    return q;
}

}  // namespace fountain::spray
