// Built-in shapes: each is a triangle soup of exactly repeated corner
// positions, welded by build_mesh.
#include "geometry/primitives.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <functional>

namespace fountain::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr uint32_t kMaxDivisions = 2048;

struct Soup {
    std::vector<double> vertices;
    std::vector<uint32_t> triangles;

    void add(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
        for (const Eigen::Vector3d* p : {&a, &b, &c}) {
            triangles.push_back(static_cast<uint32_t>(vertices.size() / 3));
            vertices.insert(vertices.end(), {p->x(), p->y(), p->z()});
        }
    }
    // Points at grid indices (i, j); triangles wound so d/di x d/dj is the normal.
    void grid(uint32_t ni, uint32_t nj, const std::function<Eigen::Vector3d(uint32_t, uint32_t)>& at) {
        for (uint32_t i = 0; i < ni; ++i)
            for (uint32_t j = 0; j < nj; ++j) {
                const Eigen::Vector3d p00 = at(i, j), p10 = at(i + 1, j), p11 = at(i + 1, j + 1), p01 = at(i, j + 1);
                add(p00, p10, p11);
                add(p00, p11, p01);
            }
    }
    // Corners repeat exactly, so any small tolerance welds them; scale it
    // with the shape so tiny shapes are not collapsed.
    Mesh build(const char* name, double extent) const {
        return build_mesh(name, vertices, triangles, 1e-9 * extent);
    }
};

void require(bool ok, const std::string& message) {
    if (!ok) throw GeometryError(message);
}

void require_positive(const char* fn, const char* what, double value) {
    require(std::isfinite(value) && value > 0, std::string(fn) + ": " + what + " must be positive and finite, got " +
                                                   std::to_string(value));
}

void require_divisions(const char* fn, uint32_t divisions) {
    require(divisions >= 1 && divisions <= kMaxDivisions,
            std::string(fn) + ": divisions must be in 1.." + std::to_string(kMaxDivisions) + ", got " +
                std::to_string(divisions));
}

// Fraction i/n of the way from a to b, computed the same way wherever the
// same grid line is used, so shared corners are bit-identical.
double lerp(double a, double b, uint32_t i, uint32_t n) { return i == n ? b : a + (b - a) * (double(i) / n); }

}  // namespace

Mesh make_plane(double size, const Eigen::Vector3d& center, const Eigen::Vector3d& normal, uint32_t divisions) {
    require_positive("make_plane", "size", size);
    require_divisions("make_plane", divisions);
    require(center.allFinite() && normal.allFinite() && normal.norm() > 0,
            "make_plane: center must be finite and normal finite and non-zero");
    const Eigen::Vector3d n = normal.normalized();
    Eigen::Vector3d u = Eigen::Vector3d::UnitZ().cross(n);
    u = u.norm() > 1e-12 ? u.normalized() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d v = n.cross(u);
    Soup soup;
    const double h = size / 2;
    soup.grid(divisions, divisions, [&](uint32_t i, uint32_t j) {
        return Eigen::Vector3d(center + lerp(-h, h, i, divisions) * u + lerp(-h, h, j, divisions) * v);
    });
    return soup.build("plane", size + center.norm());
}

Mesh make_incline(double size, double tilt_deg, const Eigen::Vector3d& center, uint32_t divisions) {
    require(std::isfinite(tilt_deg), "make_incline: tilt_deg must be finite");
    const double t = tilt_deg * kPi / 180;
    return make_plane(size, center, Eigen::Vector3d(0, -std::sin(t), std::cos(t)), divisions);
}

Mesh make_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max, uint32_t divisions) {
    require(min.allFinite() && max.allFinite() && (max - min).minCoeff() > 0,
            "make_box: max must exceed min on every axis (and both be finite)");
    require_divisions("make_box", divisions);
    const uint32_t n = divisions;
    Soup soup;
    // For each axis k, the two faces at min/max; (a, b) span the face with
    // a x b pointing along +k, so the min face swaps them.
    for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        for (int side = 0; side < 2; ++side) {
            const int first = side ? a : b, second = side ? b : a;
            soup.grid(n, n, [&](uint32_t i, uint32_t j) {
                Eigen::Vector3d p;
                p[k] = side ? max[k] : min[k];
                p[first] = lerp(min[first], max[first], i, n);
                p[second] = lerp(min[second], max[second], j, n);
                return p;
            });
        }
    }
    return soup.build("box", (max - min).norm() + min.norm() + max.norm());
}

