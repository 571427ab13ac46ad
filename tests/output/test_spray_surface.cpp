#include "vdb/spray_surface.hpp"

#include "output/output_error.hpp"
#include "output_test_util.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <random>

using namespace fountain;
using fountain::output::OutputError;

namespace {
struct Spray : test::ParticleArrays {
    output::ParticleSet set() const { return ParticleArrays::set("spray", "spray"); }
};
double drop_mass(double r) { return 1000.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r; }
Spray random_spray(size_t n, double radius, uint32_t seed = 7) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-0.1, 0.1);
    Spray s;
    for (size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) s.pos.push_back(u(rng)), s.vel.push_back(0);
        s.mass.push_back(drop_mass(radius));
        s.id.push_back(i);
    }
    return s;
}
SprayVdbSettings settings(double voxel) {
    SprayVdbSettings v;
    v.enabled = true;
    v.voxel = voxel;
    return v;
}
}  // namespace

TEST(SpraySurface, WrittenFileReadsBackWithTheSameVoxelsAndNegativeCentres) {
    test::TempDir dir;
    const Spray spray = random_spray(2000, 0.004);
    const auto set = spray.set();
    const auto surface = vdb::SpraySurface::build({&set}, settings(0.002), 12, 0.5);
    EXPECT_EQ(surface.particle_count(), 2000u);
    ASSERT_GT(surface.active_voxel_count(), 10000u);
    surface.write(dir.path() / "spray_0012.vdb");

    const auto file = vdb::read_level_set(dir.path() / "spray_0012.vdb", spray.pos);
    EXPECT_EQ(file.grid_name, "surface");
    EXPECT_TRUE(file.is_level_set);
    EXPECT_EQ(file.active_voxels, surface.active_voxel_count());
    EXPECT_DOUBLE_EQ(file.voxel_size, 0.002);
    EXPECT_EQ(file.frame, 12);
    EXPECT_DOUBLE_EQ(file.time, 0.5);
    ASSERT_EQ(file.values.size(), 2000u);
    size_t negative = 0;
    for (float v : file.values) negative += v < 0;
    EXPECT_EQ(negative, 2000u);
}

TEST(SpraySurface, EveryCompressionReadsBackTheSameValues) {
    test::TempDir dir;
    const Spray spray = random_spray(2000, 0.004);
    const auto set = spray.set();
    const auto surface = vdb::SpraySurface::build({&set}, settings(0.002), 1, 0.0);
    std::vector<float> values;
    std::vector<uintmax_t> sizes;
    for (VdbCompression c : {VdbCompression::ActiveMask, VdbCompression::Blosc, VdbCompression::Zip}) {
        const auto path = dir.path() / ("c" + std::to_string(int(c)) + ".vdb");
        surface.write(path, c);
        const auto file = vdb::read_level_set(path, spray.pos);
        EXPECT_EQ(file.active_voxels, surface.active_voxel_count());
        if (values.empty()) values = file.values;
        EXPECT_EQ(file.values, values);  // lossless: the same floats
        sizes.push_back(std::filesystem::file_size(path));
    }
    EXPECT_LT(sizes[1], sizes[0]);  // Blosc and zlib make the file smaller
    EXPECT_LT(sizes[2], sizes[0]);
}

TEST(SpraySurface, ParticlesSmallerThanAVoxelStillShow) {
    test::TempDir dir;
    // 0.1 voxel radius: ParticlesToLevelSet alone would skip every one.
    const Spray spray = random_spray(200, 0.0002);
    const auto set = spray.set();
    const auto surface = vdb::SpraySurface::build({&set}, settings(0.002), 0, 0.0);
    EXPECT_GT(surface.active_voxel_count(), 200u);
    surface.write(dir.path() / "s.vdb");
    const auto file = vdb::read_level_set(dir.path() / "s.vdb", spray.pos);
    for (float v : file.values) EXPECT_LT(v, 0.f);
}

TEST(SpraySurface, ZeroParticlesGiveAnEmptyGrid) {
    test::TempDir dir;
    const auto surface = vdb::SpraySurface::build({}, settings(0.005), 3, 0.1);
    EXPECT_EQ(surface.active_voxel_count(), 0u);
    EXPECT_TRUE(surface.mesh().triangles.empty());
    surface.write(dir.path() / "e.vdb");
    const auto file = vdb::read_level_set(dir.path() / "e.vdb");
    EXPECT_EQ(file.active_voxels, 0u);
    EXPECT_TRUE(file.is_level_set);
    EXPECT_EQ(file.frame, 3);
}

