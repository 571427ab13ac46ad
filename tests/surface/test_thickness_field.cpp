// The film's thickness field (thickness_field.hpp) keeps the water: each
// texel's volume spreads over its row with weights that sum to one over
// the row's areas, so the field's volume, the sum of h times each texel's
// area, is the particles' volume to the weights' rounding (floats). Checked
// with rows stored (a narrow kernel) and summed on the fly (a kernel wide
// enough that the rows pass kCachedRowLength entries), over a first build
// and over builds after the particles moved (the spread of the changes);
// the table of h that outputs read against the sums; and one particle's h
// against the kernel worked out here, texel by texel.
#include "thickness_field.hpp"

#include "geometry/primitives.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace fountain;
using surface::ThicknessField;

namespace {

// Sum of h A over the texels: a whole texel is 2 area / res^2 of its
// triangle, one on the diagonal half of it.
double field_volume(const surface::FilmMesh& mesh, const ThicknessField& f) {
    const uint32_t res = f.resolution();
    double v = 0;
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
        const surface::FilmTriangle& tri = mesh.tri(t);
        const double cell = tri.e1.cross(tri.e2).norm() / (double(res) * res);
        for (uint32_t b = 0; b < res; ++b)
            for (uint32_t a = 0; a + b < res; ++a)
                v += f.at((t * res + b) * res + a) * (a + b + 1 == res ? 0.5 * cell : cell);
    }
    return v;
}

void expect_volume_kept(double kernel_radius, bool stored) {
    // A 1 m plane of 16 x 16 squares, 8 x 8 texels a triangle (1 cm texels).
    const geometry::Mesh plane = geometry::make_plane(1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 16);
    const surface::FilmMesh mesh(plane.view(), "plane");
    ThicknessField field(mesh, 8, kernel_radius, 1000.0);
    constexpr size_t n = 3000;
    std::vector<uint32_t> tri(n);
    std::vector<double> uv(2 * n), mass(n, 2.5e-5), vel(3 * n, 0.0);
    uint64_t key = 0;
    auto u = [&] { return ftn_random_uniform(9, 0, key++, 0, 0); };
    for (int build = 0; build < 4; ++build) {
        // Particles in the plane's middle half (the kernel's reach stays on
        // the mesh: at its open edges a row's weights are normalised over
        // what the mesh holds, so the volume is still kept); a third move
        // between builds.
        for (size_t i = 0; i < n; ++i) {
            if (build > 0 && u() > 1.0 / 3) continue;
            const uint32_t sq = uint32_t(16 * (4 + 8 * u())) + uint32_t(4 + 8 * u());
            tri[i] = 2 * sq + (u() < 0.5 ? 1 : 0);
            double a = u(), b = u();
            if (a + b > 1) a = 1 - a, b = 1 - b;
            uv[2 * i] = a, uv[2 * i + 1] = b;
        }
        field.build(tri.data(), uv.data(), mass.data(), vel.data(), n);
        const double water = n * 2.5e-5 / 1000.0;
        // The weights are floats (a relative 6e-8 each; a row's sum of w A
        // is one to about 1e-8, its errors of either sign); each term's
        // rounding to 1e-18 m is far below that.
        EXPECT_NEAR(field_volume(mesh, field), water, 1e-8 * water) << "build " << build;
        // The table outputs read is worked out on the triangles whose sums
        // changed (those another thread's rows reached included): it holds
        // at() everywhere.
        const ThicknessField::Table<double>& h = field.thickness();
        for (uint32_t j = 0; j < h.size(); ++j) ASSERT_EQ(h[j], field.at(j)) << "build " << build << " texel " << j;
    }
    EXPECT_EQ(field.stored_row_entries() > 0, stored);
}

}  // namespace

TEST(ThicknessField, KeepsTheVolumeWithStoredRows) { expect_volume_kept(0.03, true); }

TEST(ThicknessField, KeepsTheVolumeWithRowsSummedOnTheFly) { expect_volume_kept(0.25, false); }

namespace {

// One particle at a texel's centre: h at every texel is V W / Z, W = (1 -
// d^2 / eps^2)^2 of the centres' distance d (0 beyond eps), Z the sum of W A
// over the texels, to the float weights' rounding.
void expect_kernel_shape(double kernel_radius, bool stored) {
    const geometry::Mesh plane = geometry::make_plane(1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 16);
    const surface::FilmMesh mesh(plane.view(), "plane");
    constexpr uint32_t res = 8;
    ThicknessField field(mesh, res, kernel_radius, 1000.0);
    const uint32_t t = 2 * (16 * 8 + 8);  // a triangle at the middle
    const uint32_t tri[1] = {t};
    const double uv[2] = {2.5 / res, 1.5 / res}, mass[1] = {1e-3}, vel[3] = {0, 0, 0};
    field.build(tri, uv, mass, vel, 1);
    EXPECT_EQ(field.stored_row_entries() > 0, stored);
    const surface::Vec3 x = mesh.point(t, uv[0], uv[1]);
    std::vector<double> w(size_t(mesh.triangle_count()) * res * res, 0.0), area(w.size(), 0.0);
    double z = 0;
    for (uint32_t g = 0; g < mesh.triangle_count(); ++g) {
        const surface::FilmTriangle& f = mesh.tri(g);
        const double cell = f.e1.cross(f.e2).norm() / (double(res) * res);
        for (uint32_t b = 0; b < res; ++b)
            for (uint32_t a = 0; a + b < res; ++a) {
                const size_t j = (size_t(g) * res + b) * res + a;
                const double d2 = (mesh.point(g, (a + 0.5) / res, (b + 0.5) / res) - x).squaredNorm();
                const double s = 1 - d2 / (kernel_radius * kernel_radius);
                w[j] = s > 0 ? s * s : 0.0;
                area[j] = a + b + 1 == res ? 0.5 * cell : cell;
                z += w[j] * area[j];
            }
    }
    const double v = 1e-3 / 1000.0, peak = v / z;
    size_t inside = 0;
    const ThicknessField::Table<double>& h = field.thickness();  // (rows reach the other thread's triangles)
    for (size_t j = 0; j < w.size(); ++j) {
        ASSERT_NEAR(field.at(uint32_t(j)), v * w[j] / z, 1e-6 * peak) << "texel " << j;
        ASSERT_EQ(h[j], field.at(uint32_t(j))) << "texel " << j;
        inside += w[j] > 0;
    }
    EXPECT_GT(inside, 20u);
}

}  // namespace

TEST(ThicknessField, OneParticleSpreadsAsTheKernelWithStoredRows) { expect_kernel_shape(0.03, true); }

TEST(ThicknessField, OneParticleSpreadsAsTheKernelWithRowsSummedOnTheFly) { expect_kernel_shape(0.25, false); }
