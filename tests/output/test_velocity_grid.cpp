// The spray's velocity grid "v" (spray_surface.cpp) is built leaf by leaf
// with its neighbours read straight from the leaves: it must be the grid
// the plain method gives, voxel for voxel and bit for bit. The reference
// here is that method written out voxel by voxel: each drop's kernel
// weights summed in drop order, the weighted velocity divided by the
// weights, then each ring of face neighbours (3 for spheres, 2 for
// anisotropic kernels) the mean of its neighbours already set, taken in
// the order +x -x +y -y +z -z.
#include "vdb/drop_kernels.hpp"
#include "vdb/spray_surface.hpp"
#include "vdb/velocity_grid.hpp"

#include "output_test_util.hpp"
#include "vdb_test_util.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <openvdb/openvdb.h>

#include <bit>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

using namespace fountain;

namespace {

openvdb::Vec3STree::Ptr reference(const std::vector<vdb::DropKernel>& kernels, double voxel, int passes) {
    openvdb::FloatTree sum(0.f);
    auto v = std::make_shared<openvdb::Vec3STree>(openvdb::Vec3s(0.f));
    for (const vdb::DropKernel& k : kernels) {
        const Eigen::Vector3d lo = (k.centre - k.half_box) / voxel, hi = (k.centre + k.half_box) / voxel;
        const openvdb::Vec3s vel(k.velocity.x(), k.velocity.y(), k.velocity.z());
        for (int z = int(std::ceil(lo.z())); z <= int(std::floor(hi.z())); ++z)
            for (int y = int(std::ceil(lo.y())); y <= int(std::floor(hi.y())); ++y)
                for (int x = int(std::ceil(lo.x())); x <= int(std::floor(hi.x())); ++x) {
                    const Eigen::Vector3d q = k.G * (Eigen::Vector3d(x, y, z) * voxel - k.centre);
                    const double q2 = q.squaredNorm();
                    if (q2 >= 1) continue;
                    const double t = 1 - q2;
                    const float w = float(t * t * t);
                    const openvdb::Coord c(x, y, z);
                    sum.setValue(c, sum.getValue(c) - w);
                    v->setValue(c, v->getValue(c) + w * vel);
                }
    }
    std::set<openvdb::Coord> set;
    for (auto it = v->beginValueOn(); it; ++it) {
        const float w = -sum.getValue(it.getCoord());
        it.setValue(w > 0 ? *it / w : openvdb::Vec3s(0.f));
        set.insert(it.getCoord());
    }
    for (int pass = 0; pass < passes; ++pass) {
        std::set<openvdb::Coord> ring;
        for (const openvdb::Coord& c : set)
            for (int axis = 0; axis < 3; ++axis)
                for (int sign : {1, -1}) {
                    openvdb::Coord n = c;
                    n[axis] += sign;
                    if (!set.count(n)) ring.insert(n);
                }
        std::vector<std::pair<openvdb::Coord, openvdb::Vec3s>> values;
        for (const openvdb::Coord& c : ring) {
            openvdb::Vec3s mean(0.f);
            int count = 0;
            for (int axis = 0; axis < 3; ++axis)
                for (int sign : {1, -1}) {
                    openvdb::Coord n = c;
                    n[axis] += sign;
                    if (set.count(n)) mean += v->getValue(n), ++count;
                }
            values.emplace_back(c, mean / float(count));
        }
        for (const auto& [c, value] : values) v->setValue(c, value), set.insert(c);
    }
    return v;
}

openvdb::Vec3STree::Ptr ours(const test::ParticleArrays& d, const SprayVdbSettings& s,
                             const std::filesystem::path& path) {
    return test::written_grid<openvdb::Vec3SGrid>(d, s, path, "v")->treePtr();
}

// Drops in a small box (so they overlap and their rings meet across leaf
// borders, on both sides of the origin), with random velocities.
test::ParticleArrays random_drops(size_t n, double box, double r_lo, double r_hi, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-box, box), r(r_lo, r_hi), speed(-3.0, 3.0);
    test::ParticleArrays d;
    for (size_t i = 0; i < n; ++i) {
        const double p[3] = {u(rng), u(rng), u(rng)}, v[3] = {speed(rng), speed(rng), speed(rng)}, radius = r(rng);
        d.add(p, v, 1000.0 * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
    }
    return d;
}

}  // namespace

TEST(VelocityGrid, SpheresSameGridAsVoxelByVoxel) {
    test::TempDir dir;
    SprayVdbSettings s = test::enabled_at(0.005);
    s.radius_scale = 1.5;  // the wedge shots'
    // Fine spray (all enlarged to 1.5 voxels), sparse and crowded, and
    // drops of a few voxels.
    for (const auto& [n, box, r_lo, r_hi] : {std::tuple(400, 0.2, 0.001, 0.003), std::tuple(2000, 0.05, 0.001, 0.003),
                                             std::tuple(300, 0.08, 0.004, 0.012)}) {
        SCOPED_TRACE(testing::Message() << n << " drops in " << box << " m");
        const auto d = random_drops(size_t(n), box, r_lo, r_hi, uint32_t(n));
        const auto set = d.set("spray", "spray");
        const double r_min = vdb::kMinRadiusVoxels * s.voxel * (1.0 + 1e-9);
        const auto theirs = reference(vdb::isotropic_kernels({&set}, s.radius_scale, r_min, 1.0), s.voxel, 3);
        ASSERT_GT(theirs->activeVoxelCount(), 10000u);
        test::expect_same_tree(*ours(d, s, dir.path() / "s.vdb"), *theirs);
    }
}