TEST(SpraySurface, MeshOfOneDropIsAnOutwardSphere) {
    Spray one;
    one.pos = {0.01, 0.02, 0.03};
    one.vel = {0, 0, 0};
    const double r = 0.02;
    one.mass = {drop_mass(r)};
    one.id = {0};
    const auto set = one.set();
    const auto mesh = vdb::SpraySurface::build({&set}, settings(0.001), 0, 0).mesh();
    ASSERT_GT(mesh.triangles.size(), 300u);
    // Signed volume by the divergence theorem: positive iff counter-clockwise from outside.
    double volume = 0;
    for (size_t t = 0; t < mesh.triangles.size(); t += 3) {
        Eigen::Vector3d p[3];
        for (int k = 0; k < 3; ++k) {
            const float* q = &mesh.points[3 * mesh.triangles[t + k]];
            p[k] = Eigen::Vector3d(q[0], q[1], q[2]);
        }
        volume += p[0].dot(p[1].cross(p[2])) / 6.0;
    }
    const double expected = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    EXPECT_NEAR(volume / expected, 1.0, 0.05);
}

TEST(SpraySurface, RadiusScaleGrowsTheSurface) {
    const Spray spray = random_spray(50, 0.004);
    const auto set = spray.set();
    SprayVdbSettings big = settings(0.002);
    big.radius_scale = 2.0;
    EXPECT_GT(vdb::SpraySurface::build({&set}, big, 0, 0).active_voxel_count(),
              vdb::SpraySurface::build({&set}, settings(0.002), 0, 0).active_voxel_count() * 2);
}

TEST(SpraySurface, BadInputIsAnError) {
    Spray spray = random_spray(5, 0.004);
    auto set = spray.set();
    EXPECT_THROW(vdb::SpraySurface::build({&set}, settings(0.0), 0, 0), OutputError);
    spray.pos[4] = NAN;
    set = spray.set();
    EXPECT_THROW(vdb::SpraySurface::build({&set}, settings(0.002), 0, 0), OutputError);
    EXPECT_THROW(vdb::read_level_set("/nonexistent/x.vdb"), OutputError);
}

// The spheres handed to the preview are those rasterised: the level set is
// their union, so it is zero on the union's outer surface (to within a
// quarter of a voxel: trilinear sampling of a curved distance, the worst on
// the 1.5-voxel spheres), and the
// radii are the drops' own, scaled, at least 1.5 voxels.
TEST(SpraySurface, LevelSetIsTheUnionOfItsSpheres) {
    test::TempDir dir;
    const double voxel = 0.002;
    Spray spray = random_spray(40, 0.004);
    for (int i = 0; i < 10; ++i) spray.mass[size_t(i)] = drop_mass(0.0005);  // enlarged to 1.5 voxels
    const auto set = spray.set();
    SprayVdbSettings s = settings(voxel);
    s.radius_scale = 1.25;
    const auto surface = vdb::SpraySurface::build({&set}, s, 0, 0.0);
    const std::vector<float>& spheres = surface.spheres();
    ASSERT_EQ(spheres.size(), 4 * spray.mass.size());
    for (size_t i = 0; i < spray.mass.size(); ++i) {
        for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(spheres[4 * i + k], float(spray.pos[3 * i + k]));
        EXPECT_NEAR(spheres[4 * i + 3], i < 10 ? 1.5 * voxel : 1.25 * 0.004, 1e-6) << i;
    }
    // Points on each sphere (six directions) farther than 2 voxels from any other.
    auto centre = [&](size_t i) { return Eigen::Vector3d(spheres[4 * i], spheres[4 * i + 1], spheres[4 * i + 2]); };
    std::vector<double> query;
    for (size_t i = 0; i < spray.mass.size(); ++i)
        for (int axis = 0; axis < 3; ++axis)
            for (double sign : {-1.0, 1.0}) {
                Eigen::Vector3d p = centre(i);
                p[axis] += sign * spheres[4 * i + 3];
                bool alone = true;
                for (size_t j = 0; j < spray.mass.size(); ++j)
                    alone &= j == i || (p - centre(j)).norm() > spheres[4 * j + 3] + 2 * voxel;
                if (alone) query.insert(query.end(), {p.x(), p.y(), p.z()});
            }
    ASSERT_GT(query.size(), 3 * 100u);
    surface.write(dir.path() / "u.vdb");
    for (float v : vdb::read_level_set(dir.path() / "u.vdb", query).values) EXPECT_NEAR(v, 0.0, 0.25 * voxel);
    s.anisotropic = true;
    EXPECT_TRUE(vdb::SpraySurface::build({&set}, s, 0, 0.0).spheres().empty());
}
