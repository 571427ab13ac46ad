// Anisotropic spray surfacing (a sheet of drops reads as one sheet) and the
// velocity grid "v" of every spray file.
#include "vdb/spray_surface.hpp"

#include "output_test_util.hpp"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <set>

using namespace fountain;

namespace {

constexpr double kVoxel = 1e-3;
constexpr double kRadius = 2e-3;  // 2 voxels

struct Drops : test::ParticleArrays {
    void add(double x, double y, double z, double vx, double vy, double vz, double r = kRadius) {
        const double p[3] = {x, y, z}, v[3] = {vx, vy, vz};
        ParticleArrays::add(p, v, 1000.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r);
    }
    output::ParticleSet set() const { return ParticleArrays::set("curtain", "spray"); }
};

// n x n drops in the plane z = z0 at spacing 2 r, all moving at (0.5, 0, -2).
Drops sheet(int n, double z0 = 0.3 * kVoxel) {
    Drops d;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) d.add(i * 2 * kRadius, j * 2 * kRadius, z0, 0.5, 0, -2);
    return d;
}

SprayVdbSettings anisotropic() {
    SprayVdbSettings s;
    s.enabled = true;
    s.voxel = kVoxel;
    s.anisotropic = true;
    return s;
}

struct Topology {
    size_t components = 0;
    long euler = 0;  // V - E + F of the whole mesh
};

Topology topology(const vdb::TriangleMesh& m) {
    const size_t nv = m.points.size() / 3;
    std::vector<size_t> parent(nv);
    std::iota(parent.begin(), parent.end(), size_t(0));
    auto find = [&](size_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    std::set<std::pair<uint32_t, uint32_t>> edges;
    std::set<uint32_t> used;
    for (size_t t = 0; t < m.triangles.size(); t += 3)
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = m.triangles[t + k], b = m.triangles[t + (k + 1) % 3];
            edges.insert({std::min(a, b), std::max(a, b)});
            used.insert(a);
            parent[find(a)] = find(b);
        }
    Topology top;
    std::set<size_t> roots;
    for (uint32_t v : used) roots.insert(find(v));
    top.components = roots.size();
    top.euler = long(used.size()) - long(edges.size()) + long(m.triangles.size() / 3);
    return top;
}

}  // namespace

TEST(SpraySheet, PlanarSheetIsOneSurfaceWithoutHolesThinnerThanFourVoxels) {
    const Drops d = sheet(20);
    const auto set = d.set();
    const auto surface = vdb::SpraySurface::build({&set}, anisotropic(), 1, 0.1);
    const vdb::TriangleMesh mesh = surface.mesh();
    ASSERT_FALSE(mesh.triangles.empty());
    const Topology t = topology(mesh);
    EXPECT_EQ(t.components, 1u);
    EXPECT_EQ(t.euler, 2);  // one closed surface of genus 0: no hole through the sheet
    // Thickness across the sheet, away from its rim.
    const double lo = 4 * kRadius, hi = 15 * 2 * kRadius;
    float zmin = 1e9f, zmax = -1e9f;
    for (size_t i = 0; i < mesh.points.size(); i += 3)
        if (mesh.points[i] > lo && mesh.points[i] < hi && mesh.points[i + 1] > lo && mesh.points[i + 1] < hi) {
            zmin = std::min(zmin, mesh.points[i + 2]);
            zmax = std::max(zmax, mesh.points[i + 2]);
        }
    RecordProperty("thickness_voxels", std::to_string((zmax - zmin) / kVoxel));
    RecordProperty("volume_factor", std::to_string(surface.volume_factor()));
    EXPECT_LT(zmax - zmin, 4 * kVoxel);
    EXPECT_GT(zmax - zmin, 0.5 * kVoxel);
    // The same drops as spheres are beads: touching at single points at best.
    SprayVdbSettings iso = anisotropic();
    iso.anisotropic = false;
    const Topology beads = topology(vdb::SpraySurface::build({&set}, iso, 1, 0.1).mesh());
    EXPECT_GT(beads.components, 1u);
    // The surface holds about the drops' water (no inflation), and says so.
    EXPECT_GT(surface.volume_factor(), 0.7);
    EXPECT_LT(surface.volume_factor(), 1.6);
}

TEST(SpraySheet, IsolatedDropKeepsItsVolume) {
    Drops d;
    d.add(0, 0, 0, 0, 0, 0, 3 * kVoxel);
    const auto set = d.set();
    const auto surface = vdb::SpraySurface::build({&set}, anisotropic(), 1, 0.1);
    EXPECT_NEAR(surface.volume_factor(), 1.0, 0.1);
}

TEST(SpraySheet, VelocityGridMatchesTheDrops) {
    test::TempDir dir;
    Drops d = sheet(10);
    // Isolated drops, each its own velocity.
    d.add(0.2, 0, 0, 1, 2, 3);
    d.add(0, 0.2, 0.1, -4, 0, 0.5);
    const auto set = d.set();
    for (bool aniso : {false, true}) {
        SprayVdbSettings s = anisotropic();
        s.anisotropic = aniso;
        const auto surface = vdb::SpraySurface::build({&set}, s, 3, 0.1);
        const auto path = dir.path() / (aniso ? "a.vdb" : "i.vdb");
        surface.write(path);
        std::vector<double> query;
        for (size_t i = 0; i < d.mass.size(); ++i) query.insert(query.end(), &d.pos[3 * i], &d.pos[3 * i] + 3);
        const vdb::LevelSetFile f = vdb::read_level_set(path, query);
        ASSERT_TRUE(f.has_velocity);
        ASSERT_EQ(f.velocity.size(), query.size());
        for (size_t i = 0; i < d.mass.size(); ++i)
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(f.velocity[3 * i + k], d.vel[3 * i + k], 1e-4) << "drop " << i << " anisotropic " << aniso;
        EXPECT_EQ(f.volume_factor >= 0, aniso);  // the factor is anisotropic metadata
        // The mesh carries the velocity at its vertices.
        const vdb::TriangleMesh mesh = surface.mesh();
        ASSERT_EQ(mesh.velocity.size(), mesh.points.size());
        for (size_t i = 0; i < mesh.points.size(); i += 3)
            if (std::abs(mesh.points[i + 2]) < 0.01 && mesh.points[i] < 0.1 && mesh.points[i + 1] < 0.1)
                EXPECT_NEAR(mesh.velocity[i + 2], -2.0, 1e-3) << "anisotropic " << aniso;
    }
}

TEST(SpraySheet, SameBitsForAnyThreadCount) {
    Drops d = sheet(30);
    for (int i = 0; i < 500; ++i) d.add(0.05 + 1e-4 * i, 0.01 * std::sin(i), 0.002 * std::cos(3.0 * i), i, 0, 0);
    const auto set = d.set();
    std::vector<float> one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = vdb::SpraySurface::build({&set}, anisotropic(), 1, 0.1).mesh().points;
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = vdb::SpraySurface::build({&set}, anisotropic(), 1, 0.1).mesh().points;
    }
    EXPECT_EQ(one, two);
}
