// Contact regions: what lets a drop that rests, slides or bounces on a mesh
// skip the full cast. For every collider triangle T a region around it (the
// prism over T grown about its incentre, a band of +-h along its normal) and
// the list of every triangle, of any collider, that could be hit inside it
// (T, the neighbours that reach in, anything else passing through). A
// segment that lies inside T's region can only be hit by those triangles, so
// testing them with Bullet's own ray-triangle test gives exactly the hit the
// cast would (see ColliderSet::contact_hit for the remaining conditions).
//
// Conservative like the occupancy grid: triangles are taken enlarged by 1e-3
// about their centroids (Bullet accepts hits slightly outside an edge), the
// region inflated by far more than rounding.
#pragma once

#include <fountain/huge_pages.hpp>

#include <fountain/plugin.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

class btBvhTriangleMeshShape;

namespace fountain::spray {

class ContactRegions {
public:
    static constexpr uint32_t kMaxList = 24;  // triangles a region may list; else it shrinks

    struct Source {
        const ftn_mesh* mesh;                  // world space
        const btBvhTriangleMeshShape* shape;   // its BVH (to find neighbours)
        double short2;                         // segments shorter than sqrt(short2) take Bullet's box query
    };
    // The colliders, and the largest extent of their union bounds.
    ContactRegions(const std::vector<Source>& sources, double extent);

    // Triangle numbers over all colliders: collider c's triangle k is
    // first(c) + k.
    uint32_t first(size_t collider) const { return first_[collider]; }
    uint32_t size() const { return uint32_t(region_.size()); }
    // (From the colliders' first numbers, a few words in cache, not from
    // t's region: a query of a region's list would read each listed
    // triangle's region for it.)
    uint32_t collider_of(uint32_t t) const {
        return uint32_t(std::upper_bound(first_.begin(), first_.end(), t) - first_.begin() - 1);
    }
    uint32_t local_of(uint32_t t) const { return t - first_[collider_of(t)]; }

