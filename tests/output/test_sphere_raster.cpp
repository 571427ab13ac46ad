// The spray's level set is rasterised leaf by leaf on dense buffers
// (spray_surface.cpp): it must be the very grid OpenVDB's
// ParticlesToLevelSet gives for the same spheres (the method it replaced),
// voxel for voxel and bit for bit, tiles and inactive values included.
#include "vdb/spray_surface.hpp"

#include "output_test_util.hpp"
#include "vdb_test_util.hpp"

#include <gtest/gtest.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/ParticlesToLevelSet.h>

#include <tbb/task_arena.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <random>

using namespace fountain;

namespace {

struct Spheres {
    using PosType = openvdb::Vec3R;
    std::vector<openvdb::Vec3R> pos;
    std::vector<openvdb::Real> rad;
    size_t size() const { return pos.size(); }
    void getPos(size_t n, openvdb::Vec3R& p) const { p = pos[n]; }
    void getPosRad(size_t n, openvdb::Vec3R& p, openvdb::Real& r) const { p = pos[n], r = rad[n]; }
};

// Drops of random radii (from under a voxel to several band widths) in a
// small box, so they overlap, and some far larger than the band (voxels
// deep inside them are "inside" and inactive).
test::ParticleArrays random_drops(size_t n, double r_lo, double r_hi, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-0.03, 0.03), r(r_lo, r_hi);
    test::ParticleArrays d;
    for (size_t i = 0; i < n; ++i) {
        const double p[3] = {u(rng), u(rng), u(rng)}, v[3] = {0, 0, 0}, radius = r(rng);
        d.add(p, v, 1000.0 * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
    }
    return d;
}

// What SpraySurface used to do: ParticlesToLevelSet, spheres of the drops'
// radii, enlarged to 1.5 voxels (a hair above), then finalize(prune). On
// one thread: its parallel join (csgUnion of the tasks' trees) can leave
// band voxels active that the spheres taken in turn make "inside" (seen
// with drops over twice the band in radius), so only its one-thread
// result is one grid.
openvdb::FloatGrid::Ptr reference(const test::ParticleArrays& d, const SprayVdbSettings& s) {
    const double r_min = vdb::kMinRadiusVoxels * s.voxel * (1.0 + 1e-9), k = 3.0 / (4.0 * std::numbers::pi * 1000.0);
    Spheres list;
    for (size_t i = 0; i < d.mass.size(); ++i) {
        list.pos.emplace_back(d.pos[3 * i], d.pos[3 * i + 1], d.pos[3 * i + 2]);
        list.rad.push_back(std::max(std::cbrt(k * d.mass[i]) * s.radius_scale, r_min));
    }
    auto grid = openvdb::createLevelSet<openvdb::FloatGrid>(s.voxel, vdb::kHalfWidthVoxels);
    tbb::task_arena(1).execute([&] {
        openvdb::tools::ParticlesToLevelSet<openvdb::FloatGrid> raster(*grid);
        raster.setRmin(vdb::kMinRadiusVoxels);
        raster.rasterizeSpheres(list);
        raster.finalize(/*prune=*/true);
        EXPECT_EQ(raster.getMinCount() + raster.getMaxCount(), 0u);
    });
    return grid;
}

openvdb::FloatGrid::Ptr surface_of(const test::ParticleArrays& d, const SprayVdbSettings& s,
                                   const std::filesystem::path& path) {
    return test::written_grid<openvdb::FloatGrid>(d, s, path, "surface");
}

}  // namespace

TEST(SphereRaster, SameGridAsParticlesToLevelSet) {
    openvdb::initialize();
    test::TempDir dir;
    SprayVdbSettings s;
    s.enabled = true;
    struct Case {
        double voxel, r_lo, r_hi, scale;
        size_t n;
    };
    // Fine spray all enlarged to 1.5 voxels (the wedge shots'), mixed sizes,
    // drops of many band widths (inactive inside voxels), and crowded drops
    // of one radius deeper than the band (a leaf's spheres of one radius
    // are taken together: the nearest centre per voxel).
    for (const Case& c : {Case{0.005, 0.001, 0.004, 1.5, 3000}, Case{0.002, 0.0005, 0.006, 1.0, 1500},
                          Case{0.001, 0.004, 0.012, 1.0, 60}, Case{0.001, 0.006, 0.006, 1.0, 200}}) {
        s.voxel = c.voxel, s.radius_scale = c.scale;
        const auto drops = random_drops(c.n, c.r_lo, c.r_hi, uint32_t(c.n));
        const auto ours = surface_of(drops, s, dir.path() / "s.vdb");
        const auto theirs = reference(drops, s);
        ASSERT_GT(theirs->activeVoxelCount(), 1000u);
        SCOPED_TRACE(testing::Message() << "voxel " << c.voxel);
        test::expect_same_tree(ours->tree(), theirs->tree());
    }
}

TEST(SphereRaster, VoxelsDeeperThanTheBandAreInactiveInside) {
    // Two overlapping spheres twice the band in radius: the voxels deeper
    // inside than the band are inactive "inside" values, as
    // ParticlesToLevelSet leaves them.
    test::TempDir dir;
    const SprayVdbSettings s = test::enabled_at(0.001);
    test::ParticleArrays d;
    const double p[3] = {0.004, 0.0, -0.002}, q[3] = {0.0071, 0.0013, 0.0}, v[3] = {0, 0, 0};
    for (const double* c : {p, q}) d.add(c, v, 1000.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.006, 3));
    const auto ours = surface_of(d, s, dir.path() / "c.vdb");
    const auto theirs = reference(d, s);
    float centre = 0;
    EXPECT_FALSE(ours->tree().probeValue(openvdb::Coord(4, 0, -2), centre));
    EXPECT_LT(centre, 0.f);
    test::expect_same_tree(ours->tree(), theirs->tree());
}

TEST(SphereRaster, DropsOnLeafBordersAndNegativeCoordinates) {
    // Centres on and a hair either side of the 8-voxel leaf borders (and
    // voxel centres), on both sides of the origin, fine and a few band
    // widths in radius: each sphere's box spans several leaves, and the
    // leaves it only just misses or reaches must come out as
    // ParticlesToLevelSet leaves them.
    test::TempDir dir;
    SprayVdbSettings s = test::enabled_at(0.005);
    s.radius_scale = 1.0;
    std::mt19937 rng(17);
    std::uniform_int_distribution<int> leaf(-6, 5);
    std::uniform_real_distribution<double> r(0.001, 0.05);
    const double nudges[] = {0.0, 1e-9, -1e-9, 0.5, -0.5, 4.5};
    test::ParticleArrays d;
    for (int i = 0; i < 400; ++i) {
        double p[3];
        for (double& c : p) c = (8.0 * leaf(rng) + nudges[std::uniform_int_distribution<int>(0, 5)(rng)]) * s.voxel;
        const double v[3] = {0, 0, 0}, radius = i % 10 == 0 ? r(rng) : 0.002;
        d.add(p, v, 1000.0 * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
    }
    const auto ours = surface_of(d, s, dir.path() / "b.vdb");
    const auto theirs = reference(d, s);
    ASSERT_GT(theirs->activeVoxelCount(), 1000u);
    test::expect_same_tree(ours->tree(), theirs->tree());
}
