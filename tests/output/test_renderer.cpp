#include "preview/renderer.hpp"

#include "output/output_error.hpp"
#include "output/png_io.hpp"
#include "output_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace fountain;
using fountain::output::Image;

namespace {
constexpr int W = 320, H = 240;

// Looking along +y from (0, -5, 0), z up, fov 40.
PreviewSettings front_camera() {
    PreviewSettings p;
    p.width = W;
    p.height = H;
    p.has_camera = true;
    p.eye[1] = -5;
    p.fov = 40;
    return p;
}
// Pixel (column, row from top) of a point on the plane y = y0.
Eigen::Vector2d pixel_of(double x, double y0, double z) {
    const double t = std::tan(20.0 * M_PI / 180.0), d = y0 + 5;
    const double ndc_x = x / d / (t * double(W) / H), ndc_y = z / d / t;
    return {(ndc_x + 1) / 2 * W, (1 - ndc_y) / 2 * H};
}
bool is_background(const Image& img, int x, int y) {
    const uint8_t* p = img.at(x, y);
    return p[0] == preview::kBackground[0] && p[1] == preview::kBackground[1] && p[2] == preview::kBackground[2];
}
double luminance(const Image& img, const Eigen::Vector2d& at) {
    double sum = 0;
    for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
            const uint8_t* p = img.at(int(at.x()) + dx, int(at.y()) + dy);
            sum += 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
        }
    return sum / 25;
}
// A pool of n x n nodes from `origin` (both axes) at `spacing`.
output::FieldView pool_view(uint32_t n, double origin, double spacing, const std::vector<double>& h,
                            const std::vector<double>& ground, const std::vector<uint8_t>& mask) {
    output::FieldView pool;
    pool.module = "pool";
    pool.grid.struct_size = sizeof pool.grid;
    pool.grid.nx = pool.grid.ny = n;
    pool.grid.origin[0] = pool.grid.origin[1] = origin;
    pool.grid.dx = pool.grid.dy = spacing;
    pool.grid.height = h.data();
    pool.grid.ground = ground.data();
    pool.grid.mask = mask.data();
    return pool;
}
}  // namespace

TEST(Renderer, BoxCoversItsProjectionAndNothingElse) {
    preview::Renderer r(W, H);
    const auto box = test::box_mesh({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5});
    output::Snapshot s;
    s.meshes.push_back(&box);
    const Image img = r.render(s, front_camera());
    ASSERT_EQ(img.width, W);
    ASSERT_EQ(img.height, H);
    // The silhouette is the front face y = -0.5: a square centred in the image.
    const Eigen::Vector2d corner = pixel_of(0.5, -0.5, 0.5);
    const double half = corner.x() - W / 2.0;
    ASSERT_NEAR(half, 36.6, 0.2);
    int inside = 0, outside = 0, wrong = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double dx = std::abs(x + 0.5 - W / 2.0), dy = std::abs(y + 0.5 - H / 2.0);
            if (dx < half - 1.5 && dy < half - 1.5) ++inside, wrong += is_background(img, x, y);
            if (dx > half + 1.5 || dy > half + 1.5) ++outside, wrong += !is_background(img, x, y);
        }
    EXPECT_GT(inside, 4000);
    EXPECT_GT(outside, 60000);
    EXPECT_EQ(wrong, 0);
}

TEST(Renderer, ImageIsTopRowFirst) {
    preview::Renderer r(W, H);
    const auto box = test::box_mesh({-0.5, -0.5, 0.5}, {0.5, 0.5, 1.5});  // above the view axis
    output::Snapshot s;
    s.meshes.push_back(&box);
    const Image img = r.render(s, front_camera());
    const Eigen::Vector2d top = pixel_of(0, -0.5, 1.0);
    EXPECT_LT(top.y(), H / 2.0);
    EXPECT_FALSE(is_background(img, int(top.x()), int(top.y())));
    EXPECT_TRUE(is_background(img, int(top.x()), H - 1 - int(top.y())));
}

