// The spray's level set from spheres, leaf by leaf (SpraySurface::build).
// An implementation header: only spray_surface.cpp includes it, so OpenVDB
// stays in one translation unit (its headers are slow to compile).
#pragma once

#include <openvdb/openvdb.h>
#include <openvdb/tools/Prune.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <cmath>
#include <tuple>
#include <vector>

namespace fountain::vdb {

// The narrow-band level set of the spheres' union: the same voxels and bits
// as OpenVDB's ParticlesToLevelSet::rasterizeSpheres on one thread followed
// by finalize(prune), whose per-sphere arithmetic this repeats (index-space
// centre, radius and band in voxels, each voxel's squared distance summed
// x, y, z in double, its distance dx (|c - P| - R) rounded to float). A
// voxel takes the smallest distance any sphere gives it, or the inactive
// "inside" value if it lies deeper than the band in any sphere; neither
// depends on the spheres' order, so the work goes leaf by leaf: each sphere
// is listed under the 8^3 leaves its box reaches (sorted, so the leaves and
// their order are fixed), and each leaf is filled on a dense buffer
// (rows along z, the leaf's fastest axis), in parallel, then the leaves go
// into the tree in order. Spheres under 1.5 or over 100 voxels in radius
// are skipped and counted, as ParticlesToLevelSet does (its limits).
// Returns the count of skipped spheres.
inline size_t rasterise_spheres(openvdb::FloatGrid& grid, const std::vector<openvdb::Vec3R>& centres,
                         const std::vector<openvdb::Real>& radii) {
    using openvdb::math::Pow2;
    using Leaf = openvdb::FloatTree::LeafNodeType;
    constexpr int kDim = int(Leaf::DIM), kLog2 = int(Leaf::LOG2DIM);
    const openvdb::math::MapBase& map = *grid.transform().baseMap();
    const double dx = grid.voxelSize()[0], inv_dx = 1 / dx;
    const float background = grid.background(), inside = -background;
    const double w = double(background) / dx;  // the band, in voxels
    constexpr double kRmin = 1.5, kRmax = 100.0;  // ParticlesToLevelSet's defaults
    struct Sphere {
        openvdb::Vec3R P;
        double R, max2, min2;
        openvdb::Coord lo, hi;
    };
    std::vector<Sphere> spheres;
    spheres.reserve(centres.size());
    size_t skipped = 0;
    // (leaf origin, sphere) for every leaf a sphere's band reaches.
    struct Entry {
        openvdb::Coord origin;
        uint32_t sphere;
    };
    std::vector<Entry> entries;
    for (size_t n = 0; n < centres.size(); ++n) {
        const double R = inv_dx * radii[n];
        if (R < kRmin || R > kRmax) {
            ++skipped;
            continue;
        }
        Sphere s;
        s.P = map.applyInverseMap(centres[n]);
        s.R = R;
        const double max = R + w;
        s.max2 = Pow2(max), s.min2 = Pow2(std::max(0.0, R - w));
        s.lo = openvdb::Coord(openvdb::math::Floor(s.P[0] - max), openvdb::math::Floor(s.P[1] - max),
                              openvdb::math::Floor(s.P[2] - max));
        s.hi = openvdb::Coord(openvdb::math::Ceil(s.P[0] + max), openvdb::math::Ceil(s.P[1] + max),
                              openvdb::math::Ceil(s.P[2] + max));
        const uint32_t id = uint32_t(spheres.size());
        const openvdb::Coord a = s.lo >> kLog2, b = s.hi >> kLog2;
        for (int i = a.x(); i <= b.x(); ++i)
            for (int j = a.y(); j <= b.y(); ++j)
                for (int k = a.z(); k <= b.z(); ++k) {
                    // Leaves whose nearest voxel is beyond the band get nothing.
                    const openvdb::Coord o(i * kDim, j * kDim, k * kDim);
                    double d2 = 0;
                    for (int axis = 0; axis < 3; ++axis) {
                        const double p = s.P[axis], near = std::clamp(p, double(o[axis]), double(o[axis] + kDim - 1));
                        d2 += Pow2(near - p);
                    }
                    if (d2 < s.max2) entries.push_back({o, id});
                }
        spheres.push_back(s);
    }
    std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        const auto key = [](const Entry& e) { return std::tuple(e.origin.x(), e.origin.y(), e.origin.z(), e.sphere); };
        return key(a) < key(b);
    });
    std::vector<size_t> starts;  // each leaf's first entry, then the end
    for (size_t e = 0; e < entries.size(); ++e)
        if (e == 0 || entries[e].origin != entries[e - 1].origin) starts.push_back(e);
    starts.push_back(entries.size());
    const size_t leaf_count = starts.size() - 1;
    std::vector<Leaf*> leaves(leaf_count, nullptr);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, leaf_count, 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t l = r.begin(); l < r.end(); ++l) {
            const openvdb::Coord o = entries[starts[l]].origin;
            alignas(64) float value[Leaf::SIZE];
            alignas(64) uint8_t deep[Leaf::SIZE];
            std::fill(std::begin(value), std::end(value), background);
            std::fill(std::begin(deep), std::end(deep), uint8_t(0));
            for (size_t e = starts[l]; e < starts[l + 1]; ++e) {
                const Sphere& s = spheres[entries[e].sphere];
                const openvdb::Coord lo = openvdb::Coord::maxComponent(s.lo, o),
                                     hi = openvdb::Coord::minComponent(s.hi, o.offsetBy(kDim - 1));
                // Whole rows along z, without branches (so they vectorise):
                // voxels outside the sphere's box are over a voxel beyond
                // its band, so the test leaves them.
                double z2[kDim];
                for (int k = 0; k < kDim; ++k) z2[k] = Pow2((o.z() + k) - s.P[2]);
                for (int x = lo.x(); x <= hi.x(); ++x) {
                    const double x2 = Pow2(x - s.P[0]);
                    for (int y = lo.y(); y <= hi.y(); ++y) {
                        const double x2y2 = x2 + Pow2(y - s.P[1]);
                        if (x2y2 >= s.max2) continue;  // so is every voxel of the row
                        const int row = ((x - o.x()) << (2 * kLog2)) + ((y - o.y()) << kLog2);
                        float* v = value + row;
                        uint8_t* in = deep + row;
                        // The square roots two at a time (SSE2's, correctly
                        // rounded like std::sqrt's, which its errno check
                        // keeps from vectorising).
                        alignas(16) double root[kDim];
#if defined(__SSE2__)
                        for (int k = 0; k < kDim; k += 2)
                            _mm_store_pd(root + k, _mm_sqrt_pd(_mm_add_pd(_mm_set1_pd(x2y2), _mm_loadu_pd(z2 + k))));
#else
                        for (int k = 0; k < kDim; ++k) root[k] = std::sqrt(x2y2 + z2[k]);
#endif
                        for (int k = 0; k < kDim; ++k) {
                            const double x2y2z2 = x2y2 + z2[k];
                            const float d = float(dx * (root[k] - s.R));
                            const bool band = x2y2z2 < s.max2, core = x2y2z2 <= s.min2;
                            in[k] |= uint8_t(core);
                            v[k] = band && !core && d < v[k] ? d : v[k];
                        }
                    }
                }
            }
            bool any = false;
            for (int i = 0; i < int(Leaf::SIZE); ++i) any |= deep[i] || value[i] < background;
            if (!any) continue;
            auto* leaf = new Leaf(o, background, false);
            for (openvdb::Index i = 0; i < Leaf::SIZE; ++i) {
                if (deep[i]) leaf->setValueOnly(i, inside);
                else if (value[i] < background) leaf->setValueOn(i, value[i]);
            }
            leaves[l] = leaf;
        }
    });
    for (Leaf* leaf : leaves)
        if (leaf) grid.tree().addLeaf(leaf);
    openvdb::tools::pruneLevelSet(grid.tree());
    return skipped;
}

}  // namespace fountain::vdb
