#include "preview/renderer.hpp"

#include "output/output_error.hpp"
#include "output/png_io.hpp"
#include "output/pool_surface.hpp"
#include "output/wetmap_atlas.hpp"
#include "preview/camera.hpp"
#include "preview/gl_api.hpp"
#include "preview/offscreen_context.hpp"
#include "preview/shaders.hpp"
#include "preview/sphere_cull.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numbers>
#include <string>
#include <vector>

namespace fountain::preview {

using output::OutputError;
using namespace shaders;

namespace {

// The radius of a water sphere of the set's mean mass (points are drawn that size).
double particle_radius(const output::ParticleSet& s) {
    if (s.count == 0 || !s.mass || !(s.density > 0)) return 0.0;
    double sum = 0;
    for (size_t i = 0; i < s.count; ++i) sum += std::isfinite(s.mass[i]) && s.mass[i] > 0 ? s.mass[i] : 0.0;
    return std::cbrt(3.0 * (sum / double(s.count)) / (4.0 * std::numbers::pi * s.density));
}

}  // namespace

struct Renderer::Impl {
    OffscreenContext context;
    GlApi gl;
    GLuint mesh_prog = 0, point_prog = 0, water_prog = 0, sphere_prog = 0, sphere_depth_prog = 0, pool_prog = 0;
    // One vertex array per kind of draw, so attribute state never leaks between them.
    GLuint mesh_vao = 0, point_vao = 0, water_vao = 0, sphere_vao = 0, pool_vao = 0;
    GLuint point_vbo = 0, water_vbo = 0, water_ibo = 0, sphere_vbo = 0, sphere_ibo = 0, pool_vbo = 0, pool_ibo = 0,
           wet_tex = 0;
    std::vector<uint32_t> depth;  // the spheres' depth pass, read back
    GLuint pool_normal_tex = 0, pool_cell_tex = 0;
    GLint max_texture = 0;

    struct CachedMesh {
        const double* vertices;
        const uint32_t* triangles;
        size_t nv, nt;
        GLuint vbo;
    };
    std::map<const geometry::Mesh*, CachedMesh> meshes;

    Impl(int w, int h) : context(w, h) {
        gl.load();
        mesh_prog = build_program(gl, kMeshVS, {kMeshFS}, "mesh");
        point_prog = build_program(gl, kPointVS, {kPointFS}, "points");
        water_prog = build_program(gl, kWaterVS, {kVersion, kWaterShade, kWaterFS}, "water");
        sphere_prog = build_program(gl, kSphereVS, {kVersion, kWaterShade, kSphereFS}, "water spheres");
        // The spheres' depth pass: the same depth, without the shading.
        sphere_depth_prog =
            build_program(gl, kSphereVS, {kVersion, "#define DEPTH_ONLY\n", kWaterShade, kSphereFS}, "sphere depth");
        pool_prog = build_program(gl, kPoolVS, {kVersion, kWaterShade, kPoolFS}, "pool");
        gl.GenVertexArrays(1, &mesh_vao);
        gl.GenVertexArrays(1, &point_vao);
        gl.GenVertexArrays(1, &water_vao);
        gl.GenVertexArrays(1, &sphere_vao);
        gl.GenVertexArrays(1, &pool_vao);
        gl.GenBuffers(1, &point_vbo);
        gl.GenBuffers(1, &water_vbo);
        gl.GenBuffers(1, &water_ibo);
        gl.GenBuffers(1, &sphere_vbo);
        gl.GenBuffers(1, &sphere_ibo);
        gl.GenBuffers(1, &pool_vbo);
        gl.GenBuffers(1, &pool_ibo);
        gl.GenTextures(1, &pool_normal_tex);
        gl.GenTextures(1, &pool_cell_tex);
        gl.GenTextures(1, &wet_tex);
        gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture);
        check("initialisation");
    }
    ~Impl() {
        try {
            context.make_current();
        } catch (...) {
            return;  // the context goes with its buffers
        }
        for (auto& [_, m] : meshes) gl.DeleteBuffers(1, &m.vbo);
        gl.DeleteBuffers(1, &point_vbo);
        gl.DeleteBuffers(1, &water_vbo);
        gl.DeleteBuffers(1, &water_ibo);
        gl.DeleteBuffers(1, &sphere_vbo);
        gl.DeleteBuffers(1, &sphere_ibo);
        gl.DeleteBuffers(1, &pool_vbo);
        gl.DeleteBuffers(1, &pool_ibo);
        gl.DeleteTextures(1, &pool_normal_tex);
        gl.DeleteTextures(1, &pool_cell_tex);
        gl.DeleteTextures(1, &wet_tex);
        gl.DeleteVertexArrays(1, &mesh_vao);
        gl.DeleteVertexArrays(1, &point_vao);
        gl.DeleteVertexArrays(1, &water_vao);
        gl.DeleteVertexArrays(1, &sphere_vao);
        gl.DeleteVertexArrays(1, &pool_vao);
        gl.DeleteProgram(mesh_prog);
        gl.DeleteProgram(point_prog);
        gl.DeleteProgram(water_prog);
        gl.DeleteProgram(sphere_prog);
        gl.DeleteProgram(sphere_depth_prog);
        gl.DeleteProgram(pool_prog);
    }