TEST(Renderer, WetTexelsAreDarkerThanDryOnes) {
    preview::Renderer r(W, H);
    // A quad in the plane y = 0 facing the camera: triangle 0 lower left,
    // triangle 1 upper right.
    geometry::Mesh quad;
    quad.name = "wall";
    quad.vertices = {-1, 0, -1, 1, 0, -1, -1, 0, 1, 1, 0, 1};
    quad.triangles = {0, 1, 2, 1, 3, 2};
    const uint32_t res = 8;
    std::vector<float> texels(2 * res * res, 0.f);
    // Triangle 0: wet where u < 0.5 (texel column a < 4); triangle 1: dry.
    for (uint32_t b = 0; b < res; ++b)
        for (uint32_t a = 0; a < res / 2; ++a) texels[b * res + a] = 1.f;
    output::Snapshot s;
    s.meshes.push_back(&quad);
    output::WetmapView w;
    w.module = "film";
    w.mesh = &quad;
    w.map.struct_size = sizeof w.map;
    w.map.triangle_count = 2;
    w.map.resolution = res;
    w.map.texels = texels.data();
    s.wetmaps.push_back(w);
    const Image img = r.render(s, front_camera());
    // Triangle 0 is p0 + u (p1 - p0) + v (p2 - p0) = (-1 + 2u, 0, -1 + 2v).
    const double wet = luminance(img, pixel_of(-1 + 2 * 0.15, 0, -1 + 2 * 0.2));  // u = 0.15
    const double dry_same_tri = luminance(img, pixel_of(-1 + 2 * 0.7, 0, -1 + 2 * 0.1));  // u = 0.7
    const double dry_other = luminance(img, pixel_of(0.5, 0, 0.5));
    EXPECT_GT(dry_other, 60.0);
    EXPECT_NEAR(dry_same_tri, dry_other, 2.0);
    // Fully wet multiplies the stone by 1 - 0.55: at least 40 % darker.
    EXPECT_LT(wet, 0.6 * dry_other) << "wet " << wet << " dry " << dry_other;
    EXPECT_GT(wet, 0.3 * dry_other);

    // The same frame again (mesh from the cache) is identical.
    EXPECT_EQ(r.render(s, front_camera()).pixels, img.pixels);
}

TEST(Renderer, ParticlesAndPoolAreDrawn) {
    preview::Renderer r(W, H);
    std::vector<double> pos = {0, 0, 0}, vel = {0, 0, 0}, mass = {0.5};  // a 49 mm drop: about 6 px across
    std::vector<uint64_t> id = {0};
    output::ParticleSet spray;
    spray.module = "spray";
    spray.type = "spray";
    spray.count = 1;
    spray.position = pos.data();
    spray.velocity = vel.data();
    spray.mass = mass.data();
    spray.id = id.data();
    output::Snapshot s;
    s.particles.push_back(spray);
    Image img = r.render(s, front_camera());
    const Eigen::Vector2d c = pixel_of(0, 0, 0);
    EXPECT_FALSE(is_background(img, int(c.x()), int(c.y())));
    EXPECT_TRUE(is_background(img, int(c.x()) + 20, int(c.y())));

    // A pool below the view axis, seen from above at an angle.
    std::vector<double> h(21 * 21, -0.5), g(21 * 21, -1.0);
    std::vector<uint8_t> mask(21 * 21, 1);
    output::Snapshot ps;
    ps.fields.push_back(pool_view(21, -1, 0.1, h, g, mask));
    PreviewSettings above = front_camera();
    above.eye[2] = 3;
    img = r.render(ps, above);
    EXPECT_FALSE(is_background(img, W / 2, H / 2 + 10));
    const uint8_t* water = img.at(W / 2, H / 2 + 10);
    EXPECT_GT(water[2], water[0]);  // blue
}

TEST(Renderer, InvalidCameraIsAnError) {
    preview::Renderer r(64, 48);
    PreviewSettings p = front_camera();
    p.target[1] = -5;  // eye == target
    EXPECT_THROW(r.render({}, p), output::OutputError);
}

TEST(Renderer, RenderToPngWritesTheFrame) {
    test::TempDir dir;
    const auto box = test::box_mesh({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5});
    output::Snapshot s;
    s.meshes.push_back(&box);
    PreviewSettings p;  // default camera frames the box
    p.width = 96;
    p.height = 64;
    preview::render_to_png(s, p, dir.path() / "frame.png");
    const Image img = output::read_png(dir.path() / "frame.png");
    EXPECT_EQ(img.width, 96);
    EXPECT_FALSE(is_background(img, 48, 32));
    EXPECT_TRUE(is_background(img, 0, 0));
}