    // Whether the segment a->b lies inside triangle t's region (false if t
    // has none).
    bool inside(uint32_t t, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
        const Region& r = region_[t];
        return r.count != 0 && contains(r, r.e, r.h, a) && contains(r, r.e, r.h, b);
    }
    // Whether it lies inside the inner region, where t alone can be hit.
    bool inside_inner(uint32_t t, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
        const Region& r = region_[t];
        return r.h_inner >= 0.0 && contains(r, r.e_inner, r.h_inner, a) && contains(r, r.e_inner, r.h_inner, b);
    }
    // Whether the segment a->b lies inside the edge region beside one edge
    // of t's inner region (the inner region's other two sides, a band along
    // the normal, a bound a little beyond that edge: a part of the full
    // region, where t and at most kEdgeOthers triangles beside it can be
    // hit); if so, those others (kNoTriangle where fewer).
    const uint32_t* beside_edge(uint32_t t, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
        const Region& r = region_[t];
        const double sa = r.n.dot(a) - r.d, sb = r.n.dot(b) - r.d;
        if (!(std::abs(sa) <= r.h_edge && std::abs(sb) <= r.h_edge)) return nullptr;
        const double a0 = r.m[0].dot(a), a1 = r.m[1].dot(a), a2 = r.m[2].dot(a);
        const double b0 = r.m[0].dot(b), b1 = r.m[1].dot(b), b2 = r.m[2].dot(b);
        const bool in0 = a0 <= r.e_inner[0] && b0 <= r.e_inner[0], in1 = a1 <= r.e_inner[1] && b1 <= r.e_inner[1],
                   in2 = a2 <= r.e_inner[2] && b2 <= r.e_inner[2];
        if (in1 && in2 && a0 <= r.e_edge[0] && b0 <= r.e_edge[0]) return r.others[0];
        if (in0 && in2 && a1 <= r.e_edge[1] && b1 <= r.e_edge[1]) return r.others[1];
        if (in0 && in1 && a2 <= r.e_edge[2] && b2 <= r.e_edge[2]) return r.others[2];
        return nullptr;
    }
    static constexpr uint32_t kEdgeOthers = 2, kNoTriangle = ~0u;
    // Whether a flight from p (on or next to t's plane) that rises at most
    // `height` off the plane and moves at most `travel` along it stays
    // inside t's region (false if t has none).
    bool holds(uint32_t t, const Eigen::Vector3d& p, double height, double travel) const {
        const Region& r = region_[t];
        if (r.count == 0 || !(std::abs(r.n.dot(p) - r.d) + height <= r.h)) return false;
        for (int k = 0; k < 3; ++k)
            if (!(r.m[k].dot(p) + travel <= r.e[k])) return false;
        return true;
    }
    // Triangle t's plane: unit normal, n.p on it, and the margin beyond
    // which Bullet's plane test certainly sees a point on one side.
    Eigen::Vector3d normal(uint32_t t) const { return {plane_[t].n[0], plane_[t].n[1], plane_[t].n[2]}; }
    double offset(uint32_t t) const { return plane_[t].d; }
    double plane_margin(uint32_t t) const { return plane_[t].margin; }
    // Whether p lies over triangle t as Bullet's test sees it (inside the
    // edges of the enlarged triangle).
    bool over(uint32_t t, const Eigen::Vector3d& p) const {
        const Region& r = region_[t];
        return r.m[0].dot(p) <= r.edge[0] && r.m[1].dot(p) <= r.edge[1] && r.m[2].dot(p) <= r.edge[2];
    }
    // Whether p lies inside t's inner region at least `margin` from its
    // sides (a path within `margin` of the chord through such points stays
    // in the region, where only t can be hit).
    bool deep_inside_inner(uint32_t t, const Eigen::Vector3d& p, double margin) const {
        const Region& r = region_[t];
        const double e[3] = {r.e_inner[0] - margin, r.e_inner[1] - margin, r.e_inner[2] - margin};
        return r.h_inner >= 0.0 && contains(r, e, r.h_inner, p);
    }
    // Segments at least this long (squared) take Bullet's ray walk in some
    // collider of t's list, whose hits the region cannot vouch for.
    double short2(uint32_t t) const { return region_[t].short2; }
    // One triangle that can be hit inside a region, with its bounds (the
    // enlarged triangle's, widened) in that region's frame: 16-bit steps
    // over the bounds of the region's list, so that a query's test of the
    // whole list reads a few adjacent cache lines, not each triangle's data.
    struct Listed {
        int16_t lo[3], hi[3];
        uint32_t triangle;
    };
    // A segment's bounds in a region's frame (rounded outwards, clamped).
    struct Bounds {
        int16_t lo[3], hi[3];
    };
    // The triangles that can be hit inside t's region.
    const Listed* list(uint32_t t) const { return list_.data() + region_[t].first; }
    // Starts fetching t's region's list (a query that goes on to it waits
    // less).
    void prefetch_list(uint32_t t) const { __builtin_prefetch(list(t)); }
    uint32_t list_size(uint32_t t) const { return region_[t].count; }
    // The bounds of the segment a->b in t's frame.
    Bounds bounds(uint32_t t, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
        const Region& r = region_[t];
        Bounds s;
        for (int k = 0; k < 3; ++k) {
            s.lo[k] = step_below(r.frame[k], r.frame[3], std::min(a[k], b[k]));
            s.hi[k] = step_above(r.frame[k], r.frame[3], std::max(a[k], b[k]));
        }
        return s;
    }
    // False only when Bullet's test of the listed triangle certainly fails
    // on a segment with these bounds: their bounds do not meet (a hit lies
    // on the segment and in the enlarged triangle). A cheap first test
    // before may_hit.
    static bool box_meets(const Listed& e, const Bounds& s) {
        return !(s.hi[0] < e.lo[0] || s.lo[0] > e.hi[0] || s.hi[1] < e.lo[1] || s.lo[1] > e.hi[1] ||
                 s.hi[2] < e.lo[2] || s.lo[2] > e.hi[2]);
    }
    // False only when Bullet's test of triangle t certainly fails on the
    // segment a->b: it stays strictly on one side of t's plane, or beyond
    // one edge of the enlarged triangle (its crossing lies outside).
    bool may_hit(uint32_t t, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
        const Plane& q = plane_[t];
        return may_cross(q.n, q.d, q.margin, a, b) && within_edges(region_[t], a, b);
    }
    // The same test, with the plane's copy in the region (for a query that
    // has read the region already: one cache line fewer).
    bool may_hit_own(uint32_t t, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
        const Region& r = region_[t];
        return may_cross(r.n.data(), r.d, r.margin, a, b) && within_edges(r, a, b);
    }

