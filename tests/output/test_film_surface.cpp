// The film layer mesh: volume, closedness, texel resolution, attributes.
#include "output/film_surface.hpp"

#include "output/output_error.hpp"
#include "output_test_util.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <random>

using namespace fountain;
using namespace fountain::output;
using fountain::test::TempDir;

namespace {

// A film field on a mesh: thickness per texel, one velocity for all.
struct Field {
    geometry::Mesh mesh;
    uint32_t res;
    std::vector<double> h;
    std::vector<float> v;
    Field(geometry::Mesh m, uint32_t r) : mesh(std::move(m)), res(r) {
        h.assign(size_t(mesh.triangle_count()) * res * res, 0.0);
        v.assign(h.size() * 3, 0.f);
    }
    double& at(uint32_t t, uint32_t a, uint32_t b) { return h[(size_t(t) * res + b) * res + a]; }
    FilmView view() const {
        FilmView f;
        f.module = "film";
        f.mesh = &mesh;
        f.field.struct_size = sizeof f.field;
        f.field.geometry = "box";
        f.field.triangle_count = mesh.triangle_count();
        f.field.resolution = res;
        f.field.thickness = h.data();
        f.field.velocity = v.data();
        f.field.density = 1000;
        return f;
    }
    // sum(texel area * thickness), texel by texel.
    double volume() const {
        double sum = 0;
        for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
            const uint32_t* c = &mesh.triangles[3 * t];
            auto P = [&](int k) { return Eigen::Vector3d(&mesh.vertices[3 * c[k]]); };
            const double area = 0.5 * (P(1) - P(0)).cross(P(2) - P(0)).norm();
            for (uint32_t b = 0; b < res; ++b)
                for (uint32_t a = 0; a + b < res; ++a) sum += texel_area(area, res, a, b) * h[(size_t(t) * res + b) * res + a];
        }
        return sum;
    }
};

// A square [0, L]^2 in the plane z = 0 as two triangles, normal +z.
geometry::Mesh square(double L) {
    geometry::Mesh m;
    m.name = "square";
    m.vertices = {0, 0, 0, L, 0, 0, 0, L, 0, L, L, 0};
    m.triangles = {0, 1, 2, 3, 2, 1};
    return m;
}

// Signed volume of a closed mesh (divergence theorem).
double enclosed_volume(const FilmLayer& l) {
    double v = 0;
    for (size_t t = 0; t < l.triangles.size(); t += 3) {
        Eigen::Vector3d p[3];
        for (int k = 0; k < 3; ++k) p[k] = Eigen::Vector3f(&l.points[3 * l.triangles[t + k]]).cast<double>();
        v += p[0].dot(p[1].cross(p[2])) / 6;
    }
    return v;
}

// Every undirected edge in exactly two faces, run once each way.
void expect_closed(const FilmLayer& l) {
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    for (size_t t = 0; t < l.triangles.size(); t += 3)
        for (int k = 0; k < 3; ++k) ++directed[{l.triangles[t + k], l.triangles[t + (k + 1) % 3]}];
    size_t bad = 0;
    for (const auto& [e, n] : directed) {
        auto back = directed.find({e.second, e.first});
        if (n != 1 || back == directed.end() || back->second != 1) ++bad;
    }
    EXPECT_EQ(bad, 0u) << "of " << directed.size() << " directed edges";
}

}  // namespace

TEST(FilmSurface, UniformFilmOnABoxHoldsItsVolumeAndIsClosed) {
    Field f(test::box_mesh({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}), 8);
    std::fill(f.h.begin(), f.h.end(), 1e-3);
    FilmSurfacer s;
    const FilmLayer l = s.build(f.view());
    EXPECT_NEAR(l.water_volume, 6 * 1e-3, 1e-12);  // 6 m^2 of 1 mm
    EXPECT_NEAR(enclosed_volume(l), l.water_volume, 0.05 * l.water_volume);
    EXPECT_EQ(l.visual_volume, 0.0);
    expect_closed(l);
    for (float h : l.thickness) EXPECT_NEAR(h, 1e-3, 1e-9);
}

TEST(FilmSurface, PatchyFilmHoldsTheFieldsVolumeAndIsClosed) {
    Field f(test::box_mesh({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}), 8);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    // Half the texels wet, 0.1 to 2 mm: many wet texels touch only at a corner.
    for (double& h : f.h) h = u(rng) < 0.5 ? 1e-4 + 1.9e-3 * u(rng) : 0.0;
    FilmSurfacer s;
    const FilmLayer l = s.build(f.view());
    EXPECT_NEAR(l.water_volume, f.volume(), 1e-12);
    EXPECT_NEAR(enclosed_volume(l), l.water_volume, 0.05 * l.water_volume);
    expect_closed(l);
    // A second frame on the same lattice (cached) gives the same layer.
    const FilmLayer again = s.build(f.view());
    EXPECT_EQ(again.points, l.points);
    EXPECT_EQ(again.triangles, l.triangles);
}

