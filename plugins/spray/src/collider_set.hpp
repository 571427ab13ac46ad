// The scene meshes spray particles collide with: one btCollisionWorld holding
// one static btBvhTriangleMeshShape per collider (world-space meshes, identity
// transforms), built once. Queries are segment casts from a particle's old to
// its new position, so nothing tunnels at any speed.
//
// Queries go to the btBvhTriangleMeshShape directly (performRaycast, or
// processAllTriangles over the segment's bounds for short segments) with
// Bullet's ray-triangle callback: they only read the BVH, so many threads may
// cast at once (btCollisionWorld::rayTest shares a traversal stack in its
// broadphase and is not safe to call concurrently).
#pragma once

#include "contact_regions.hpp"
#include "occupancy_grid.hpp"

#include <fountain/plugin.h>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

class btCollisionWorld;
class btDefaultCollisionConfiguration;
class btCollisionDispatcher;
class btBroadphaseInterface;
class btCollisionObject;
class btTriangleIndexVertexArray;
class btBvhTriangleMeshShape;

namespace fountain::spray {

// How a collider responds to a hit.
struct Material {
    double restitution = 0.0;  // normal speed kept, 0..1
    double friction = 0.0;     // Coulomb coefficient of the impact impulse
    bool sink = false;         // absorbs (drains) what hits it
};

struct ColliderSpec {
    ftn_mesh mesh;  // world space; its arrays must outlive the ColliderSet
    Material material;
};

struct Hit {
    double fraction = 1.0;          // along the segment, in [0, 1)
    Eigen::Vector3d normal;         // unit, facing the segment's start
    uint32_t collider = FTN_NONE;   // index into the specs
    uint32_t triangle = FTN_NONE;   // LocalShapeInfo-style triangle index
};

// A cached query's outcome: the segment's hit, that it has none, or that
// the cache cannot tell (cast instead).
enum class ContactQuery { Unknown, Miss, Hit };

// A drop's last contact triangle (ContactRegions numbering), or none.
constexpr uint32_t kNoContact = FTN_NONE;
// The most triangles all colliders may have: a contact word holds one in
// 29 bits (spray_step.hpp).
constexpr uint32_t kContactTriangle = (1u << 29) - 1;

class ColliderSet {
public:
    explicit ColliderSet(const std::vector<ColliderSpec>& specs);
    ~ColliderSet();
    ColliderSet(const ColliderSet&) = delete;
    ColliderSet& operator=(const ColliderSet&) = delete;

    size_t size() const { return entries_.size(); }
    const std::string& name(size_t i) const { return entries_[i]->name; }
    const Material& material(size_t i) const { return entries_[i]->material; }
    const OccupancyGrid& grid(size_t i) const { return entries_[i]->grid; }
    // The union of the colliders' bounds (empty: lo > hi, when there are none).
    const Eigen::Vector3d& lo() const { return lo_; }
    const Eigen::Vector3d& hi() const { return hi_; }

    // Whether the segment a->b's bounds meet the union of the colliders'
    // bounds: the first, cheapest test, which most free flight fails.
    bool near_bounds(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
        const Eigen::Vector3d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
        return !((hi.array() < lo_.array()).any() || (lo.array() > hi_.array()).any());
    }

    // Broad phase: false when the segment a->b cannot touch any collider.
    bool may_hit(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
        if (!near_bounds(a, b)) return false;
        for (const auto& e : entries_)
            if (e->grid.may_touch(a, b)) return true;
        return false;
    }

    // The first hit along a->b (strict crossing of a triangle's plane), or
    // false. Only colliders whose broad phase lets the segment through are
    // queried (all whose bounds it meets, if the caller has just run
    // may_hit: the grids are conservative, so the hits are the same);
    // `queries`, if given, is increased by their number. Thread-safe.
    bool first_hit(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Hit& hit, size_t* queries = nullptr,
                   bool may_hit_passed = false) const;

    // The first hit along a->b, as first_hit() would give it, from triangle
    // t's contact region alone: without the broad phase or a BVH walk. The
    // region vouches for the segment when it lies inside it (only the
    // region's triangles can be hit there), it is short enough for
    // first_hit() to take Bullet's box query (which reaches every triangle
    // whose bounds the segment's bounds meet), the first hit is unique
    // (Bullet would keep whichever of a tie it meets first) and the
    // segment's bounds meet the hit triangle's. The region's triangles are
    // tested with Bullet's own ray-triangle test, so the hit has the cast's
    // bits. Thread-safe.
    ContactQuery contact_hit(uint32_t t, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Hit& hit) const;
    // The first hit along a->b, as first_hit() would give it after
    // may_hit(), from the grids alone: Miss where may_hit() is false or no
    // triangle the grids list for the segment (those of the marked cells
    // where it meets a slab, which include every triangle Bullet's test
    // can report) is hit; Hit where one of them is hit first and the cast
    // certainly reaches it (answer()); Unknown (may_hit() is true: cast)
    // otherwise. `answered`, if given, is increased when the lists
    // answered (a Hit, or a Miss past the slabs). Thread-safe.
    ContactQuery grid_hit(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Hit& hit,
                          size_t* answered = nullptr) const;
    // The contact triangle of a hit, in the regions' numbering.
    uint32_t contact_of(const Hit& hit) const { return regions_->first(hit.collider) + hit.triangle; }
    const ContactRegions& regions() const { return *regions_; }

private:
    // The nearest hit of Bullet's ray-triangle test over the triangles
    // (the regions' numbering) offered to nearest() in turn, each once.
    struct Nearest {
        double best = 1.0;
        uint32_t winner = kNoContact;
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        bool tie = false;  // another triangle is hit at the same fraction
    };
    void nearest(uint32_t u, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Nearest& n) const;
    // Nearest's hit where the cast would certainly give it, Miss where
    // there is none: the hit is unique (Bullet keeps whichever of a tie it
    // meets first) and the cast reaches its triangle: a short segment's box
    // query where the segment's bounds meet the triangle's, a long one's
    // ray walk where the hit point lies inside the triangle's bounds by
    // more than rounding (ray_margin_).
    ContactQuery answer(const Nearest& n, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Hit& hit) const;
    // Segments this short (squared) take Bullet's box query in collider i
    // (first_hit()).
    double short2(size_t i) const { return 16.0 * entries_[i]->grid.cell() * entries_[i]->grid.cell(); }
    static constexpr size_t kGridList = 32;  // triangles grid_hit() tests at most

    struct Entry {
        std::string name;
        Material material;
        ftn_mesh mesh;  // the spec's (arrays outlive the set)
        OccupancyGrid grid;
        std::unique_ptr<btTriangleIndexVertexArray> arrays;
        std::unique_ptr<btBvhTriangleMeshShape> shape;
        std::unique_ptr<btCollisionObject> object;
        Entry(const ColliderSpec& spec);
        ~Entry();
    };

    std::unique_ptr<btDefaultCollisionConfiguration> config_;
    std::unique_ptr<btCollisionDispatcher> dispatcher_;
    std::unique_ptr<btBroadphaseInterface> broadphase_;
    std::unique_ptr<btCollisionWorld> world_;
    std::vector<std::unique_ptr<Entry>> entries_;
    std::unique_ptr<ContactRegions> regions_;
    Eigen::Vector3d lo_, hi_;  // union of the colliders' grid bounds
    double ray_margin_ = 0.0;  // how far inside its triangle's bounds a hit answered for the ray walk lies
};

}  // namespace fountain::spray