    size_t bytes() const {
        return region_.size() * (sizeof(Region) + sizeof(Plane)) + list_.size() * sizeof(Listed);
    }

private:
    // The plane test's data apart (40 bytes a triangle), so that the test
    // over a region's list reads little memory.
    struct Plane {
        double n[3] = {0, 0, 0}, d = 0.0, margin = 0.0;
    };
    // Four cache lines, in the order a query reads them: the first holds
    // what every query tests first (the length bound, the plane and the
    // inner band) and where the list starts (so that it can be fetched
    // while the region is tested), the second and third the edges, so that
    // a query inside the inner region reads three lines; the fourth the
    // list's frame.
    struct alignas(64) Region {
        Eigen::Vector3d n = Eigen::Vector3d::Zero();  // unit normal of the triangle's plane
        double d = 0.0;                                // n.p on the plane
        double h_inner = -1.0;                         // the inner region's band (< 0: none)
        double short2 = 0.0;
        uint32_t count = 0;                            // 0: no region
        uint32_t first = 0;                            // the list's start
        Eigen::Vector3d m[3] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
                                                       // outward in-plane normals of the edges
        double e_inner[3] = {0, 0, 0};                 // the inner region's (shrunk) edges
        double edge[3] = {INFINITY, INFINITY, INFINITY};  // m[k].p on the enlarged triangle's edge k, plus margin
        double margin = 0.0;                           // for may_hit: far above both sides' rounding
        double h = 0.0;                                // band half-width along n
        double e[3] = {0, 0, 0};                       // m[k].p on grown edge k
        double frame[4] = {0, 0, 0, 1};                // the list's frame: origin, steps per metre
        // The edge regions (beside_edge), on a fifth line: m[k].p bound a
        // little beyond edge k (-inf: none), their band, the triangles
        // besides t that can be hit in each.
        double e_edge[3] = {-INFINITY, -INFINITY, -INFINITY};
        double h_edge = -1.0;
        uint32_t others[3][kEdgeOthers] = {{kNoTriangle, kNoTriangle}, {kNoTriangle, kNoTriangle},
                                           {kNoTriangle, kNoTriangle}};
    };
    static_assert(sizeof(Region) == 320);
    // Coordinate x in 16-bit steps of a frame (origin o, steps per metre
    // s), at least one step below (above) it, clamped: rounding in the
    // conversion costs less than a step, and the clamp keeps the order.
    static int16_t step_below(double o, double s, double x) {
        return int16_t(std::clamp((x - o) * s - kHalfSteps, -kClamp, kClamp)) - 2;
    }
    static int16_t step_above(double o, double s, double x) {
        return int16_t(std::clamp((x - o) * s - kHalfSteps, -kClamp, kClamp)) + 2;
    }
    static constexpr double kHalfSteps = 30000.0, kClamp = 32000.0;
    // Whether a->b may cross the plane n.p = d (not both beyond the margin
    // on one side).
    static bool may_cross(const double* n, double d, double margin, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b) {
        const double sa = n[0] * a[0] + n[1] * a[1] + n[2] * a[2] - d, sb = n[0] * b[0] + n[1] * b[1] + n[2] * b[2] - d;
        return !((sa > margin && sb > margin) || (sa < -margin && sb < -margin));
    }
    // Whether a->b is not wholly beyond one edge of the enlarged triangle.
    static bool within_edges(const Region& r, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        for (int k = 0; k < 3; ++k)
            if (r.m[k].dot(a) > r.edge[k] && r.m[k].dot(b) > r.edge[k]) return false;
        return true;
    }
    static bool contains(const Region& r, const double* e, double h, const Eigen::Vector3d& p) {
        return std::abs(r.n.dot(p) - r.d) <= h && r.m[0].dot(p) <= e[0] && r.m[1].dot(p) <= e[1] &&
               r.m[2].dot(p) <= e[2];
    }

    std::vector<uint32_t> first_;
    sdk::HugeVector<Region> region_;
    sdk::HugeVector<Plane> plane_;
    sdk::HugeVector<Listed> list_;
};

}  // namespace fountain::spray
