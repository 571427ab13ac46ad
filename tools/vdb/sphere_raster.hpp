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
#include <cstring>
#include <limits>
#include <tuple>
#include <vector>

namespace fountain::vdb {

// A leaf's origin and one item (a sphere, a kernel) that reaches it.
struct LeafEntry {
    openvdb::Coord origin;
    uint32_t item;
};

// Entries grouped by leaf (group_by_leaf): leaf l's are entries[starts[l]]
// up to entries[starts[l + 1]], its items in the order they were listed.
struct LeafBins {
    std::vector<LeafEntry> entries;
    std::vector<size_t> starts;
    size_t leaf_count() const { return starts.empty() ? 0 : starts.size() - 1; }
};

// Orders the entries by leaf origin (x, then y, then z), keeping the order
// they came in within each leaf (so items stay in the order they were
// listed): a stable radix sort on the origins' leaf indices, 8 bits a pass
// over the bits their range needs (std::stable_sort if it needs over 64).
inline void group_by_leaf(std::vector<LeafEntry>& entries) {
    if (entries.empty()) return;
    constexpr int kLog2 = int(openvdb::FloatTree::LeafNodeType::LOG2DIM);
    openvdb::Coord lo = entries[0].origin >> kLog2, hi = lo;
    for (const LeafEntry& e : entries) {
        const openvdb::Coord c = e.origin >> kLog2;
        lo.minComponent(c), hi.maxComponent(c);
    }
    int bits[3];
    for (int axis = 0; axis < 3; ++axis) {
        const uint64_t span = uint64_t(int64_t(hi[axis]) - int64_t(lo[axis]));
        bits[axis] = span == 0 ? 0 : 64 - __builtin_clzll(span);
    }
    const int total = bits[0] + bits[1] + bits[2];
    if (total > 64) {
        std::stable_sort(entries.begin(), entries.end(), [](const LeafEntry& a, const LeafEntry& b) {
            return std::tuple(a.origin.x(), a.origin.y(), a.origin.z()) < std::tuple(b.origin.x(), b.origin.y(), b.origin.z());
        });
        return;
    }
    const auto key = [&](const LeafEntry& e) {
        const openvdb::Coord c = (e.origin >> kLog2) - lo;
        return (((uint64_t(uint32_t(c.x())) << bits[1]) | uint64_t(uint32_t(c.y()))) << bits[2]) | uint64_t(uint32_t(c.z()));
    };
    std::vector<uint64_t> keys(entries.size()), keys_out(entries.size());
    for (size_t e = 0; e < entries.size(); ++e) keys[e] = key(entries[e]);
    std::vector<LeafEntry> out(entries.size());
    for (int shift = 0; shift < total; shift += 8) {
        size_t count[257] = {};
        for (const uint64_t k : keys) ++count[((k >> shift) & 0xff) + 1];
        for (int d = 0; d < 256; ++d) count[d + 1] += count[d];
        for (size_t e = 0; e < entries.size(); ++e) {
            const size_t to = count[(keys[e] >> shift) & 0xff]++;
            out[to] = entries[e], keys_out[to] = keys[e];
        }
        entries.swap(out), keys.swap(keys_out);
    }
}

// One row of 8 voxels along z of a leaf against a sphere of index-space
// radius R (or the nearest of several of that radius): each voxel's
// squared distance q[k] to the centre, in the band (< max2) and not deeper
// (> min2), takes dx (sqrt - R) rounded to float if that is below its
// value; a voxel deeper (<= min2) sets its bit of `deep`. The square roots
// only for pairs that hold a band voxel (SSE2's, rounded as std::sqrt's,
// which its errno check keeps from vectorising).
inline void band_row(float* v, uint8_t& deep, const double* q8, double max2, double min2, double R, double dx) {
#if defined(__SSE2__)
    __m128d q[4];
    int band = 0, core = 0;
    for (int h = 0; h < 4; ++h) {
        q[h] = _mm_loadu_pd(q8 + 2 * h);
        band |= _mm_movemask_pd(_mm_cmplt_pd(q[h], _mm_set1_pd(max2))) << (2 * h);
        core |= _mm_movemask_pd(_mm_cmple_pd(q[h], _mm_set1_pd(min2))) << (2 * h);
    }
    deep |= uint8_t(core);
    band &= ~core;
    for (int half = 0; half < 2; ++half) {
        if (((band >> (4 * half)) & 15) == 0) continue;
        __m128 d[2], take[2];
        for (int p = 0; p < 2; ++p) {
            const int h = 2 * half + p;
            const __m128d root = (band >> (2 * h)) & 3 ? _mm_sqrt_pd(q[h]) : _mm_setzero_pd();
            d[p] = _mm_cvtpd_ps(_mm_mul_pd(_mm_set1_pd(dx), _mm_sub_pd(root, _mm_set1_pd(R))));
            take[p] = _mm_castpd_ps(_mm_andnot_pd(_mm_cmple_pd(q[h], _mm_set1_pd(min2)),
                                                  _mm_cmplt_pd(q[h], _mm_set1_pd(max2))));
        }
        // The two pairs' doubles as four floats (the masks' low halves).
        const __m128 dist = _mm_movelh_ps(d[0], d[1]);
        const __m128 in_band = _mm_shuffle_ps(take[0], take[1], _MM_SHUFFLE(2, 0, 2, 0));
        const __m128 old = _mm_loadu_ps(v + 4 * half);
        const __m128 now = _mm_and_ps(in_band, _mm_cmplt_ps(dist, old));
        _mm_storeu_ps(v + 4 * half, _mm_or_ps(_mm_and_ps(now, dist), _mm_andnot_ps(now, old)));
    }
#else
    for (int k = 0; k < 8; ++k) {
        const bool band = q8[k] < max2, core = q8[k] <= min2;
        deep |= uint8_t(core) << k;
        if (band && !core) {
            const float d = float(dx * (std::sqrt(q8[k]) - R));
            v[k] = d < v[k] ? d : v[k];
        }
    }
#endif
}

// q[k] = min(q[k], c + z2[k]) for a row of 8, as minpd's (c + z2[k] < q[k]
// ? c + z2[k] : q[k]; no q is NaN or -0, so the same value as std::min):
// GCC's 4-wide vectors, two SSE2 instructions each in the baseline build,
// one in fill_leaf's AVX2 clone.
inline void min_row(double* q, double c, const double* z2) {
#if defined(__GNUC__)
    typedef double Four __attribute__((vector_size(32)));
    for (int h = 0; h < 8; h += 4) {
        Four a, b;
        std::memcpy(&a, z2 + h, sizeof a);
        std::memcpy(&b, q + h, sizeof b);
        a += c;
        const Four m = a < b ? a : b;
        std::memcpy(q + h, &m, sizeof m);
    }
#else
    for (int k = 0; k < 8; ++k) q[k] = c + z2[k] < q[k] ? c + z2[k] : q[k];
#endif
}

// Bit k set where v[k] < limit (kBelow) or v[k] == limit (kEqual), for 64 values.
enum class FloatTest { kBelow, kEqual };
template <FloatTest T>
inline uint64_t test_bits(const float* v, float limit) {
    uint64_t bits = 0;
#if defined(__SSE2__)
    const __m128 l = _mm_set1_ps(limit);
    for (int k = 0; k < 64; k += 4) {
        const __m128 x = _mm_loadu_ps(v + k);
        bits |= uint64_t(_mm_movemask_ps(T == FloatTest::kBelow ? _mm_cmplt_ps(x, l) : _mm_cmpeq_ps(x, l))) << k;
    }
#else
    for (int k = 0; k < 64; ++k) bits |= uint64_t(T == FloatTest::kBelow ? v[k] < limit : v[k] == limit) << k;
#endif
    return bits;
}
inline uint64_t below(const float* v, float limit) { return test_bits<FloatTest::kBelow>(v, limit); }

// A sphere as rasterise_spheres uses it: index-space centre and radius,
// its band's outer and inner squared radii, its box of voxels.
struct RasterSphere {
    openvdb::Vec3R P;
    double R, max2, min2;
    openvdb::Coord lo, hi;
};

// Built for the baseline and for AVX2 (min_row's vectors one instruction
// wide there; no FMA, so the same bits), the CPU's pick made at load.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(FOUNTAIN_PORTABLE_KERNELS)
#define FOUNTAIN_VDB_HOT __attribute__((target_clones("avx2", "default")))
#else
#define FOUNTAIN_VDB_HOT
#endif

// One leaf of rasterise_spheres, at origin o, from the spheres `ids` that
// reach it (reordered here); null if it holds no voxel of the band or
// deeper.
//
// The leaf's spheres, those of one radius together: for them a voxel's
// distance is that of its nearest centre (the rounded dx (sqrt(q) - R)
// grows with q), so each run keeps the least squared distance per voxel
// and takes one root per voxel at the end. The order changes nothing (a
// minimum and an "or").
FOUNTAIN_VDB_HOT static openvdb::FloatTree::LeafNodeType* fill_leaf(const RasterSphere* spheres,
                                                                     std::vector<uint32_t>& ids, openvdb::Coord o,
                                                                     double dx, float background) {
    using openvdb::math::Pow2;
    using Leaf = openvdb::FloatTree::LeafNodeType;
    constexpr int kDim = int(Leaf::DIM), kLog2 = int(Leaf::LOG2DIM);
    const float inside = -background;
    alignas(64) float value[Leaf::SIZE];
    uint8_t deep[Leaf::SIZE / kDim] = {};  // a bit per voxel deeper than the band, a byte per row
    std::fill(std::begin(value), std::end(value), background);
    const auto by_radius = [&](uint32_t i, uint32_t j) { return spheres[i].R < spheres[j].R; };
    if (!std::is_sorted(ids.begin(), ids.end(), by_radius)) std::sort(ids.begin(), ids.end(), by_radius);
    alignas(64) double q_min[Leaf::SIZE];
    for (size_t run = 0, end = 0; run < ids.size(); run = end) {
        const RasterSphere& first = spheres[ids[run]];
        // Every row of a sphere's box takes its minimum, none tested first
        // (a data-dependent branch a row): a row beyond the band gets only
        // squares >= max2, the run's (one radius, one band), which band_row
        // finds neither in the band nor deeper, as if the row were left.
        std::fill(std::begin(q_min), std::end(q_min), std::numeric_limits<double>::infinity());
        uint64_t touched = 0;  // the rows of q_min this run has reached
        for (end = run; end < ids.size() && spheres[ids[end]].R == first.R; ++end) {
            const RasterSphere& s = spheres[ids[end]];
            const openvdb::Coord lo = openvdb::Coord::maxComponent(s.lo, o) - o,
                                 hi = openvdb::Coord::minComponent(s.hi, o.offsetBy(kDim - 1)) - o;
            if (lo.x() > hi.x() || lo.y() > hi.y() || lo.z() > hi.z()) continue;  // (its entry says it reaches)
            // Whole rows along z: voxels outside the sphere's box are over a
            // voxel beyond its band, so they take squares beyond it too. The
            // squares along y and z once per sphere and leaf (the same numbers).
            double y2[kDim], z2[kDim];
            for (int k = 0; k < kDim; ++k) y2[k] = Pow2((o.y() + k) - s.P[1]), z2[k] = Pow2((o.z() + k) - s.P[2]);
            const uint64_t rows = ((uint64_t(2) << (hi.y() - lo.y())) - 1) << lo.y();  // lo.y..hi.y of one x
            for (int x = lo.x(); x <= hi.x(); ++x) {
                const double x2 = Pow2((o.x() + x) - s.P[0]);
                double* q = q_min + (x << kLog2) * kDim;
                for (int y = lo.y(); y <= hi.y(); ++y) min_row(q + y * kDim, x2 + y2[y], z2);
                touched |= rows << (x << kLog2);
            }
        }
        for (; touched; touched &= touched - 1) {
            const int row = __builtin_ctzll(touched);
            band_row(value + row * kDim, deep[row], q_min + row * kDim, first.max2, first.min2, first.R, dx);
        }
    }
    // Deep voxels hold "inside" (inactive), band voxels their distance
    // (active), the rest the background (inactive).
    openvdb::util::NodeMask<3> on;
    bool any = false;
    for (openvdb::Index w = 0; w < Leaf::SIZE / 64; ++w) {
        uint64_t in;  // the deep bits of rows 8 w to 8 w + 7, a byte each (little-endian)
        std::memcpy(&in, deep + 8 * w, sizeof in);
        const uint64_t word = below(value + 64 * w, background) & ~in;
        for (uint64_t b = in; b; b &= b - 1) value[64 * w + __builtin_ctzll(b)] = inside;
        on.template getWord<uint64_t>(w) = word;
        any |= word != 0;
    }
    for (const uint8_t d : deep) any |= d != 0;
    if (!any) return nullptr;
    auto* leaf = new Leaf(o, background, false);
    std::copy(std::begin(value), std::end(value), leaf->buffer().data());
    leaf->setValueMask(on);
    return leaf;
}

// The narrow-band level set of the spheres' union: the same voxels and bits
// as OpenVDB's ParticlesToLevelSet::rasterizeSpheres on one thread followed
// by finalize(prune), whose per-sphere arithmetic this repeats (index-space
// centre, radius and band in voxels, each voxel's squared distance summed
// x, y, z in double, its distance dx (|c - P| - R) rounded to float). A
// voxel takes the smallest distance any sphere gives it, or the inactive
// "inside" value if it lies deeper than the band in any sphere; neither
// depends on the spheres' order, so the work goes leaf by leaf: each sphere
// is listed under the 8^3 leaves its box reaches (grouped by leaf, so the
// leaves and their order are fixed), and each leaf is filled on a dense buffer
// (rows along z, the leaf's fastest axis; its spheres of one radius through
// their least squared distance per voxel), in parallel, then the leaves go
// into the tree in order. Spheres under 1.5 or over 100 voxels in radius
// are skipped and counted, as ParticlesToLevelSet does (its limits).
// Returns the count of skipped spheres; `bins` gets the leaves each sphere
// (its index among those not skipped) reaches, so other grids of the same
// drops can use them (the spray's velocity).
inline size_t rasterise_spheres(openvdb::FloatGrid& grid, const std::vector<openvdb::Vec3R>& centres,
                                const std::vector<openvdb::Real>& radii, LeafBins& bins) {
    using openvdb::math::Pow2;
    using Leaf = openvdb::FloatTree::LeafNodeType;
    constexpr int kDim = int(Leaf::DIM), kLog2 = int(Leaf::LOG2DIM);
    const openvdb::math::MapBase& map = *grid.transform().baseMap();
    const double dx = grid.voxelSize()[0], inv_dx = 1 / dx;
    const float background = grid.background();
    const double w = double(background) / dx;  // the band, in voxels
    constexpr double kRmin = 1.5, kRmax = 100.0;  // ParticlesToLevelSet's defaults
    std::vector<RasterSphere> spheres;
    spheres.reserve(centres.size());
    size_t skipped = 0;
    // (leaf origin, sphere) for every leaf a sphere's band reaches.
    std::vector<LeafEntry>& entries = bins.entries;
    entries.clear();
    for (size_t n = 0; n < centres.size(); ++n) {
        const double R = inv_dx * radii[n];
        if (R < kRmin || R > kRmax) {
            ++skipped;
            continue;
        }
        RasterSphere s;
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
    group_by_leaf(entries);
    std::vector<size_t>& starts = bins.starts;  // each leaf's first entry, then the end
    starts.clear();
    for (size_t e = 0; e < entries.size(); ++e)
        if (e == 0 || entries[e].origin != entries[e - 1].origin) starts.push_back(e);
    starts.push_back(entries.size());
    const size_t leaf_count = bins.leaf_count();
    std::vector<Leaf*> leaves(leaf_count, nullptr);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, leaf_count, 16), [&](const tbb::blocked_range<size_t>& r) {
        std::vector<uint32_t> ids;
        for (size_t l = r.begin(); l < r.end(); ++l) {
            ids.clear();
            for (size_t e = starts[l]; e < starts[l + 1]; ++e) ids.push_back(entries[e].item);
            leaves[l] = fill_leaf(spheres.data(), ids, entries[starts[l]].origin, dx, background);
        }
    });
    for (Leaf* leaf : leaves)
        if (leaf) grid.tree().addLeaf(leaf);
    openvdb::tools::pruneLevelSet(grid.tree());
    return skipped;
}

}  // namespace fountain::vdb
