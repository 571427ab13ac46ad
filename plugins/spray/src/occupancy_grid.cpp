#include "occupancy_grid.hpp"

#include "hot_clones.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fountain::spray {

namespace {

using V3 = Eigen::Vector3d;

V3 vertex(const ftn_mesh& m, uint32_t v) { return {m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2]}; }

// How much larger than the mesh's triangles the grid takes them: Bullet
// accepts hits with barycentric coordinates down to -1e-4 (scale 1 + 3e-4).
constexpr double kEnlarge = 1e-3;

}  // namespace

OccupancyGrid::OccupancyGrid(const ftn_mesh& mesh, size_t max_total) {
    // The triangles, enlarged about their centroids.
    const uint32_t nt = mesh.triangle_count;
    if (nt >= kShared) throw std::length_error("spray: a collider has 2^31 triangles or more");
    std::vector<V3> tri(size_t(3) * nt);
    for (uint32_t t = 0; t < nt; ++t) {
        V3 p[3];
        for (int k = 0; k < 3; ++k) p[k] = vertex(mesh, mesh.triangles[3 * t + k]);
        const V3 g = (p[0] + p[1] + p[2]) / 3.0;
        for (int k = 0; k < 3; ++k) tri[3 * t + k] = g + (1.0 + kEnlarge) * (p[k] - g);
    }
    lo_ = V3::Constant(INFINITY);
    hi_ = V3::Constant(-INFINITY);
    for (const V3& p : tri) {
        lo_ = lo_.cwiseMin(p);
        hi_ = hi_.cwiseMax(p);
    }
    const double extent = (hi_ - lo_).maxCoeff();
    // Inflate so that points on the surface are never lost to rounding.
    margin_ = 1e-6 * extent + 1e-9;
    lo_.array() -= margin_;
    hi_.array() += margin_;
    const V3 size = hi_ - lo_;
    cell_ = size.maxCoeff() / 512.0;
    while ((size / cell_).array().ceil().prod() > double(max_total)) cell_ *= 1.25;
    inv_cell_ = 1.0 / cell_;
    for (int a = 0; a < 3; ++a) n_[a] = std::max(int(std::ceil(size[a] * inv_cell_)), 1);
    bricks_ = (n_ + 3) / 4;
    const size_t words = size_t(bricks_.x()) * bricks_.y() * bricks_.z();

    auto cell_box = [&](size_t id, V3& blo, V3& bhi) {
        const Eigen::Array3i c = coords(id);
        blo = corner(c.x(), c.y(), c.z()).array() - margin_;
        bhi = corner(c.x() + 1, c.y() + 1, c.z() + 1).array() + margin_;
    };
    const double slab_margin = 1e-9 * extent + 1e-12;  // rounding is ~1e-16 of the coordinates
    // The slab of some of the triangles' pieces in cell `id`, along n.
    auto measure = [&](size_t id, const V3& n, const uint32_t* t, size_t count) {
        V3 blo, bhi;
        cell_box(id, blo, bhi);
        CellSlabBuilder slab(n, 0.5 * (blo + bhi));
        for (size_t p = 0; p < count; ++p)
            slab.add(clip_to_box(tri[3 * t[p]], tri[3 * t[p] + 1], tri[3 * t[p] + 2], blo, bhi));
        return slab.finish(slab_margin);
    };
    auto normal = [&](uint32_t t) {
        const V3 cr = (tri[3 * t + 1] - tri[3 * t]).cross(tri[3 * t + 2] - tri[3 * t]);
        const double len = cr.norm();
        return len > 0 && std::isfinite(len) ? V3(cr / len) : V3(0, 0, 1);
    };

    // (cell, triangle) for every triangle piece inside an inflated cell,
    // with the piece's own slab (measured now, while it is clipped anyway).
    struct Piece {
        uint64_t key;  // cell << 32 | triangle
        CellSlab slab;
        bool operator<(const Piece& o) const { return key < o.key; }
    };
    std::vector<Piece> pairs;
    for (uint32_t t = 0; t < nt; ++t) {
        const V3 &a = tri[3 * t], &b = tri[3 * t + 1], &c = tri[3 * t + 2];
        const V3 n = normal(t);
        const Eigen::Array3i c0 = cell_of(a.cwiseMin(b).cwiseMin(c).array() - margin_),
                             c1 = cell_of(a.cwiseMax(b).cwiseMax(c).array() + margin_);
        for (int k = c0.z(); k <= c1.z(); ++k)
            for (int j = c0.y(); j <= c1.y(); ++j)
                for (int i = c0.x(); i <= c1.x(); ++i) {
                    V3 blo, bhi;
                    cell_box(index(i, j, k), blo, bhi);
                    // Cheap rejection first: the box lies off the triangle's plane.
                    const V3 centre = 0.5 * (blo + bhi), half = 0.5 * (bhi - blo);
                    if (std::abs(n.dot(centre - a)) > half.dot(n.cwiseAbs()) * (1 + 1e-9) + slab_margin) continue;
                    const Polygon piece = clip_to_box(a, b, c, blo, bhi);
                    if (piece.size == 0) continue;
                    CellSlabBuilder slab(n, centre);
                    slab.add(piece);
                    pairs.push_back({uint64_t(index(i, j, k)) << 32 | t, slab.finish(slab_margin)});
                }
    }
    std::sort(pairs.begin(), pairs.end());

    // Per marked cell: a slab per piece, each along its triangle's normal
    // (as thin as rounding allows); past the third piece, the fourth slot
    // takes the rest along their mean normal (signs aligned, by area).
    bricks_marks_.assign(words, Brick{});
    std::vector<uint32_t> group;
    for (size_t g = 0; g < pairs.size();) {
        const size_t id = size_t(pairs[g].key >> 32), first = g;
        group.clear();
        for (; g < pairs.size() && size_t(pairs[g].key >> 32) == id; ++g) group.push_back(uint32_t(pairs[g].key));
        const size_t own = group.size() <= kSlabsPerCell ? group.size() : kSlabsPerCell - 1;
        const size_t count = std::min(group.size(), kSlabsPerCell);
        for (size_t p = 0; p < own; ++p) slabs_.push_back({pairs[first + p].slab, group[p]});
        if (own < group.size()) {
            const uint32_t list = kShared | uint32_t(shared_.size());
            shared_.push_back(uint32_t(group.size() - own));
            shared_.insert(shared_.end(), group.begin() + own, group.end());
            V3 n = V3::Zero();
            const V3 ref = normal(group[own]);
            for (size_t p = own; p < group.size(); ++p) {
                const uint32_t t = group[p];
                const V3 cr = (tri[3 * t + 1] - tri[3 * t]).cross(tri[3 * t + 2] - tri[3 * t]);
                n += ref.dot(cr) >= 0 ? cr : -cr;
            }
            const double len = n.norm();
            slabs_.push_back(
                {measure(id, len > 0 && std::isfinite(len) ? V3(n / len) : ref, &group[own], group.size() - own),
                 list});
        }
        Brick& b = bricks_marks_[id >> 6];
        b.bits |= uint64_t(1) << (id & 63);
        for (int k = 0; k < 2; ++k) b.more[k] |= uint64_t((count - 1) >> k & 1u) << (id & 63);
        ++marked_;
    }
    if (shared_.size() >= kShared)
        throw std::length_error("spray: a collider's broad-phase grid lists more than 2^31 shared pieces");
    // The cells are taken in the order of their numbers (pairs are sorted),
    // so their slabs lie in that order.
    uint64_t below = 0;
    for (Brick& b : bricks_marks_) {
        b.first = below;
        below += count_bits(b.bits) + count_bits(b.more[0]) + 2 * count_bits(b.more[1]);
    }
}