TEST(Renderer, WaterSurfacesReplaceTheirModulesPoints) {
    preview::Renderer r(W, H);
    // A film particle at the centre, drawn as a point without a surface.
    test::ParticleArrays film;
    const double zero[3] = {0, 0, 0};
    film.add(zero, zero, 0.5);
    output::Snapshot s;
    s.particles.push_back(film.set("film", "surface"));
    // The film's layer: a square facing the camera at the right.
    const std::vector<float> points = {0.6f, 0, -0.4f, 1.4f, 0, -0.4f, 1.4f, 0, 0.4f, 0.6f, 0, 0.4f};
    const std::vector<uint32_t> triangles = {0, 1, 2, 0, 2, 3};
    const Eigen::Vector2d point = pixel_of(0, 0, 0), layer = pixel_of(1, 0, 0);
    Image img = r.render(s, front_camera());
    EXPECT_FALSE(is_background(img, int(point.x()), int(point.y())));
    EXPECT_TRUE(is_background(img, int(layer.x()), int(layer.y())));
    img = r.render(s, front_camera(), {{{"film"}, &points, &triangles}});
    EXPECT_TRUE(is_background(img, int(point.x()), int(point.y())));  // the point gave way to the layer
    ASSERT_FALSE(is_background(img, int(layer.x()), int(layer.y())));
    const uint8_t* water = img.at(int(layer.x()), int(layer.y()));
    EXPECT_GT(water[2], water[0]);  // shaded as water
}

// Points are coloured by capability, not by type name: a module of any type
// answering fountain.drops/1 looks like the built-in spray.
TEST(Renderer, PointsAreColouredByCapability) {
    preview::Renderer r(W, H);
    test::ParticleArrays drop;
    const double zero[3] = {0, 0, 0};
    drop.add(zero, zero, 0.5);
    auto render = [&](const std::string& module, const std::string& type, std::vector<std::string> capabilities) {
        output::Snapshot s;
        s.particles.push_back(drop.set(module, type, std::move(capabilities)));
        return r.render(s, front_camera()).pixels;
    };
    const auto spray = render("spray", "spray", {FTN_CAP_DROPS});
    EXPECT_EQ(render("mist", "drip", {FTN_CAP_DROPS}), spray);
    const auto plain = render("spray", "spray", {});
    const auto film = render("film", "surface", {FTN_CAP_FILM});
    EXPECT_NE(plain, spray);
    EXPECT_NE(film, spray);
    EXPECT_NE(film, plain);
    EXPECT_EQ(render("sheet", "other", {FTN_CAP_FILM}), film);
}

// A water sphere covers exactly its projection (the pixels whose rays meet
// it), shaded as water, whatever its size in pixels.
TEST(Renderer, WaterSpheresCoverTheirProjection) {
    preview::Renderer r(W, H);
    output::Snapshot s;
    for (const double radius : {0.5, 0.02}) {
        const std::vector<float> spheres = {0, 0, 0, float(radius)};
        const Image img = r.render(s, front_camera(), {{{"spray"}, nullptr, nullptr, &spheres}});
        // The outline seen from 5 m: sin(angle) = radius / 5, in pixels through the focal length.
        const double focal = 0.5 * H / std::tan(20.0 * M_PI / 180.0);
        const double half = focal * std::tan(std::asin(radius / 5));
        int inside = 0, wrong = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const double d = std::hypot(x + 0.5 - W / 2.0, y + 0.5 - H / 2.0);
                if (d < half - 0.5) ++inside, wrong += is_background(img, x, y);
                if (d > half + 0.5) wrong += !is_background(img, x, y);
            }
        EXPECT_GE(inside, radius > 0.1 ? 1000 : 4) << radius;
        EXPECT_EQ(wrong, 0) << radius;
        const uint8_t* water = img.at(W / 2, H / 2);
        EXPECT_GT(water[2], water[0]) << radius;
    }
}

