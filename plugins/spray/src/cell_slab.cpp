#include "cell_slab.hpp"

#include <cmath>
#include <limits>

namespace fountain::spray {

using V3 = Eigen::Vector3d;

Polygon clip_to_box(const V3& a, const V3& b, const V3& c, const V3& lo, const V3& hi) {
    Polygon p;
    p.v[0] = a, p.v[1] = b, p.v[2] = c;
    p.size = 3;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            const double bound = side == 0 ? lo[axis] : hi[axis];
            auto inside = [&](const V3& q) { return side == 0 ? q[axis] >= bound : q[axis] <= bound; };
            Polygon out;
            for (int i = 0; i < p.size; ++i) {
                const V3& cur = p.v[i];
                const V3& next = p.v[(i + 1) % p.size];
                const bool in_cur = inside(cur), in_next = inside(next);
                if (in_cur) out.v[out.size++] = cur;
                if (in_cur != in_next) {
                    const double t = (bound - cur[axis]) / (next[axis] - cur[axis]);
                    V3 q = cur + t * (next - cur);
                    q[axis] = bound;
                    out.v[out.size++] = q;
                }
            }
            p = out;
            if (p.size == 0) return p;
        }
    return p;
}

CellSlabBuilder::CellSlabBuilder(const V3& normal, const V3& centre)
    : centre_(centre), lo_(std::numeric_limits<double>::infinity()), hi_(-lo_) {
    for (int k = 0; k < 3; ++k) slab_.n[k] = int16_t(std::lround(32767.0 * normal[k] / normal.norm()));
    n_ = slab_.normal();  // the rounded direction is the one the query uses
}

void CellSlabBuilder::add(const Polygon& piece) {
    for (int i = 0; i < piece.size; ++i) {
        const double s = n_.dot(piece.v[i] - centre_);
        lo_ = std::min(lo_, s);
        hi_ = std::max(hi_, s);
    }
}

CellSlab CellSlabBuilder::finish(double margin) const {
    CellSlab s = slab_;
    const double m = margin * n_.norm();  // n is not a unit vector
    const double lo = lo_ - m, hi = hi_ + m;
    s.lo = float(lo);
    s.hi = float(hi);
    if (double(s.lo) > lo) s.lo = std::nextafter(s.lo, -INFINITY);
    if (double(s.hi) < hi) s.hi = std::nextafter(s.hi, INFINITY);
    return s;
}

}  // namespace fountain::spray
