// The bound the broad phase keeps for mesh pieces in a grid cell: a slab
// {p : lo <= n.(p - c) <= hi} (c the cell's centre) that holds them. Along a
// piece's own triangle normal the slab is its plane, as thin as rounding
// allows, so a segment that stays on one side of it within the cell cannot
// touch that piece: a particle resting a micrometre above a face, or flying
// a centimetre over it, skips Bullet.
//
// Conservative by construction: the slab is the exact range of n.(q - c)
// over the vertices of the pieces (triangles clipped to the inflated cell),
// for whatever n (any direction gives a valid slab), widened by a margin and
// rounded outwards to float.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace fountain::spray {

// 16 bytes, so that a cell's four slabs fill one cache line.
struct CellSlab {
    int16_t n[3] = {0, 0, 0};  // direction as an integer vector (length ~32767), exactly as measured along
    int16_t unused = 0;
    float lo = INFINITY, hi = -INFINITY;  // range of n.(p - centre) in n's units, margin included; empty by default

    bool empty() const { return !(lo <= hi); }
    // Exact conversions, no scaling: nothing to round between build and query.
    Eigen::Vector3d normal() const { return Eigen::Vector3d(n[0], n[1], n[2]); }
};
static_assert(sizeof(CellSlab) == 16);

// A convex polygon in 3D: a triangle clipped by axis-aligned planes has at
// most 3 + 6 vertices.
struct Polygon {
    Eigen::Vector3d v[9];
    int size = 0;
};

// The part of triangle (a, b, c) inside the box [lo, hi] (Sutherland-Hodgman
// against the six faces); empty (size 0) if they do not meet.
Polygon clip_to_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

// Accumulates the pieces of one cell and measures its slab.
class CellSlabBuilder {
public:
    // The direction is fixed first (rounded to 16 bits); pieces are then added.
    CellSlabBuilder(const Eigen::Vector3d& normal, const Eigen::Vector3d& centre);
    void add(const Polygon& piece);
    // The slab widened by `margin` metres (and by float rounding, outwards).
    CellSlab finish(double margin) const;

private:
    CellSlab slab_{};
    Eigen::Vector3d n_, centre_;
    double lo_, hi_;
};

}  // namespace fountain::spray
