// The spray's velocity grid "v" (SpraySurface::build): the drops' kernels
// splatted onto voxels, their mean velocity, carried a few rings further
// out. An implementation header: only spray_surface.cpp includes it, so
// OpenVDB stays in one translation unit (its headers are slow to compile).
#pragma once

#include "vdb/drop_kernels.hpp"
#include "vdb/sphere_raster.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <memory>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace fountain::vdb {

// Drops per chunk of the splat: each chunk's sums are made on their own and
// added in chunk order, so the bits do not depend on the thread count.
inline constexpr size_t kSplatChunk = 16384;

// Whether the kernel's G is diagonal (a sphere's: isotropic_kernels).
inline bool is_diagonal(const DropKernel& k) {
    const Eigen::Matrix3d& G = k.G;
    return G(0, 1) == 0 && G(0, 2) == 0 && G(1, 0) == 0 && G(1, 2) == 0 && G(2, 0) == 0 && G(2, 1) == 0;
}

// For a diagonal G: the squares (G_aa (c voxel - centre_a))^2 of q's term
// on `axis` for voxel coordinates c = from..to. kernel_weight's q_a adds
// only zero products to G_aa (c voxel - centre_a), which leave its square
// as it is, and q^2 sums the squares x, y, z: (sq_x + sq_y) + sq_z is
// its q^2, bit for bit (tested).
inline void axis_squares(const DropKernel& k, double voxel, int axis, int from, int to, double* sq) {
    for (int c = from; c <= to; ++c) {
        const double q = k.G(axis, axis) * (double(c) * voxel - k.centre[axis]);
        sq[c - from] = q * q;
    }
}

// The voxels (of size `voxel`) of a kernel's support's bounding box.
inline openvdb::CoordBBox voxel_box(const DropKernel& k, double voxel) {
    const Eigen::Vector3d lo = (k.centre - k.half_box) / voxel, hi = (k.centre + k.half_box) / voxel;
    openvdb::CoordBBox box;
    for (int axis = 0; axis < 3; ++axis)
        box.min()[axis] = int(std::ceil(lo[axis])), box.max()[axis] = int(std::floor(hi[axis]));
    return box;
}

// The kernel's weight P(q) at voxel (x, y, z), rounded to float; false
// where the voxel lies outside its support.
inline bool kernel_weight(const DropKernel& k, double voxel, int x, int y, int z, float& w) {
    const Eigen::Vector3d q = k.G * (Eigen::Vector3d(x, y, z) * voxel - k.centre);
    const double q2 = q.squaredNorm();
    if (q2 >= 1) return false;
    const double t = 1 - q2;
    w = float(t * t * t);
    return true;
}

// The kernels' sum, negated (so "inside" is below -kIsoLevel, as a level
// set's inside is negative), and the kernel-weighted sum of velocities, on
// voxels of size `voxel`. Drops go in fixed chunks, each into grids of its
// own, merged in chunk order: the same bits for any thread count.
struct Splat {
    openvdb::FloatGrid::Ptr negative_sum;
    openvdb::Vec3SGrid::Ptr weighted_velocity;
};

inline Splat splat(const std::vector<DropKernel>& kernels, double voxel) {
    constexpr size_t kChunk = kSplatChunk;
    const size_t chunks = (kernels.size() + kChunk - 1) / kChunk;
    std::vector<Splat> parts(chunks);
    tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
        Splat part{openvdb::FloatGrid::create(0.f), openvdb::Vec3SGrid::create(openvdb::Vec3s(0.f))};
        auto sum = part.negative_sum->getAccessor();
        auto vel = part.weighted_velocity->getAccessor();
        for (size_t n = c * kChunk; n < std::min(kernels.size(), (c + 1) * kChunk); ++n) {
            const DropKernel& k = kernels[n];
            const openvdb::CoordBBox box = voxel_box(k, voxel);
            const openvdb::Vec3s v(k.velocity.x(), k.velocity.y(), k.velocity.z());
            for (int z = box.min().z(); z <= box.max().z(); ++z)
                for (int y = box.min().y(); y <= box.max().y(); ++y)
                    for (int x = box.min().x(); x <= box.max().x(); ++x) {
                        float w;
                        if (!kernel_weight(k, voxel, x, y, z, w)) continue;
                        const openvdb::Coord ijk(x, y, z);
                        sum.setValue(ijk, sum.getValue(ijk) - w);
                        vel.setValue(ijk, vel.getValue(ijk) + w * v);
                    }
        }
        parts[c] = part;
    });
    // The first chunk is the start (summing it into empty grids would copy it
    // for the same values: no voxel holds -0).
    Splat all = chunks > 0 ? parts[0]
                           : Splat{openvdb::FloatGrid::create(0.f), openvdb::Vec3SGrid::create(openvdb::Vec3s(0.f))};
    for (size_t c = 1; c < chunks; ++c) {
        openvdb::tools::compSum(*all.negative_sum, *parts[c].negative_sum);
        openvdb::tools::compSum(*all.weighted_velocity, *parts[c].weighted_velocity);
    }
    const auto xform = openvdb::math::Transform::createLinearTransform(voxel);
    all.negative_sum->setTransform(xform);
    all.weighted_velocity->setTransform(xform->copy());
    return all;
}

