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

private:
    struct Entry {
        std::string name;
        Material material;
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
    Eigen::Vector3d lo_, hi_;  // union of the colliders' grid bounds
};

}  // namespace fountain::spray