    void check(const char* what) {
        const GLenum e = gl.GetError();
        if (e != GL_NO_ERROR) {
            char hex[16];
            std::snprintf(hex, sizeof hex, "0x%04x", unsigned(e));
            throw OutputError(std::string("preview: OpenGL error ") + hex + " during " + what);
        }
    }

    // Per triangle corner: position, the triangle's normal, atlas UV.
    GLuint mesh_buffer(const geometry::Mesh* m) {
        auto it = meshes.find(m);
        if (it != meshes.end() && it->second.vertices == m->vertices.data() &&
            it->second.triangles == m->triangles.data() && it->second.nv == m->vertices.size() &&
            it->second.nt == m->triangles.size())
            return it->second.vbo;
        const uint32_t nt = m->triangle_count(), nv = m->vertex_count();
        const output::AtlasLayout layout = output::atlas_layout(nt, 1);
        const std::vector<float> uv = output::atlas_uvs(layout, nt);
        std::vector<float> data(size_t(nt) * 3 * 8);
        for (uint32_t t = 0; t < nt; ++t) {
            Eigen::Vector3d p[3];
            for (int k = 0; k < 3; ++k) {
                const uint32_t v = m->triangles[3 * t + k];
                if (v >= nv)
                    throw OutputError("preview: mesh '" + m->name + "' triangle " + std::to_string(t) +
                                      " refers to a missing vertex");
                p[k] = Eigen::Vector3d(m->vertices[3 * v], m->vertices[3 * v + 1], m->vertices[3 * v + 2]);
            }
            Eigen::Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]);
            n = n.norm() > 0 ? n.normalized() : Eigen::Vector3d(0, 0, 1);
            for (int k = 0; k < 3; ++k) {
                float* d = &data[(size_t(t) * 3 + k) * 8];
                for (int c = 0; c < 3; ++c) d[c] = float(p[k][c]), d[3 + c] = float(n[c]);
                d[6] = uv[size_t(t) * 6 + 2 * k];
                d[7] = uv[size_t(t) * 6 + 2 * k + 1];
            }
        }
        GLuint vbo = it != meshes.end() ? it->second.vbo : 0;
        if (!vbo) gl.GenBuffers(1, &vbo);
        gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
        gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
        meshes[m] = {m->vertices.data(), m->triangles.data(), m->vertices.size(), m->triangles.size(), vbo};
        return vbo;
    }

    // Uploads a 2D texture to the unit, clamped at its edges.
    void texture(GLuint unit, GLuint tex, GLint format, int w, int h, GLenum channels, GLenum type, const void* data,
                 GLint filter) {
        gl.ActiveTexture(GL_TEXTURE0 + unit);
        gl.BindTexture(GL_TEXTURE_2D, tex);
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        gl.TexImage2D(GL_TEXTURE_2D, 0, format, w, h, 0, channels, type, data);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }

    void upload_wetmap(const output::WetmapView& w) {
        const output::Image atlas = output::wetmap_atlas(w);
        if (atlas.width > max_texture || atlas.height > max_texture)
            throw OutputError("preview: wet map atlas of module '" + w.module + "' (" + std::to_string(atlas.width) +
                              " x " + std::to_string(atlas.height) + ") exceeds the OpenGL texture limit " +
                              std::to_string(max_texture));
        texture(0, wet_tex, GL_R8, atlas.width, atlas.height, GL_RED, GL_UNSIGNED_BYTE, atlas.pixels.data(), GL_NEAREST);
    }

    void attrib(GLuint index, int size, int stride_floats, int offset_floats) {
        gl.EnableVertexAttribArray(index);
        gl.VertexAttribPointer(index, size, GL_FLOAT, GL_FALSE, stride_floats * GLsizei(sizeof(float)),
                               reinterpret_cast<const void*>(size_t(offset_floats) * sizeof(float)));
    }

    void draw_mesh(const geometry::Mesh* m, const output::WetmapView* wet, const float* mvp,
                   const Eigen::Vector3f& light) {
        if (!m || m->triangle_count() == 0) return;
        if (wet) upload_wetmap(*wet);
        gl.UseProgram(mesh_prog);
        gl.UniformMatrix4fv(gl.GetUniformLocation(mesh_prog, "u_mvp"), 1, GL_FALSE, mvp);
        gl.Uniform3f(gl.GetUniformLocation(mesh_prog, "u_light"), light.x(), light.y(), light.z());
        gl.Uniform1i(gl.GetUniformLocation(mesh_prog, "u_has_wet"), wet ? 1 : 0);
        gl.Uniform1f(gl.GetUniformLocation(mesh_prog, "u_darkening"), kWetDarkening);
        gl.Uniform1i(gl.GetUniformLocation(mesh_prog, "u_wet"), 0);
        const GLuint vbo = mesh_buffer(m);
        gl.BindVertexArray(mesh_vao);
        gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
        attrib(0, 3, 8, 0);
        attrib(1, 3, 8, 3);
        attrib(2, 2, 8, 6);
        gl.DrawArrays(GL_TRIANGLES, 0, GLsizei(m->triangle_count() * 3));
    }

    void draw_points(const output::ParticleSet& s, const float* mvp, double focal) {
        if (s.count == 0 || !s.position) return;
        std::vector<float> pos(s.count * 3);
        for (size_t i = 0; i < pos.size(); ++i) pos[i] = float(s.position[i]);
        // Drops white-blue, a film's particles deeper blue: by capability.
        const Eigen::Vector3f color = s.has(FTN_CAP_DROPS)  ? Eigen::Vector3f(0.85f, 0.92f, 1.0f)
                                      : s.has(FTN_CAP_FILM) ? Eigen::Vector3f(0.25f, 0.5f, 0.95f)
                                                            : Eigen::Vector3f(0.55f, 0.8f, 1.0f);
        gl.UseProgram(point_prog);
        gl.UniformMatrix4fv(gl.GetUniformLocation(point_prog, "u_mvp"), 1, GL_FALSE, mvp);
        gl.Uniform1f(gl.GetUniformLocation(point_prog, "u_size"), float(2.0 * particle_radius(s) * focal));
        gl.Uniform3f(gl.GetUniformLocation(point_prog, "u_color"), color.x(), color.y(), color.z());
        gl.BindVertexArray(point_vao);
        gl.BindBuffer(GL_ARRAY_BUFFER, point_vbo);
        gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(pos.size() * sizeof(float)), pos.data(), GL_STREAM_DRAW);
        attrib(0, 3, 3, 0);
        gl.DrawArrays(GL_POINTS, 0, GLsizei(s.count));
    }

    void draw_water(const output::FieldView& f, const float* mvp, const Eigen::Vector3f& light,
                    const Eigen::Vector3d& eye) {
        const ftn_heightfield& g = f.grid;
        if (g.nx < 2 || g.ny < 2 || g.nx > uint32_t(max_texture) || g.ny > uint32_t(max_texture)) {
            const output::PoolSurface pool = output::build_pool_surface(g, f.module);
            draw_water(pool.points, pool.normals, pool.triangles, mvp, light, eye);
            return;
        }
        const output::PoolGrid grid = output::build_pool_grid(g, f.module);
        // Quads of kBlock x kBlock cells, drawn where any of their cells is
        // the mesh's; a corner's height is the mean of the water's nodes in
        // the blocks around it (the surface within a pixel or so: the
        // heights vary by millimetres across a block).
        constexpr uint32_t kBlock = 8;
        const uint32_t nx = g.nx, ny = g.ny, bx = (nx - 2) / kBlock + 1, by = (ny - 2) / kBlock + 1;
        std::vector<double> sum(size_t(bx) * by, 0.0);
        std::vector<uint32_t> count(sum.size(), 0);
        std::vector<uint8_t> drawn(sum.size(), 0);
        for (uint32_t j = 0; j < ny; ++j)
            for (uint32_t i = 0; i < nx; ++i) {
                if (g.mask && !g.mask[size_t(j) * nx + i]) continue;
                const uint32_t b = std::min(j / kBlock, by - 1) * bx + std::min(i / kBlock, bx - 1);
                sum[b] += g.height[size_t(j) * nx + i];
                ++count[b];
            }
        for (uint32_t j = 0; j + 1 < ny; ++j)
            for (uint32_t i = 0; i + 1 < nx; ++i)
                if (grid.cells[size_t(j) * (nx - 1) + i]) drawn[size_t(j / kBlock) * bx + i / kBlock] = 1;
        std::vector<float> corners;
        for (uint32_t cj = 0; cj <= by; ++cj)
            for (uint32_t ci = 0; ci <= bx; ++ci) {
                double h = 0;
                uint32_t n = 0;
                for (uint32_t b_j = cj > 0 ? cj - 1 : 0; b_j <= std::min(cj, by - 1); ++b_j)
                    for (uint32_t b_i = ci > 0 ? ci - 1 : 0; b_i <= std::min(ci, bx - 1); ++b_i)
                        h += sum[b_j * bx + b_i], n += count[b_j * bx + b_i];
                const uint32_t i = std::min(ci * kBlock, nx - 1), j = std::min(cj * kBlock, ny - 1);
                corners.insert(corners.end(), {float(g.origin[0] + i * g.dx), float(g.origin[1] + j * g.dy),
                                               float(n > 0 ? h / n : g.level)});
            }
        std::vector<uint32_t> quads;
        for (uint32_t b_j = 0; b_j < by; ++b_j)
            for (uint32_t b_i = 0; b_i < bx; ++b_i)
                if (drawn[b_j * bx + b_i]) {
                    const uint32_t a = b_j * (bx + 1) + b_i, b = a + 1, c = a + bx + 2, d = a + bx + 1;
                    quads.insert(quads.end(), {a, b, c, a, c, d});
                }
        if (quads.empty()) return;
        std::vector<uint8_t> cells(grid.cells.size());
        for (size_t k = 0; k < cells.size(); ++k) cells[k] = grid.cells[k] ? 255 : 0;
        texture(1, pool_normal_tex, GL_RGB32F, int(nx), int(ny), GL_RGB, GL_FLOAT, grid.normals.data(), GL_LINEAR);
        texture(2, pool_cell_tex, GL_R8, int(nx - 1), int(ny - 1), GL_RED, GL_UNSIGNED_BYTE, cells.data(), GL_NEAREST);
        gl.ActiveTexture(GL_TEXTURE0);
        gl.UseProgram(pool_prog);
        auto at = [&](const char* name) { return gl.GetUniformLocation(pool_prog, name); };
        gl.UniformMatrix4fv(at("u_mvp"), 1, GL_FALSE, mvp);
        gl.Uniform3f(at("u_light"), light.x(), light.y(), light.z());
        gl.Uniform3f(at("u_eye"), float(eye.x()), float(eye.y()), float(eye.z()));
        gl.Uniform2f(at("u_origin"), float(g.origin[0]), float(g.origin[1]));
        gl.Uniform2f(at("u_spacing"), float(g.dx), float(g.dy));
        gl.Uniform2i(at("u_nodes"), GLint(nx), GLint(ny));
        gl.Uniform1i(at("u_normals"), 1);
        gl.Uniform1i(at("u_cells"), 2);
        gl.BindVertexArray(pool_vao);
        gl.BindBuffer(GL_ARRAY_BUFFER, pool_vbo);
        gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(corners.size() * sizeof(float)), corners.data(), GL_STREAM_DRAW);
        attrib(0, 3, 3, 0);
        gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, pool_ibo);
        gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(quads.size() * sizeof(uint32_t)), quads.data(), GL_STREAM_DRAW);
        gl.Enable(GL_BLEND);
        gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        gl.DrawElements(GL_TRIANGLES, GLsizei(quads.size()), GL_UNSIGNED_INT, nullptr);
        gl.Disable(GL_BLEND);
    }

    void draw_spheres(const std::vector<float>& spheres, const float* mvp, const Eigen::Vector3f& light,
                      const Camera& cam) {
        if (spheres.size() < 4) return;
        const Eigen::Vector3d fwd = (cam.target - cam.eye).normalized(), right = fwd.cross(cam.up).normalized();
        const double tan_half = std::tan(cam.fov_deg * std::numbers::pi / 360.0);
        const Eigen::Vector3f f = fwd.cast<float>(),
                              r = (right * tan_half * double(cam.width) / double(cam.height)).cast<float>(),
                              u = (right.cross(fwd) * tan_half).cast<float>();
        const auto use = [&](GLuint prog) {
            gl.UseProgram(prog);
            auto at = [&](const char* name) { return gl.GetUniformLocation(prog, name); };
            gl.UniformMatrix4fv(at("u_mvp"), 1, GL_FALSE, mvp);
            gl.Uniform1f(at("u_focal"), float(cam.focal_pixels()));
            gl.Uniform3f(at("u_light"), light.x(), light.y(), light.z());
            gl.Uniform3f(at("u_eye"), float(cam.eye.x()), float(cam.eye.y()), float(cam.eye.z()));
            gl.Uniform3f(at("u_forward"), f.x(), f.y(), f.z());
            gl.Uniform3f(at("u_right"), r.x(), r.y(), r.z());
            gl.Uniform3f(at("u_up"), u.x(), u.y(), u.z());
            gl.Uniform2f(at("u_viewport"), float(cam.width), float(cam.height));
        };
        gl.BindVertexArray(sphere_vao);
        gl.BindBuffer(GL_ARRAY_BUFFER, sphere_vbo);
        gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(spheres.size() * sizeof(float)), spheres.data(), GL_STREAM_DRAW);
        attrib(0, 4, 4, 0);
        // Depth first, then colour where a sphere is the nearest: each pixel
        // blends the union's front surface once, whatever the spheres' order
        // (as the union's mesh has no surfaces inside it).
        const GLsizei n = GLsizei(spheres.size() / 4);
        use(sphere_depth_prog);
        gl.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        gl.DrawArrays(GL_POINTS, 0, n);
        gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        // The colour pass leaves out the spheres hidden everywhere after the
        // depth pass (sphere_cull.hpp), in their order: the same pixels.
        const std::vector<uint32_t> shown = SphereCull(spheres, cam).shown(gl, depth);
        use(sphere_prog);
        gl.DepthMask(GL_FALSE);
        gl.DepthFunc(GL_EQUAL);
        gl.Enable(GL_BLEND);
        gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        if (!shown.empty()) {
            gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, sphere_ibo);
            gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(shown.size() * sizeof(uint32_t)), shown.data(),
                          GL_STREAM_DRAW);
            gl.DrawElements(GL_POINTS, GLsizei(shown.size()), GL_UNSIGNED_INT, nullptr);
        }
        gl.Disable(GL_BLEND);
        gl.DepthFunc(GL_LESS);
        gl.DepthMask(GL_TRUE);
    }

    // A closed water mesh without normals: area-weighted vertex normals.
    void draw_water(const WaterSurface& w, const float* mvp, const Eigen::Vector3f& light, const Eigen::Vector3d& eye) {
        if (!w.points || !w.triangles) return;
        const std::vector<float>& p = *w.points;
        std::vector<float> normals(p.size(), 0.f);
        for (size_t t = 0; t + 2 < w.triangles->size(); t += 3) {
            const uint32_t* c = &(*w.triangles)[t];
            if (std::max({c[0], c[1], c[2]}) >= p.size() / 3)
                throw OutputError("preview: water surface refers to a missing vertex");
            const Eigen::Vector3f a(&p[3 * c[0]]), b(&p[3 * c[1]]), d(&p[3 * c[2]]);
            const Eigen::Vector3f n = (b - a).cross(d - a);
            for (int k = 0; k < 3; ++k) Eigen::Map<Eigen::Vector3f>(&normals[3 * c[k]]) += n;
        }
        for (size_t v = 0; v < normals.size(); v += 3) {
            Eigen::Map<Eigen::Vector3f> n(&normals[v]);
            if (n.norm() > 0) n.normalize();
        }
        draw_water(p, normals, *w.triangles, mvp, light, eye);
    }

    void draw_water(const std::vector<float>& points, const std::vector<float>& normals,
                    const std::vector<uint32_t>& triangles, const float* mvp, const Eigen::Vector3f& light,
                    const Eigen::Vector3d& eye) {
        if (triangles.empty()) return;
        std::vector<float> data(points.size() * 2);
        for (size_t v = 0; v < points.size() / 3; ++v)
            for (int c = 0; c < 3; ++c) data[6 * v + c] = points[3 * v + c], data[6 * v + 3 + c] = normals[3 * v + c];
        gl.UseProgram(water_prog);
        gl.UniformMatrix4fv(gl.GetUniformLocation(water_prog, "u_mvp"), 1, GL_FALSE, mvp);
        gl.Uniform3f(gl.GetUniformLocation(water_prog, "u_light"), light.x(), light.y(), light.z());
        gl.Uniform3f(gl.GetUniformLocation(water_prog, "u_eye"), float(eye.x()), float(eye.y()), float(eye.z()));
        gl.BindVertexArray(water_vao);
        gl.BindBuffer(GL_ARRAY_BUFFER, water_vbo);
        gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(), GL_STREAM_DRAW);
        attrib(0, 3, 6, 0);
        attrib(1, 3, 6, 3);
        gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, water_ibo);
        gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(triangles.size() * sizeof(uint32_t)), triangles.data(),
                      GL_STREAM_DRAW);
        gl.Enable(GL_BLEND);
        gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        gl.DrawElements(GL_TRIANGLES, GLsizei(triangles.size()), GL_UNSIGNED_INT, nullptr);
        gl.Disable(GL_BLEND);
    }
};