TEST(FilmSurface, OneLineOfWetTexelsIsNarrowerThanATriangle) {
    // A 1 m square of two triangles; at 32 texels per edge a line of texels
    // a = 10 (x from 10/32 to 11/32 m) running the whole height.
    Field f(square(1.0), 32);
    for (uint32_t b = 0; b + 10 < 32; ++b) f.at(0, 10, b) = 2e-3;
    FilmSurfacer s;
    const FilmLayer l = s.build(f.view());
    ASSERT_FALSE(l.points.empty());
    float xmin = 1e9f, xmax = -1e9f, ymin = 1e9f, ymax = -1e9f;
    for (size_t i = 0; i < l.points.size(); i += 3) {
        xmin = std::min(xmin, l.points[i]), xmax = std::max(xmax, l.points[i]);
        ymin = std::min(ymin, l.points[i + 1]), ymax = std::max(ymax, l.points[i + 1]);
    }
    EXPECT_LE(xmax - xmin, 2.0f / 32 + 1e-6f);  // a texel and its diagonal neighbour
    EXPECT_LT(xmax - xmin, 0.1f);               // a triangle is 1 m wide
    EXPECT_GT(ymax - ymin, 0.6f);               // and it runs down the plane
    EXPECT_NEAR(enclosed_volume(l), l.water_volume, 0.05 * l.water_volume);
    expect_closed(l);
}

TEST(FilmSurface, TopIsSmoothAcrossTriangleEdges) {
    // Wet everywhere on the square: the diagonal edge between the two
    // triangles is welded, so the top has no crack: the layer's only walls
    // are on the square's outer boundary (4 sides, 32 edges each, 2 faces per edge).
    Field f(square(1.0), 32);
    std::fill(f.h.begin(), f.h.end(), 1e-3);
    FilmSurfacer s;
    const FilmLayer l = s.build(f.view());
    EXPECT_EQ(l.triangles.size() / 3, 2u * 2 * 32 * 32 + 4u * 32 * 2);
    expect_closed(l);
}

TEST(FilmSurface, VelocityAndThicknessPerVertex) {
    Field f(square(1.0), 4);
    std::fill(f.h.begin(), f.h.end(), 5e-4);
    for (size_t i = 0; i < f.v.size(); i += 3) f.v[i] = 0.5f, f.v[i + 2] = -1.f;
    FilmSurfacer s;
    const FilmLayer l = s.build(f.view());
    ASSERT_EQ(l.velocity.size(), l.points.size());
    for (size_t i = 0; i < l.velocity.size(); i += 3) {
        EXPECT_FLOAT_EQ(l.velocity[i], 0.5f);
        EXPECT_FLOAT_EQ(l.velocity[i + 2], -1.f);
    }
    // The top lies 0.5 mm above the plane, the bottom on it.
    const size_t half = l.points.size() / 6;
    for (size_t i = 0; i < half; ++i) EXPECT_NEAR(l.points[3 * i + 2], 5e-4, 1e-9);
    for (size_t i = half; i < 2 * half; ++i) EXPECT_EQ(l.points[3 * i + 2], 0.f);
}

TEST(FilmSurface, MinimumThicknessIsReportedApart) {
    Field f(square(1.0), 4);
    std::fill(f.h.begin(), f.h.end(), 1e-5);
    FilmSurfacer s;
    const FilmLayer l = s.build(f.view(), 1e-4);
    EXPECT_NEAR(l.water_volume, 0.5 * 2 * 1e-5, 1e-15);     // the field's water only
    EXPECT_NEAR(l.visual_volume, 0.5 * 2 * 9e-5, 1e-15);    // what min_thickness adds
    EXPECT_NEAR(enclosed_volume(l), l.water_volume + l.visual_volume, 0.05 * 1e-4);
}

TEST(FilmSurface, WrittenPlyHasThicknessVelocityAndVolumes) {
    TempDir dir;
    Field f(square(1.0), 4);
    f.at(0, 1, 1) = 1e-3;
    FilmSurfacer s;
    const FilmLayer l = s.build(f.view());
    write_film_ply(dir.path() / "film_0001.ply", "film", l);
    const auto ply = test::read_ply(dir.path() / "film_0001.ply");
    EXPECT_EQ(ply.find("vertex")->count, l.points.size() / 3);
    EXPECT_EQ(ply.find("face")->count, l.triangles.size() / 3);
    for (const char* p : {"x", "y", "z", "thickness", "vx", "vy", "vz"}) EXPECT_GE(ply.column("vertex", p), 0) << p;
    bool volumes = false;
    for (const auto& c : ply.comments) volumes |= c.find("water_volume") != std::string::npos;
    EXPECT_TRUE(volumes);
}

TEST(FilmSurface, DryFieldGivesAnEmptyLayer) {
    Field f(square(1.0), 4);
    FilmSurfacer s;
    const FilmLayer l = s.build(f.view());
    EXPECT_TRUE(l.points.empty());
    EXPECT_TRUE(l.triangles.empty());
}

TEST(FilmSurface, BadFieldsAreErrors) {
    Field f(square(1.0), 4);
    FilmSurfacer s;
    FilmView v = f.view();
    v.field.triangle_count = 3;
    EXPECT_THROW(s.build(v), OutputError);
    f.at(1, 0, 0) = -1e-3;
    EXPECT_THROW(s.build(f.view()), OutputError);
    f.at(1, 0, 0) = NAN;
    EXPECT_THROW(s.build(f.view()), OutputError);
    v = f.view();
    v.field.resolution = 0;
    EXPECT_THROW(s.build(v), OutputError);
}