template <class Touched>
inline int OccupancyGrid::walk(const V3& a, const V3& b, Touched&& touched) const {
    const V3 lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    if ((hi.array() < lo_.array()).any() || (lo.array() > hi_.array()).any()) return 0;
    const Eigen::Array3i c0 = cell_of(lo), c1 = cell_of(hi);
    // A long segment (bounds over many cells) only asks for a marked cell:
    // the slab test pays for short segments, which meet few cells.
    if ((c1 - c0 + 1).prod() > kMaxSlabCells) {
        for (int k = c0.z(); k <= c1.z(); ++k)
            for (int j = c0.y(); j <= c1.y(); ++j)
                for (int i = c0.x(); i <= c1.x(); ++i)
                    if (marked(index(i, j, k))) return -1;
        return 0;
    }
    const V3 d = b - a;
    const V3 inv_d = d.cwiseInverse();  // inf on an axis the segment does not move along
    for (int k = c0.z(); k <= c1.z(); ++k)
        for (int j = c0.y(); j <= c1.y(); ++j)
            for (int i = c0.x(); i <= c1.x(); ++i) {
                const size_t id = index(i, j, k);
                if (!marked(id)) continue;
                size_t count;
                const Slab* slab = slabs(id, count);
                const V3 blo = corner(i, j, k).array() - margin_, bhi = corner(i + 1, j + 1, k + 1).array() + margin_;
                const V3 centre = 0.5 * (blo + bhi);
                // Whether the segment p0 -> p1 (relative to the centre)
                // meets slab q.
                auto meets = [&](size_t q, const V3& p0, const V3& p1) {
                    const CellSlab& c = slab[q].slab;
                    const V3 n = c.normal();
                    const double s0 = n.dot(p0), s1 = n.dot(p1);
                    return std::max(s0, s1) >= double(c.lo) && std::min(s0, s1) <= double(c.hi);
                };
                // The whole segment first (most miss every slab), then only
                // its part a + t d, t in [t0, t1], inside the inflated cell.
                const V3 pa = a - centre, pb = b - centre;
                size_t q = 0;
                while (q < count && !meets(q, pa, pb)) ++q;
                if (q == count) continue;
                double t0 = 0.0, t1 = 1.0;
                for (int x = 0; x < 3; ++x) {
                    if (d[x] == 0.0) {
                        if (a[x] < blo[x] || a[x] > bhi[x]) t1 = -1.0;
                        continue;
                    }
                    const double ta = (blo[x] - a[x]) * inv_d[x], tb = (bhi[x] - a[x]) * inv_d[x];
                    t0 = std::max(t0, std::min(ta, tb));
                    t1 = std::min(t1, std::max(ta, tb));
                }
                if (!(t0 <= t1)) continue;
                const V3 p0 = pa + t0 * d, p1 = pa + t1 * d;
                unsigned met = 0;  // bit q: the part meets slab q
                for (q = 0; q < count; ++q) met |= unsigned(meets(q, p0, p1)) << q;
                if (met && touched(slab, met)) return 1;
            }
    return 0;
}