TEST(VelocityGrid, AnisotropicKernelsSameGridAsVoxelByVoxel) {
    test::TempDir dir;
    SprayVdbSettings s = test::enabled_at(0.004);
    s.anisotropic = true;
    const auto d = random_drops(1500, 0.04, 0.002, 0.004, 7);
    const auto set = d.set("spray", "spray");
    const auto theirs = reference(vdb::anisotropic_kernels({&set}, s.radius_scale), s.voxel, 2);
    ASSERT_GT(theirs->activeVoxelCount(), 10000u);
    test::expect_same_tree(*ours(d, s, dir.path() / "a.vdb"), *theirs);
}

TEST(VelocityGrid, LeafByLeafSumsChunksAsTheSplat) {
    // Over kSplatChunk drops: the splat sums each chunk of drops on its own
    // and adds the chunks in order; the leaf-by-leaf sums must do the same.
    SprayVdbSettings s = test::enabled_at(0.005);
    s.radius_scale = 1.5;
    const auto d = random_drops(2 * vdb::kSplatChunk + 5000, 0.06, 0.001, 0.003, 11);
    const auto set = d.set("spray", "spray");
    const double r_min = vdb::kMinRadiusVoxels * s.voxel * (1.0 + 1e-9);
    const auto kernels = vdb::isotropic_kernels({&set}, s.radius_scale, r_min, 1.0);
    std::vector<openvdb::Vec3R> centres;
    std::vector<openvdb::Real> radii;
    for (size_t i = 0; i < d.mass.size(); ++i) {
        centres.emplace_back(d.pos[3 * i], d.pos[3 * i + 1], d.pos[3 * i + 2]);
        radii.push_back(r_min);  // all drops are under it: the kernels' radius
    }
    auto level_set = openvdb::createLevelSet<openvdb::FloatGrid>(s.voxel, vdb::kHalfWidthVoxels);
    vdb::LeafBins bins;
    ASSERT_EQ(vdb::rasterise_spheres(*level_set, centres, radii, bins), 0u);
    const auto theirs = vdb::mean_velocity(vdb::splat(kernels, s.voxel));
    ASSERT_GT(theirs->activeVoxelCount(), 10000u);
    test::expect_same_tree(vdb::mean_velocity(kernels, bins, s.voxel)->tree(), theirs->tree());
}

TEST(VelocityGrid, SphereWeightsAnAxisAtATimeAreKernelWeights) {
    // mean_velocity takes a sphere's q^2 as (sq_x + sq_y) + sq_z from
    // axis_squares; it must be kernel_weight's, bit for bit, wherever the
    // support reaches: centres on and off the voxel lattice, both signs,
    // far from the origin, radii from under a voxel to many.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0), r(0.0006, 0.05);
    const double voxel = 0.005;
    size_t inside = 0;
    for (int n = 0; n < 400; ++n) {
        const double far = n % 4 == 0 ? 2000.0 : 1.0;
        test::ParticleArrays d;
        const double radius = r(rng);
        double p[3] = {far * u(rng), u(rng), u(rng)};
        if (n % 5 == 0) for (double& c : p) c = std::round(c / voxel) * voxel;  // on the lattice
        const double v[3] = {1, -2, 3};
        d.add(p, v, 1000.0 * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
        const auto set = d.set("spray", "spray");
        const vdb::DropKernel k = vdb::isotropic_kernels({&set}, 1.5, 0.0, 1.0).front();
        ASSERT_TRUE(vdb::is_diagonal(k));
        const openvdb::CoordBBox box = vdb::voxel_box(k, voxel);
        for (int x = box.min().x(); x <= box.max().x(); ++x)
            for (int y = box.min().y(); y <= box.max().y(); ++y)
                for (int z = box.min().z(); z <= box.max().z(); ++z) {
                    double sq[3][1];
                    const int c[3] = {x, y, z};
                    for (int axis = 0; axis < 3; ++axis) vdb::axis_squares(k, voxel, axis, c[axis], c[axis], sq[axis]);
                    const double q2 = (sq[0][0] + sq[1][0]) + sq[2][0];
                    float w = -1;
                    const bool in = vdb::kernel_weight(k, voxel, x, y, z, w);
                    ASSERT_EQ(in, q2 < 1) << x << " " << y << " " << z;
                    if (!in) continue;
                    const double t = 1 - q2;
                    ASSERT_EQ(std::bit_cast<uint32_t>(w), std::bit_cast<uint32_t>(float(t * t * t)));
                    ++inside;
                }
    }
    EXPECT_GT(inside, 100000u);
    // A rotated kernel's G is not diagonal: mean_velocity, for spheres only, refuses it.
    vdb::DropKernel rotated;
    rotated.G = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_FALSE(vdb::is_diagonal(rotated));
    EXPECT_THROW(vdb::mean_velocity({rotated}, vdb::LeafBins{}, voxel), std::invalid_argument);
}