// The weighted velocity sum divided by the weights (the drops' mean
// velocity where their kernels reach).
inline openvdb::Vec3SGrid::Ptr mean_velocity(const Splat& s) {
    using VelocityTree = openvdb::Vec3STree;
    openvdb::Vec3SGrid::Ptr v = s.weighted_velocity;
    // Leaf by leaf (the sum has the same leaves: both are written at the
    // same voxels); each voxel on its own, so any thread count gives the
    // same bits.
    const openvdb::FloatTree& sum = s.negative_sum->tree();
    openvdb::tree::LeafManager<VelocityTree>(v->tree()).foreach([&](VelocityTree::LeafNodeType& leaf, size_t) {
        const openvdb::FloatTree::LeafNodeType* w_leaf = sum.probeConstLeaf(leaf.origin());
        for (auto it = leaf.beginValueOn(); it; ++it) {
            const float w = w_leaf ? -w_leaf->getValue(it.pos()) : -sum.background();
            it.setValue(w > 0 ? *it / w : openvdb::Vec3s(0.f));
        }
    });
    return v;
}

// A sum of 3-vectors of floats, component by component, each rounded as
// float (SSE2 takes the three at once; the same bits).
struct Sum3 {
#if defined(__SSE2__)
    __m128 v = _mm_setzero_ps();
    void add(const float* p) {
        const __m128 xy = _mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(p)));
        v = _mm_add_ps(v, _mm_movelh_ps(xy, _mm_load_ss(p + 2)));
    }
    openvdb::Vec3s over(float d) const {
        const __m128 q = _mm_div_ps(v, _mm_set1_ps(d));
        openvdb::Vec3s r;
        _mm_storel_pi(reinterpret_cast<__m64*>(&r.x()), q);
        _mm_store_ss(&r.z(), _mm_movehl_ps(q, q));
        return r;
    }
#else
    openvdb::Vec3s v{0.f};
    void add(const float* p) { v += openvdb::Vec3s(p[0], p[1], p[2]); }
    openvdb::Vec3s over(float d) const { return v / d; }
#endif
};