Mesh make_table(double width, double depth, double thickness, uint32_t divisions) {
    require_positive("make_table", "width", width);
    require_positive("make_table", "depth", depth);
    require_positive("make_table", "thickness", thickness);
    Mesh m = make_box({-width / 2, -depth / 2, -thickness}, {width / 2, depth / 2, 0}, divisions);
    m.name = "table";
    return m;
}

Mesh make_icosphere(double radius, uint32_t subdivisions, const Eigen::Vector3d& center) {
    require_positive("make_icosphere", "radius", radius);
    require(subdivisions <= 9, "make_icosphere: subdivisions must be at most 9, got " + std::to_string(subdivisions));
    require(center.allFinite(), "make_icosphere: center must be finite");
    const double phi = (1 + std::sqrt(5.0)) / 2;
    const std::array<Eigen::Vector3d, 12> ico = {
        Eigen::Vector3d(-1, phi, 0), {1, phi, 0},   {-1, -phi, 0}, {1, -phi, 0}, {0, -1, phi}, {0, 1, phi},
        {0, -1, -phi},               {0, 1, -phi},  {phi, 0, -1},  {phi, 0, 1},  {-phi, 0, -1}, {-phi, 0, 1}};
    // Counter-clockwise seen from outside.
    const uint32_t faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                   {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                   {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                   {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    using Tri = std::array<Eigen::Vector3d, 3>;
    std::vector<Tri> tris;
    for (const auto& f : faces) tris.push_back({ico[f[0]].normalized(), ico[f[1]].normalized(), ico[f[2]].normalized()});
    for (uint32_t s = 0; s < subdivisions; ++s) {
        std::vector<Tri> finer;
        finer.reserve(4 * tris.size());
        // (a + b) is symmetric, so both triangles of an edge get the same midpoint.
        const auto mid = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return Eigen::Vector3d((a + b).normalized()); };
        for (const Tri& t : tris) {
            const Eigen::Vector3d ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
            finer.push_back({t[0], ab, ca});
            finer.push_back({ab, t[1], bc});
            finer.push_back({ca, bc, t[2]});
            finer.push_back({ab, bc, ca});
        }
        tris = std::move(finer);
    }
    Soup soup;
    for (const Tri& t : tris) soup.add(center + radius * t[0], center + radius * t[1], center + radius * t[2]);
    return soup.build("icosphere", radius + center.norm());
}

Mesh make_torus(double R, double r, uint32_t nu, uint32_t nv, const Eigen::Vector3d& center) {
    require_positive("make_torus", "R", R);
    require_positive("make_torus", "r", r);
    require(r < R, "make_torus: tube radius r=" + std::to_string(r) + " must be below R=" + std::to_string(R));
    require(nu >= 3 && nv >= 3 && uint64_t(nu) * nv <= (1u << 24),
            "make_torus: nu and nv must be at least 3 and nu * nv at most 2^24");
    require(center.allFinite(), "make_torus: center must be finite");
    Soup soup;
    // Indices wrap, so the seam reuses the very same positions.
    soup.grid(nu, nv, [&](uint32_t i, uint32_t j) {
        const double u = 2 * kPi * double(i % nu) / nu, v = 2 * kPi * double(j % nv) / nv;
        const double ring = R + r * std::cos(v);
        return Eigen::Vector3d(center + Eigen::Vector3d(ring * std::cos(u), ring * std::sin(u), r * std::sin(v)));
    });
    return soup.build("torus", R + r + center.norm());
}

Mesh make_fold(double length, double width, double bend_deg, uint32_t divisions) {
    require_positive("make_fold", "length", length);
    require_positive("make_fold", "width", width);
    require(std::isfinite(bend_deg) && std::abs(bend_deg) < 180,
            "make_fold: bend_deg must be in (-180, 180), got " + std::to_string(bend_deg));
    require_divisions("make_fold", divisions);
    const uint32_t n = divisions;
    const double b = bend_deg * kPi / 180, h = width / 2;
    const Eigen::Vector3d dir(0, std::cos(b), -std::sin(b));
    Soup soup;
    soup.grid(n, n, [&](uint32_t i, uint32_t j) { return Eigen::Vector3d(lerp(-h, h, i, n), lerp(-length, 0, j, n), 0); });
    soup.grid(n, n, [&](uint32_t i, uint32_t j) {
        return Eigen::Vector3d(Eigen::Vector3d(lerp(-h, h, i, n), 0, 0) + lerp(0, length, j, n) * dir);
    });
    return soup.build("fold", length + width);
}

}  // namespace fountain::geometry
