#include "output/wetmap_atlas.hpp"

#include "output/output_error.hpp"
#include "output/png_io.hpp"
#include "output_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

using namespace fountain::output;
using fountain::test::TempDir;

namespace {
// A strip of n triangles over the unit square grid, res texels, value per
// texel = a function of (t, a, b) so the layout can be checked.
struct Scene {
    fountain::geometry::Mesh mesh;
    std::vector<float> texels;
    WetmapView view;
    Scene(uint32_t n, uint32_t res) {
        for (uint32_t t = 0; t < n; ++t) {
            const double x = t;
            // (An element at a time: GCC 12 warns, falsely, that a list
            // insert into an empty vector overflows it, -Wstringop-overflow.)
            for (const double c : {x, 0.0, 0.0, x + 1, 0.0, 0.0, x, 1.0, 0.0}) mesh.vertices.push_back(c);
            for (const uint32_t v : {3 * t, 3 * t + 1, 3 * t + 2}) mesh.triangles.push_back(v);
        }
        texels.resize(size_t(n) * res * res);
        for (uint32_t t = 0; t < n; ++t)
            for (uint32_t b = 0; b < res; ++b)
                for (uint32_t a = 0; a < res; ++a) texels[(t * res + b) * res + a] = value(t, a, b);
        view.module = "film";
        view.mesh = &mesh;
        view.map.struct_size = sizeof view.map;
        view.map.triangle_count = n;
        view.map.resolution = res;
        view.map.texels = texels.data();
    }
    static float value(uint32_t t, uint32_t a, uint32_t b) { return float((t * 13 + a * 5 + b * 3) % 17) / 16.f; }
};
}  // namespace

TEST(WetmapAtlas, LayoutIsASquareishGrid) {
    const AtlasLayout l = atlas_layout(10, 8);
    EXPECT_EQ(l.cols, 4u);
    EXPECT_EQ(l.rows, 3u);
    EXPECT_EQ(l.width, 32);
    EXPECT_EQ(l.height, 24);
}

TEST(WetmapAtlas, TexelCentresMapThroughTheUvsToTheirValue) {
    const uint32_t n = 10, res = 8;
    Scene s(n, res);
    const Image img = wetmap_atlas(s.view);
    const AtlasLayout l = atlas_layout(n, res);
    ASSERT_EQ(img.width, l.width);
    ASSERT_EQ(img.channels, 1);
    const std::vector<float> uv = atlas_uvs(l, n);
    for (uint32_t t = 0; t < n; ++t)
        for (uint32_t b = 0; b < res; ++b)
            for (uint32_t a = 0; a + b + 1 <= res; ++a) {
                // Barycentrics of the texel centre, interpolated like a renderer does.
                const double u = (a + 0.5) / res, v = (b + 0.5) / res;
                const float* c = &uv[t * 6];
                const double U = (1 - u - v) * c[0] + u * c[2] + v * c[4];
                const double V = (1 - u - v) * c[1] + u * c[3] + v * c[5];
                const int x = int(std::floor(U * img.width));
                const int y = img.height - 1 - int(std::floor(V * img.height));  // v = 0 at the bottom
                EXPECT_EQ(*img.at(x, y), uint8_t(std::lround(Scene::value(t, a, b) * 255)))
                    << "triangle " << t << " texel " << a << "," << b;
            }
}

TEST(WetmapAtlas, TexelsOutsideTheTriangleCopyAnInsideNeighbour) {
    Scene s(1, 4);
    const Image img = wetmap_atlas(s.view);
    // Texel (3, 3) of the only tile (bottom right of the image, y from the
    // bottom = 3 -> row 0) is outside; it copies (1, 2) after stepping back.
    EXPECT_EQ(*img.at(3, 0), uint8_t(std::lround(Scene::value(0, 1, 2) * 255)));
}

TEST(WetmapAtlas, ObjHasWeldedVerticesAndPerCornerUvs) {
    TempDir dir;
    Scene s(3, 4);
    const AtlasLayout layout = atlas_layout(3, 4);
    write_mesh_obj(dir.path() / "film_uv.obj", s.mesh, &layout);
    std::ifstream in(dir.path() / "film_uv.obj");
    int v = 0, vt = 0, f = 0;
    std::string line, last_face;
    while (std::getline(in, line)) {
        if (line.rfind("v ", 0) == 0) ++v;
        if (line.rfind("vt ", 0) == 0) ++vt;
        if (line.rfind("f ", 0) == 0) ++f, last_face = line;
    }
    EXPECT_EQ(v, 9);
    EXPECT_EQ(vt, 9);
    EXPECT_EQ(f, 3);
    EXPECT_EQ(last_face, "f 7/7 8/8 9/9");
}

TEST(WetmapAtlas, MismatchAndNanAreErrors) {
    Scene s(2, 4);
    s.view.map.triangle_count = 3;
    EXPECT_THROW(wetmap_atlas(s.view), OutputError);
    Scene t(2, 4);
    t.texels[5] = NAN;
    EXPECT_THROW(wetmap_atlas(t.view), OutputError);
}

// Every texel's byte is round(clamp(w, 0, 1) * 255) as the plain loop
// computes it (c * 255 + 0.5, truncated), for values either side of each
// step, signed zeros and values out of range, in the 16-texel groups and
// in the tail; an infinity anywhere is an error naming its triangle.
TEST(WetmapAtlas, TexelBytesAreTheClampedRoundedValue) {
    Scene s(37, 1);  // one texel per triangle: texel t at tile t, 37 = 2 x 16 + 5
    const float values[] = {-0.f, 0.f, -1.f, 1.f, 2.f, 1e30f, -1e30f, 0.5f / 255.f, 1.5f / 255.f, 0.999f, 1e-30f};
    for (size_t i = 0; i < s.texels.size(); ++i) {
        const float step = float(i) / 255.f;
        s.texels[i] = i < std::size(values) ? values[i] : std::nextafter(step + 0.5f / 255.f, i % 2 ? 0.f : 1.f);
    }
    const Image img = wetmap_atlas(s.view);
    const AtlasLayout l = atlas_layout(37, 1);
    for (uint32_t t = 0; t < 37; ++t) {
        const float w = s.texels[t], c = w < 0.f ? 0.f : (w > 1.f ? 1.f : w);
        EXPECT_EQ(*img.at(int(t % l.cols), l.height - 1 - int(t / l.cols)), uint8_t(c * 255.f + 0.5f)) << t;
    }
    for (size_t at : {size_t(3), size_t(20), size_t(35)}) {
        Scene bad(37, 1);
        bad.texels[at] = INFINITY;
        try {
            wetmap_atlas(bad.view);
            ADD_FAILURE() << "no error for an infinity at " << at;
        } catch (const OutputError& e) {
            EXPECT_NE(std::string(e.what()).find("triangle " + std::to_string(at)), std::string::npos) << e.what();
        }
    }
}
