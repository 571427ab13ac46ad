// The spray's velocity grid "v" (SpraySurface::build): the drops' kernels
// splatted onto voxels, their mean velocity, carried a few rings further
// out. An implementation header: only spray_surface.cpp includes it, so
// OpenVDB stays in one translation unit (its headers are slow to compile).
#pragma once

#include "vdb/drop_kernels.hpp"
#include "vdb/sphere_raster.hpp"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace fountain::vdb {

// Drops per chunk of the splat: each chunk's sums are made on their own and
// added in chunk order, so the bits do not depend on the thread count.
inline constexpr size_t kSplatChunk = 16384;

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

// "v": the mean velocity carried `passes` voxels further out (each new
// voxel the mean of its active face neighbours), so trilinear sampling
// anywhere on the surface never blends in the zero background: 2 when the
// surface lies inside the kernels' reach, 3 when it lies on its edge
// (within sqrt(3) voxels of a corner).
inline openvdb::Vec3SGrid::Ptr velocity_grid(openvdb::Vec3SGrid::Ptr v, int passes) {
    using VelocityTree = openvdb::Vec3STree;
    // The voxels each pass adds: the active mask dilated by one face
    // neighbour per pass (masks only; the grid takes the last one's
    // topology at once). Pass k reads only voxels of mask k-1, whose values
    // are final, and writes only those of mask k that are not in it.
    using MaskLeaf = openvdb::MaskTree::LeafNodeType;
    std::vector<std::unique_ptr<openvdb::MaskTree>> reach;
    reach.push_back(std::make_unique<openvdb::MaskTree>(v->tree(), false, openvdb::TopologyCopy()));
    for (int pass = 0; pass < passes; ++pass) {
        reach.push_back(std::make_unique<openvdb::MaskTree>(*reach.back()));
        openvdb::tools::dilateActiveValues(*reach.back(), 1, openvdb::tools::NN_FACE, openvdb::tools::IGNORE_TILES);
    }
    v->tree().topologyUnion(*reach.back());
    for (int pass = 1; pass <= passes; ++pass) {
        const openvdb::MaskTree& before = *reach[pass - 1];
        openvdb::tree::LeafManager<const openvdb::MaskTree>(*reach[pass]).foreach([&](const MaskLeaf& leaf, size_t) {
            VelocityTree::LeafNodeType* out = v->tree().probeLeaf(leaf.origin());
            const MaskLeaf* old_leaf = before.probeConstLeaf(leaf.origin());
            const openvdb::util::NodeMask<3> none, &was = old_leaf ? old_leaf->getValueMask() : none;
            openvdb::util::NodeMask<3> ring = leaf.getValueMask();
            ring -= was;
            if (ring.isOff()) return;
            constexpr int kDim = int(MaskLeaf::DIM);
            // The leaf's mask k-1 and values (source 0) and those of its six
            // face neighbours (sources 1-6: an absent one reads as off; the
            // trees have no tiles), fetched once, so each neighbour is read
            // without a branch on where it lies.
            static const openvdb::Vec3s kNoValues[MaskLeaf::SIZE] = {};
            uint64_t words[7][MaskLeaf::SIZE / 64] = {};
            const openvdb::Vec3s* values[7] = {out->buffer().data()};
            for (openvdb::Index w = 0; w < MaskLeaf::SIZE / 64; ++w) words[0][w] = was.template getWord<uint64_t>(w);
            for (int axis = 0, d = 1; axis < 3; ++axis)
                for (int sign : {1, -1}) {
                    openvdb::Coord o = leaf.origin();
                    o[axis] += sign * kDim;
                    const MaskLeaf* m = before.probeConstLeaf(o);
                    const VelocityTree::LeafNodeType* value = m ? v->tree().probeConstLeaf(o) : nullptr;
                    values[d] = value ? value->buffer().data() : kNoValues;
                    if (value)
                        for (openvdb::Index w = 0; w < MaskLeaf::SIZE / 64; ++w)
                            words[d][w] = m->getValueMask().template getWord<uint64_t>(w);
                    ++d;
                }
            for (auto n = ring.beginOn(); n; ++n) {
                const int i = int(n.pos());
                const openvdb::Coord local = MaskLeaf::offsetToLocalCoord(openvdb::Index(i));
                openvdb::Vec3s mean(0.f);
                int count = 0;
                // The six face neighbours in a fixed order (the sum's
                // rounding); one that is off adds +0, which leaves the sum's
                // bits as they are (the sum is never -0: it starts at +0).
                for (int axis = 0, d = 1; axis < 3; ++axis)
                    for (int sign : {1, -1}) {
                        const int stride = 1 << (3 * (2 - axis));
                        const bool inside = unsigned(local[axis] + sign) < unsigned(kDim);
                        const int source = inside ? 0 : d, j = inside ? i + sign * stride : i - sign * (kDim - 1) * stride;
                        const bool on = (words[source][j >> 6] >> (j & 63)) & 1;
                        // (The address is chosen, not the value: a voxel that
                        // is off may be one another leaf's task writes.)
                        mean += *(on ? &values[source][j] : kNoValues);
                        count += on;
                        ++d;
                    }
                out->setValueOnly(openvdb::Index(i), count > 0 ? mean / float(count) : openvdb::Vec3s(0.f));
            }
        });
    }
    v->setName("v");
    v->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    return v;
}

// mean_velocity(splat(kernels, voxel)) leaf by leaf, for kernels listed
// under the leaves they reach (`bins`, items the kernels' indices, in
// order; a leaf listed for a kernel need not hold any of its voxels): each
// leaf sums its kernels on dense buffers, chunk by chunk as splat() does
// (each voxel's weights in drop order within a chunk, from +0 as the
// chunk's grid starts, the chunks' sums added in chunk order), without a
// tree access per voxel. The same bits.
inline openvdb::Vec3SGrid::Ptr mean_velocity(const std::vector<DropKernel>& kernels, const LeafBins& bins,
                                             double voxel) {
    using Leaf = openvdb::Vec3STree::LeafNodeType;
    using Mask = openvdb::util::NodeMask<3>;
    constexpr int kDim = int(Leaf::DIM), kLog2 = int(Leaf::LOG2DIM);
    // Each kernel's box of voxels (as splat() loops over it).
    std::vector<openvdb::CoordBBox> boxes(kernels.size());
    for (size_t n = 0; n < kernels.size(); ++n) boxes[n] = voxel_box(kernels[n], voxel);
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
                for (int z = from[2]; z <= to[2]; ++z)
                    for (int y = from[1]; y <= to[1]; ++y)
                        for (int x = from[0]; x <= to[0]; ++x) {
                            float w;
                            if (!kernel_weight(k, voxel, x, y, z, w)) continue;
                            const openvdb::Index i((((x - o.x()) << kLog2) + (y - o.y())) * kDim + (z - o.z()));
                            const bool old = part_on.isOn(i);
                            part_sum[i] = (old ? part_sum[i] : 0.f) - w;
                            part_vel[i] = (old ? part_vel[i] : openvdb::Vec3s(0.f)) + w * v;
                            part_on.setOn(i);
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