// "v": the mean velocity carried `passes` voxels further out (each new
// voxel the mean of its active face neighbours), so trilinear sampling
// anywhere on the surface never blends in the zero background: 2 when the
// surface lies inside the kernels' reach, 3 when it lies on its edge
// (within sqrt(3) voxels of a corner).
//
// The leaves are taken out of the tree and kept in a table with their six
// face neighbours; each pass dilates every leaf's mask by one face
// neighbour with word operations on its 64-bit words (one word per x, a
// byte per row along z), creating a neighbour leaf where bits cross into
// it, then computes the pass's new voxels (its "ring": the new mask less
// the one before) row by row: the row's eight voxels at once from the rows
// beside it, each voxel's sum taken in the fixed order +x, -x, +y, -y, +z,
// -z (a neighbour that is off adds +0, which leaves the sum's bits as they
// are: the sum starts at +0, so it is never -0). The results go straight
// into the leaves: a pass reads only voxels of the masks before it, and
// writes only its ring's, so no task reads a voxel another writes. The
// same bits as a voxel-by-voxel method (tested), for any thread count.
inline openvdb::Vec3SGrid::Ptr velocity_grid(openvdb::Vec3SGrid::Ptr v, int passes) {
    using Leaf = openvdb::Vec3STree::LeafNodeType;
    constexpr int kDim = int(Leaf::DIM), kRow = 3 * kDim;  // floats in a row of voxels
    constexpr uint64_t kZ0 = 0x0101010101010101ull, kZ7 = kZ0 << 7;  // the rows' z = 0 and z = 7 bits
    enum Side { kPX, kMX, kPY, kMY, kPZ, kMZ };  // the face neighbours in the sums' order
    struct Node {
        Leaf* leaf;
        float* values;       // the leaf's voxels, x y z each
        uint64_t was[kDim];  // the mask before this pass (word x: bit 8 y + z)
        uint64_t now[kDim];  // after it
        int side[6];         // the face neighbours' indices, -1 where absent
    };
    std::vector<Leaf*> stolen;
    v->tree().stealNodes(stolen);
    std::vector<Node> nodes;
    nodes.reserve(stolen.size() * 2);
    struct Hash {
        size_t operator()(const openvdb::Coord& c) const {
            return size_t(c.x()) * 73856093u ^ size_t(c.y()) * 19349663u ^ size_t(c.z()) * 83492791u;
        }
    };
    std::unordered_map<openvdb::Coord, int, Hash> index;
    index.reserve(stolen.size() * 3);
    static const openvdb::Coord kStep[6] = {{kDim, 0, 0},  {-kDim, 0, 0}, {0, kDim, 0},
                                            {0, -kDim, 0}, {0, 0, kDim},  {0, 0, -kDim}};
    const auto add = [&](Leaf* leaf) {
        const int n = int(nodes.size());
        Node node{leaf, &leaf->buffer().data()->x(), {}, {}, {-1, -1, -1, -1, -1, -1}};
        for (int w = 0; w < kDim; ++w) node.was[w] = leaf->getValueMask().template getWord<uint64_t>(w);
        for (int s = 0; s < 6; ++s)
            if (const auto it = index.find(leaf->origin() + kStep[s]); it != index.end())
                node.side[s] = it->second, nodes[size_t(it->second)].side[s ^ 1] = n;
        index.emplace(leaf->origin(), n);
        nodes.push_back(node);
    };
    for (Leaf* leaf : stolen) add(leaf);
    static const float kNoRow[kRow] = {};
    static const uint64_t kNoMask[kDim] = {};
    for (int pass = 1; pass <= passes; ++pass) {
        // Neighbours that this pass's dilation reaches into and that are missing.
        for (size_t n = 0, count = nodes.size(); n < count; ++n) {
            uint64_t any = 0, face[6] = {nodes[n].was[kDim - 1], nodes[n].was[0], 0, 0, 0, 0};
            for (int w = 0; w < kDim; ++w) any |= nodes[n].was[w];
            face[kPY] = any & (0xffull << 56), face[kMY] = any & 0xff, face[kPZ] = any & kZ7, face[kMZ] = any & kZ0;
            for (int s = 0; s < 6; ++s)
                if (face[s] && nodes[n].side[s] < 0) add(new Leaf(nodes[n].leaf->origin() + kStep[s], openvdb::Vec3s(0.f), false));
        }
        // The masks dilated by one face neighbour.
        const auto was_of = [&](const Node& node, int s) {
            return node.side[s] < 0 ? kNoMask : nodes[size_t(node.side[s])].was;
        };
        for (Node& node : nodes) {
            const uint64_t *px = was_of(node, kPX), *mx = was_of(node, kMX), *py = was_of(node, kPY),
                           *my = was_of(node, kMY), *pz = was_of(node, kPZ), *mz = was_of(node, kMZ);
            for (int x = 0; x < kDim; ++x) {
                const uint64_t w = node.was[x];
                uint64_t d = w | ((w << 1) & ~kZ0) | ((w >> 1) & ~kZ7) | (w << 8) | (w >> 8);
                d |= x + 1 < kDim ? node.was[x + 1] : px[0];
                d |= x > 0 ? node.was[x - 1] : mx[kDim - 1];
                d |= (py[x] << 56) | (my[x] >> 56) | ((pz[x] & kZ0) << 7) | ((mz[x] & kZ7) >> 7);
                node.now[x] = d;
            }
        }
        tbb::parallel_for(tbb::blocked_range<size_t>(0, nodes.size(), 16), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t n = r.begin(); n < r.end(); ++n) {
                const Node& node = nodes[n];
                openvdb::Vec3s* const out = node.leaf->buffer().data();
                const auto other = [&](int s) -> const Node* {
                    return node.side[s] < 0 ? nullptr : &nodes[size_t(node.side[s])];
                };
                const Node *px = other(kPX), *mx = other(kMX), *py = other(kPY), *my = other(kMY), *pz = other(kPZ),
                           *mz = other(kMZ);
                for (int x = 0; x < kDim; ++x) {
                    const uint64_t ring_word = node.now[x] & ~node.was[x];
                    for (int y = 0; y < kDim; ++y) {
                        const unsigned ring = unsigned(ring_word >> (8 * y)) & 0xff;
                        if (!ring) continue;
                        // Each neighbour's row: its voxels' bits (bit k: voxel z = k's
                        // neighbour) and values, in the sums' order.
                        const auto row = [&](const Node* m, int xx, int yy, unsigned& bits) -> const float* {
                            if (!m) return bits = 0, kNoRow;
                            bits = unsigned(m->was[xx] >> (8 * yy)) & 0xff;
                            return m->values + kRow * (kDim * xx + yy);
                        };
                        unsigned bits[6];
                        const float* src[6];
                        src[kPX] = x + 1 < kDim ? row(&node, x + 1, y, bits[kPX]) : row(px, 0, y, bits[kPX]);
                        src[kMX] = x > 0 ? row(&node, x - 1, y, bits[kMX]) : row(mx, kDim - 1, y, bits[kMX]);
                        src[kPY] = y + 1 < kDim ? row(&node, x, y + 1, bits[kPY]) : row(py, x, 0, bits[kPY]);
                        src[kMY] = y > 0 ? row(&node, x, y - 1, bits[kMY]) : row(my, x, kDim - 1, bits[kMY]);
                        // Along z the row itself, one voxel on, with the z neighbours' end voxels.
                        unsigned own, above, below;
                        const float* self = row(&node, x, y, own);
                        const float* up = row(pz, x, y, above);
                        const float* down = row(mz, x, y, below);
                        // (Their end voxels only where set before this pass: another
                        // task may be writing its ring there.)
                        const float* down_end = below >> (kDim - 1) ? down + kRow - 3 : kNoRow;
                        const float* up_end = above & 1 ? up : kNoRow;
                        alignas(16) float line[kRow + 6];
                        std::copy(down_end, down_end + 3, line);
                        std::copy(self, self + kRow, line + 3);
                        std::copy(up_end, up_end + 3, line + kRow + 3);
                        bits[kPZ] = (own >> 1) | ((above & 1) << (kDim - 1));
                        src[kPZ] = line + 6;
                        bits[kMZ] = ((own << 1) & 0xff) | (below >> (kDim - 1));
                        src[kMZ] = line;
                        for (unsigned k = ring; k; k &= k - 1) {
                            const int z = std::countr_zero(k);
                            Sum3 sum;
                            int count = 0;
                            for (int s = 0; s < 6; ++s) {
                                const bool on = (bits[s] >> z) & 1;
                                sum.add(on ? src[s] + 3 * z : kNoRow);  // the address chosen, not the value
                                count += on;
                            }
                            out[kDim * (kDim * x + y) + z] = sum.over(float(count));
                        }
                    }
                }
            }
        });
        // This pass's masks become the next one's "before".
        for (Node& node : nodes) std::copy(std::begin(node.now), std::end(node.now), node.was);
    }
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.f));
    grid->setTransform(v->transform().copy());
    for (Node& node : nodes) {
        openvdb::util::NodeMask<3> mask;
        for (int w = 0; w < kDim; ++w) mask.template getWord<uint64_t>(w) = node.was[w];
        node.leaf->setValueMask(mask);
        grid->tree().addLeaf(node.leaf);
    }
    grid->setName("v");
    grid->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    return grid;
}