FOUNTAIN_SPRAY_HOT bool OccupancyGrid::may_touch(const V3& a, const V3& b) const {
    return walk(a, b, [](const Slab*, unsigned) { return true; }) != 0;
}

FOUNTAIN_SPRAY_HOT OccupancyGrid::Reach OccupancyGrid::touched(const V3& a, const V3& b, uint32_t* out, size_t cap,
                                            size_t& count) const {
    count = 0;
    bool full = false;
    // Adds triangle t unless met in an earlier cell; false when full.
    auto add = [&](uint32_t t) {
        if (std::find(out, out + count, t) != out + count) return true;
        if (count == cap) return false;
        out[count++] = t;
        return true;
    };
    const int w = walk(a, b, [&](const Slab* slab, unsigned met) {
        for (; met; met &= met - 1) {
            const uint32_t s = slab[__builtin_ctz(met)].triangle;
            if (!(s & kShared)) {
                if (!add(s)) return full = true;
                continue;
            }
            const uint32_t* shared = shared_.data() + (s & ~kShared);
            for (uint32_t k = 1; k <= shared[0]; ++k)
                if (!add(shared[k])) return full = true;
        }
        return false;
    });
    if (w < 0 || full) return Reach::Unsure;
    return count == 0 ? Reach::Clear : Reach::Listed;
}

}  // namespace fountain::spray