Renderer::Renderer(int width, int height) {
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
        throw OutputError("preview: image size must be within [1, 16384] (got " + std::to_string(width) + " x " +
                          std::to_string(height) + ")");
    impl_ = std::make_unique<Impl>(width, height);
}
Renderer::~Renderer() = default;
int Renderer::width() const { return impl_->context.width(); }
int Renderer::height() const { return impl_->context.height(); }

output::Image Renderer::render(const output::Snapshot& s, const PreviewSettings& settings,
                               const std::vector<WaterSurface>& water) {
    PreviewSettings sized = settings;
    sized.width = width();
    sized.height = height();
    Camera cam = make_camera(sized, s);
    // The depth range also holds the water surfaces (not in the snapshot's bounds).
    const Eigen::Vector3d view_dir = (cam.target - cam.eye).normalized();
    auto hold = [&](const Eigen::Vector3d& p, double radius) {
        const double depth = (p - cam.eye).dot(view_dir);
        if (!std::isfinite(depth) || depth <= 0) return;
        cam.far = std::max(cam.far, 1.01 * (depth + radius) + 1e-3);
        cam.near = std::max(std::min(cam.near, 0.99 * (depth - radius)), cam.far * 1e-4);
    };
    for (const WaterSurface& w : water) {
        if (w.points)
            for (size_t i = 0; i + 2 < w.points->size(); i += 3)
                hold(Eigen::Vector3d((*w.points)[i], (*w.points)[i + 1], (*w.points)[i + 2]), 0.0);
        if (w.spheres)
            for (size_t i = 0; i + 3 < w.spheres->size(); i += 4)
                hold(Eigen::Vector3d((*w.spheres)[i], (*w.spheres)[i + 1], (*w.spheres)[i + 2]), (*w.spheres)[i + 3]);
    }
    Impl& r = *impl_;
    r.context.make_current();
    GlApi& gl = r.gl;

    const Eigen::Matrix4f mvp = (cam.projection() * cam.view()).cast<float>();  // column-major, as GL wants
    // Key light from behind the viewer's right shoulder and above.
    const Eigen::Vector3d fwd = (cam.target - cam.eye).normalized();
    const Eigen::Vector3d right = fwd.cross(cam.up).normalized();
    const Eigen::Vector3f light = (-fwd + 0.4 * right + 0.8 * cam.up).normalized().cast<float>();

    gl.Viewport(0, 0, width(), height());
    gl.ClearColor(kBackground[0] / 255.f, kBackground[1] / 255.f, kBackground[2] / 255.f, 1.f);
    gl.Enable(GL_DEPTH_TEST);
    gl.Enable(GL_PROGRAM_POINT_SIZE);
    gl.DepthMask(GL_TRUE);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

    // Meshes: every scene mesh, with its wet map if one covers it; meshes only
    // known through a wet map are drawn too.
    std::vector<const geometry::Mesh*> drawn;
    auto wet_for = [&](const geometry::Mesh* m) -> const output::WetmapView* {
        for (const auto& w : s.wetmaps)
            if (w.mesh == m) return &w;
        return nullptr;
    };
    for (const auto* m : s.meshes) {
        r.draw_mesh(m, wet_for(m), mvp.data(), light);
        drawn.push_back(m);
    }
    for (const auto& w : s.wetmaps)
        if (std::find(drawn.begin(), drawn.end(), w.mesh) == drawn.end()) {
            r.draw_mesh(w.mesh, &w, mvp.data(), light);
            drawn.push_back(w.mesh);
        }
    r.check("drawing meshes");
    auto shown_as_water = [&](const std::string& module) {
        for (const WaterSurface& w : water)
            if (std::find(w.modules.begin(), w.modules.end(), module) != w.modules.end()) return true;
        return false;
    };
    for (const auto& p : s.particles)
        if (!shown_as_water(p.module)) r.draw_points(p, mvp.data(), cam.focal_pixels());
    r.check("drawing particles");
    for (const auto& f : s.fields) r.draw_water(f, mvp.data(), light, cam.eye);
    r.check("drawing pools");
    for (const WaterSurface& w : water) {
        r.draw_water(w, mvp.data(), light, cam.eye);
        if (w.spheres) r.draw_spheres(*w.spheres, mvp.data(), light, cam);
    }
    r.check("drawing water surfaces");
    gl.Finish();
    return r.context.image();  // OSMesa's buffer is bottom-up; images are top-down
}

void render_to_png(const output::Snapshot& snapshot, const PreviewSettings& settings,
                   const std::filesystem::path& path) {
    validate_preview_settings(settings);
    Renderer renderer(settings.width, settings.height);
    output::write_png(path, renderer.render(snapshot, settings));
}

}  // namespace fountain::preview