// mean_velocity(splat(kernels, voxel)) leaf by leaf, for spheres' kernels
// (isotropic_kernels: G diagonal, so each weight's q^2 comes from
// axis_squares; std::invalid_argument for any other) listed under the
// leaves they reach (`bins`, items the kernels' indices, in order; a leaf
// listed for a kernel need not hold any of its voxels): each leaf sums its
// kernels on dense buffers, chunk by chunk as splat() does (each voxel's
// weights in drop order within a chunk, from +0 as the chunk's grid
// starts, the chunks' sums added in chunk order), without a tree access
// per voxel. The same bits.
inline openvdb::Vec3SGrid::Ptr mean_velocity(const std::vector<DropKernel>& kernels, const LeafBins& bins,
                                             double voxel) {
    using Leaf = openvdb::Vec3STree::LeafNodeType;
    using Mask = openvdb::util::NodeMask<3>;
    constexpr int kDim = int(Leaf::DIM), kLog2 = int(Leaf::LOG2DIM);
    // Each kernel's box of voxels (as splat() loops over it).
    std::vector<openvdb::CoordBBox> boxes(kernels.size());
    for (size_t n = 0; n < kernels.size(); ++n) {
        if (!is_diagonal(kernels[n]))
            throw std::invalid_argument("mean_velocity: kernel " + std::to_string(n) + " is not a sphere's");
        boxes[n] = voxel_box(kernels[n], voxel);
    }
    const size_t leaf_count = bins.leaf_count();
    std::vector<Leaf*> leaves(leaf_count, nullptr);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, leaf_count, 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t l = r.begin(); l < r.end(); ++l) {
            const openvdb::Coord o = bins.entries[bins.starts[l]].origin;
            // Set only where the masks say (no clearing of the buffers):
            // the sums so far (`on`) and the current chunk's (`part_on`),
            // each begun as +0 plus or minus its first term.
            float sum[Leaf::SIZE], part_sum[Leaf::SIZE];
            openvdb::Vec3s vel[Leaf::SIZE], part_vel[Leaf::SIZE];
            Mask on, part_on;
            // A chunk's sums into the totals.
            const auto fold = [&] {
                for (auto i = part_on.beginOn(); i; ++i) {
                    const bool old = on.isOn(i.pos());
                    sum[i.pos()] = (old ? sum[i.pos()] : 0.f) + part_sum[i.pos()];
                    vel[i.pos()] = (old ? vel[i.pos()] : openvdb::Vec3s(0.f)) + part_vel[i.pos()];
                }
                on |= part_on;
                part_on.setOff();
            };
            size_t chunk = 0;
            for (size_t e = bins.starts[l]; e < bins.starts[l + 1]; ++e) {
                const size_t n = bins.entries[e].item;
                if (n / kSplatChunk != chunk) fold(), chunk = n / kSplatChunk;
                const openvdb::Coord from = openvdb::Coord::maxComponent(boxes[n].min(), o),
                                     to = openvdb::Coord::minComponent(boxes[n].max(), o.offsetBy(kDim - 1));
                if (from.x() > to.x() || from.y() > to.y() || from.z() > to.z()) continue;  // the band's leaf only
                const DropKernel& k = kernels[n];
                const openvdb::Vec3s v(k.velocity.x(), k.velocity.y(), k.velocity.z());
                // q's terms an axis at a time, once for the leaf's part of
                // the box (see axis_squares).
                double sq[3][kDim];
                for (int axis = 0; axis < 3; ++axis) axis_squares(k, voxel, axis, from[axis], to[axis], sq[axis]);
                for (int x = from[0]; x <= to[0]; ++x)
                    for (int y = from[1]; y <= to[1]; ++y) {
                        const double xy = sq[0][x - from[0]] + sq[1][y - from[1]];
                        for (int z = from[2]; z <= to[2]; ++z) {
                            const double q2 = xy + sq[2][z - from[2]];
                            if (q2 >= 1) continue;
                            const double t = 1 - q2;
                            const float w = float(t * t * t);
                            const openvdb::Index i((((x - o.x()) << kLog2) + (y - o.y())) * kDim + (z - o.z()));
                            const bool old = part_on.isOn(i);
                            part_sum[i] = (old ? part_sum[i] : 0.f) - w;
                            part_vel[i] = (old ? part_vel[i] : openvdb::Vec3s(0.f)) + w * v;
                            part_on.setOn(i);
                        }
                    }
            }
            fold();
            if (on.isOff()) continue;
            auto* leaf = new Leaf(o, openvdb::Vec3s(0.f), false);
            for (auto i = on.beginOn(); i; ++i) {
                const float w = -sum[i.pos()];
                leaf->setValueOnly(i.pos(), w > 0 ? vel[i.pos()] / w : openvdb::Vec3s(0.f));
            }
            leaf->setValueMask(on);
            leaves[l] = leaf;
        }
    });
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.f));
    for (Leaf* leaf : leaves)
        if (leaf) grid->tree().addLeaf(leaf);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
    return grid;
}

}  // namespace fountain::vdb
