// A grid of cells over one collider mesh: the broad phase in front of the
// Bullet query. A cell is marked if a triangle passes through it, and a
// marked cell keeps a thin slab around the mesh's pieces inside it
// (cell_slab.hpp). A segment can reach the mesh only through a marked cell
// it crosses, and only if the part of it inside that cell meets the slab; a
// segment that passes no such cell cannot hit the mesh, so free flight, and
// flight or rest just off a surface, cost a few comparisons instead of a
// BVH walk.
//
// Conservative for Bullet's own test: triangles are taken slightly enlarged
// (Bullet's ray-triangle test accepts barycentric coordinates down to -1e-4,
// i.e. the triangle scaled by 1 + 3e-4 about its centroid; we use 1e-3), and
// cells slightly inflated, so rounding never drops a hit Bullet would report.
#pragma once

#include "cell_slab.hpp"
#include <fountain/huge_pages.hpp>

#include <fountain/plugin.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace fountain::spray {

class OccupancyGrid {
public:
    // Cubic cells: 1/512 of the longest extent, coarser if the grid would
    // exceed `max_total` cells (one bit each).
    explicit OccupancyGrid(const ftn_mesh& mesh, size_t max_total = size_t(1) << 21);

    // Whether the segment a->b may touch a triangle (conservative).
    bool may_touch(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

    // What the segment a->b may touch, for a narrow phase without the BVH.
    enum class Reach {
        Clear,   // nothing (may_touch is false)
        Listed,  // only the triangles written to `out`
        Unsure,  // something, but the triangles are not listed (too many cells or triangles)
    };
    // The triangles (the mesh's numbers, each once, at most `cap`) whose
    // slab in some marked cell the segment's part inside that cell meets:
    // every triangle Bullet's test can report on a->b is among them, since
    // its hit lies on the segment and in the enlarged triangle's piece of
    // some cell, inside that piece's slab (the argument that makes
    // may_touch conservative). A cell's first pieces (up to four) have a
    // slab each, in the order its triangles are listed; a fifth and further
    // share the fourth.
    Reach touched(const Eigen::Vector3d& a, const Eigen::Vector3d& b, uint32_t* out, size_t cap,
                  size_t& count) const;

    const Eigen::Vector3d& lo() const { return lo_; }
    const Eigen::Vector3d& hi() const { return hi_; }
    Eigen::Array3i resolution() const { return n_; }
    double cell() const { return cell_; }
    size_t marked_cells() const { return marked_; }
    // The grid's memory: the bricks' marks and the marked cells' slabs.
    size_t bytes() const {
        return bricks_marks_.size() * sizeof(Brick) + slabs_.size() * sizeof(Slab) + shared_.size() * sizeof(uint32_t);
    }

private:
    // A slab and the triangle of its piece; a shared fourth slab's
    // triangle is kShared | where its triangles are listed in shared_
    // (their number, then the triangles). Together, so that a walk that
    // meets a slab finds its triangle in the same cache line (mostly).
    struct Slab {
        CellSlab slab;
        uint32_t triangle;
    };
    static_assert(sizeof(Slab) == 20);
    // The marked cells of a->b's bounds in whose part of the segment some
    // slab is met, in turn: touched(first, met), first the cell's first
    // slab and met's bit q set where the cell's slab q is met, returns true
    // to stop the walk. Returns 1: stopped, 0: none met, -1: the bounds
    // cover more than kMaxSlabCells cells, one of them marked (slabs not
    // tested). Inlined into its two callers, so that each clone of theirs
    // walks with its own instructions.
    template <class Touched>
    __attribute__((always_inline)) int walk(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Touched&& touched) const;
    Eigen::Array3i cell_of(const Eigen::Vector3d& p) const {
        Eigen::Array3i c = ((p - lo_).array() * inv_cell_).floor().cast<int>();
        return c.max(0).min(n_ - 1);
    }
    Eigen::Vector3d corner(int i, int j, int k) const { return lo_ + Eigen::Vector3d(i, j, k) * cell_; }
    // Cells are numbered by bricks of 4 x 4 x 4 (one 64-bit word of marks):
    // a short segment's cells share a word, and their slabs sit together.
    size_t index(int i, int j, int k) const {
        const size_t brick = (size_t(k >> 2) * bricks_.y() + size_t(j >> 2)) * bricks_.x() + size_t(i >> 2);
        return brick << 6 | size_t((i & 3) | (j & 3) << 2 | (k & 3) << 4);
    }
    Eigen::Array3i coords(size_t id) const {
        const size_t brick = id >> 6, bx = size_t(bricks_.x()), by = size_t(bricks_.y());
        return Eigen::Array3i(int(brick % bx) * 4 + int(id & 3), int(brick / bx % by) * 4 + int(id >> 2 & 3),
                              int(brick / bx / by) * 4 + int(id >> 4 & 3));
    }
    bool marked(size_t c) const { return (bricks_marks_[c >> 6].bits >> (c & 63)) & 1u; }
    // Marked cell c's slabs: where they start in slabs_, and how many.
    const Slab* slabs(size_t c, size_t& count) const {
        const Brick& b = bricks_marks_[c >> 6];
        const unsigned i = unsigned(c & 63);
        const uint64_t below = (uint64_t(1) << i) - 1;
        count = 1 + (b.more[0] >> i & 1u) + 2 * (b.more[1] >> i & 1u);
        return slabs_.data() + b.first + count_bits(b.bits & below) + count_bits(b.more[0] & below) +
               2 * count_bits(b.more[1] & below);
    }
    // Bits set in w, by SWAR: x86-64's baseline has no popcnt instruction,
    // and __builtin_popcountll becomes a library call.
    static size_t count_bits(uint64_t w) {
        w -= (w >> 1) & 0x5555555555555555u;
        w = (w & 0x3333333333333333u) + ((w >> 2) & 0x3333333333333333u);
        w = (w + (w >> 4)) & 0x0F0F0F0F0F0F0F0Fu;
        return size_t((w * 0x0101010101010101u) >> 56);
    }

    static constexpr size_t kSlabsPerCell = 4;  // the most slabs a marked cell keeps; the last takes all further pieces
    static constexpr int kMaxSlabCells = 64;    // segments whose bounds cover more cells skip the slabs
    Eigen::Vector3d lo_, hi_;  // the (enlarged) mesh's bounds, slightly inflated
    double cell_ = 1.0, inv_cell_ = 1.0;
    double margin_ = 0.0;  // cell inflation: far above rounding, far below a cell
    Eigen::Array3i n_{1, 1, 1}, bricks_{1, 1, 1};
    // Per brick: one bit per cell; per marked cell, its number of slabs less
    // one in two bits (more[0] the low, more[1] the high bit); the slabs
    // before the brick (together, so a lookup reads one cache line; small
    // enough to stay in cache).
    struct alignas(32) Brick {
        uint64_t bits = 0;
        uint64_t more[2] = {0, 0};
        uint64_t first = 0;
    };
    sdk::HugeVector<Brick> bricks_marks_;
    // The marked cells' slabs (1 to kSlabsPerCell each), cell after cell in
    // the order of their numbers: a cell with one piece takes 20 bytes, and
    // the cells of a short segment in a brick lie close together.
    sdk::HugeVector<Slab> slabs_;
    static constexpr uint32_t kShared = 1u << 31;
    sdk::HugeVector<uint32_t> shared_;
    size_t marked_ = 0;
};

}  // namespace fountain::spray