// The spheres are drawn at the depth of their surface, pixel by pixel: a
// sphere half inside a box shows only its half in front of the box's face,
// and a sphere inside another, listed before or after it, changes nothing
// (the union's front surface is blended once).
TEST(Renderer, WaterSpheresCutTheSceneAtTheirSurface) {
    preview::Renderer r(W, H);
    const auto box = test::box_mesh({-1, -0.5, -1}, {1, 0.5, 1});  // front face y = -0.5
    output::Snapshot s;
    s.meshes.push_back(&box);
    const Image stone = r.render(s, front_camera());
    // Centred on the face: the sphere pokes out 0.2 m in front of it.
    const std::vector<float> spheres = {0, -0.5f, 0, 0.2f, 0, -0.5f, 0, 0.1f};
    const Image img = r.render(s, front_camera(), {{{"spray"}, nullptr, nullptr, &spheres}});
    const Eigen::Vector2d centre = pixel_of(0, -0.5, 0), off = pixel_of(0.5, -0.5, 0);
    const uint8_t* water = img.at(int(centre.x()), int(centre.y()));
    EXPECT_GT(water[2], water[0]);
    EXPECT_EQ(std::vector<uint8_t>(img.at(int(off.x()), int(off.y())), img.at(int(off.x()), int(off.y())) + 3),
              std::vector<uint8_t>(stone.at(int(off.x()), int(off.y())), stone.at(int(off.x()), int(off.y())) + 3));
    const std::vector<float> outer = {0, -0.5f, 0, 0.2f}, inner_first = {0, -0.5f, 0, 0.1f, 0, -0.5f, 0, 0.2f};
    EXPECT_EQ(r.render(s, front_camera(), {{{"spray"}, nullptr, nullptr, &outer}}).pixels, img.pixels);
    EXPECT_EQ(r.render(s, front_camera(), {{{"spray"}, nullptr, nullptr, &inner_first}}).pixels, img.pixels);
}

// The pool is drawn per pixel on its mesh's cells: seen from straight
// above, a dry square of the mask is a hole with its edges on the cell
// lines, and a tilted surface shades as its normals say (brighter where it
// faces the light).
TEST(Renderer, PoolCoversItsMeshCellsExactly) {
    preview::Renderer r(W, H);
    const uint32_t n = 41;  // 40 x 40 cells of 5 cm over [-1, 1]^2
    std::vector<double> h(n * n, 0.0), g(n * n, -1.0);
    std::vector<uint8_t> mask(n * n, 1);
    for (uint32_t j = 10; j <= 20; ++j)  // nodes 10-20 dry: cells 9-20 leave the mesh, x and y in [-0.55, 0.05]
        for (uint32_t i = 10; i <= 20; ++i) mask[j * n + i] = 0;
    output::Snapshot s;
    s.fields.push_back(pool_view(n, -1, 0.05, h, g, mask));
    PreviewSettings top = front_camera();
    top.eye[1] = 0, top.eye[2] = 5, top.up[2] = 0, top.up[1] = 1;
    const Image img = r.render(s, top);
    // Pixel of (x, y) on z = 0 seen from (0, 0, 5) looking down, y up in the image.
    auto px = [](double x, double y) {
        const double t = std::tan(20.0 * M_PI / 180.0);
        return Eigen::Vector2d((x / 5 / (t * double(W) / H) + 1) / 2 * W, (1 - y / 5 / t) / 2 * H);
    };
    int hole = 0, water = 0, wrong = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const Eigen::Vector2d lo = px(-0.55, 0.05), hi = px(0.05, -0.55);  // the hole's corners in pixels
            const Eigen::Vector2d wlo = px(-1, 1), whi = px(1, -1);
            const double cx = x + 0.5, cy = y + 0.5;
            const bool in_hole = cx > lo.x() + 0.5 && cx < hi.x() - 0.5 && cy > lo.y() + 0.5 && cy < hi.y() - 0.5;
            const bool near_hole = cx > lo.x() - 0.5 && cx < hi.x() + 0.5 && cy > lo.y() - 0.5 && cy < hi.y() + 0.5;
            const bool in_pool = cx > wlo.x() + 0.5 && cx < whi.x() - 0.5 && cy > wlo.y() + 0.5 && cy < whi.y() - 0.5;
            if (in_hole) ++hole, wrong += !is_background(img, x, y);
            else if (in_pool && !near_hole) ++water, wrong += is_background(img, x, y);
        }
    EXPECT_GT(hole, 1000);
    EXPECT_GT(water, 10000);
    EXPECT_EQ(wrong, 0);
    // Tilted towards the light (from behind the viewer, to the right, +x here) it shades brighter.
    const Image flat = r.render(s, top);
    for (uint32_t j = 0; j < n; ++j)
        for (uint32_t i = 0; i < n; ++i) h[j * n + i] = -0.1 * (double(i) * 0.05 - 1);  // rises towards -x
    const Image tilted = r.render(s, top);
    const Eigen::Vector2d at = px(0.5, 0.5);
    EXPECT_GT(luminance(tilted, at), luminance(flat, at) + 1);
}
