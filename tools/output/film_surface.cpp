#include "output/film_surface.hpp"

#include "output/output_error.hpp"
#include "output/ply_writer.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <unordered_map>

namespace fountain::output {

double texel_area(double triangle_area, uint32_t res, uint32_t a, uint32_t b) {
    const double sub = triangle_area / (double(res) * res);
    return a + b + 1 < res ? 2 * sub : sub;
}

// The texel lattice of one mesh at one resolution: welded points, their
// smooth normals, and the sub-triangles with their neighbours.
struct FilmSurfacer::Lattice {
    const geometry::Mesh* mesh = nullptr;
    const double* vertex_data = nullptr;
    uint32_t vertices = 0, triangles = 0, res = 0;

    std::vector<double> pos;      // 3 per lattice point
    std::vector<double> normal;   // 3 per lattice point, unit
    std::vector<uint32_t> corner; // 3 per sub-triangle, counter-clockwise like its triangle
    std::vector<uint32_t> texel;  // per sub-triangle: index into the field
    std::vector<double> area;     // per sub-triangle
    std::vector<int32_t> nbr;     // 3 per sub-triangle: across edge (corner k, k + 1), -1 none
    std::vector<float> cosine;    // 3 per sub-triangle: corner normal . face normal

    bool matches(const geometry::Mesh& m, uint32_t r) const {
        return mesh == &m && vertex_data == m.vertices.data() && vertices == m.vertex_count() &&
               triangles == m.triangle_count() && res == r;
    }
    Lattice(const geometry::Mesh& m, uint32_t r);
};

FilmSurfacer::Lattice::Lattice(const geometry::Mesh& m, uint32_t r)
    : mesh(&m), vertex_data(m.vertices.data()), vertices(m.vertex_count()), triangles(m.triangle_count()), res(r) {
    pos.assign(m.vertices.begin(), m.vertices.end());
    auto add_point = [&](const Eigen::Vector3d& p) {
        pos.insert(pos.end(), {p.x(), p.y(), p.z()});
        return uint32_t(pos.size() / 3 - 1);
    };
    auto P = [&](uint32_t v) { return Eigen::Vector3d(m.vertices[3 * v], m.vertices[3 * v + 1], m.vertices[3 * v + 2]); };
    // Points inside an edge, shared by the triangles on both sides: res - 1
    // per edge, numbered from its lower vertex id.
    std::unordered_map<uint64_t, uint32_t> edges;  // (lower, higher vertex) -> first point
    std::vector<uint32_t> local(size_t(res + 1) * (res + 1));
    const size_t subs_per_tri = size_t(res) * res;
    corner.reserve(triangles * subs_per_tri * 3);
    texel.reserve(triangles * subs_per_tri);
    area.reserve(triangles * subs_per_tri);
    std::vector<uint32_t> parent;
    parent.reserve(triangles * subs_per_tri);
    std::vector<double> face_normal(size_t(triangles) * 3, 0.0);  // from the winding
    auto edge_point = [&](uint32_t v1, uint32_t v2, uint32_t k) {  // k steps from v1 towards v2
        const uint32_t lo = std::min(v1, v2), hi = std::max(v1, v2);
        const uint32_t kk = v1 < v2 ? k : res - k;
        const uint64_t key = (uint64_t(lo) << 32) | hi;
        auto [it, fresh] = edges.try_emplace(key, uint32_t(pos.size() / 3));
        if (fresh)
            for (uint32_t s = 1; s < res; ++s) add_point(P(lo) + (double(s) / res) * (P(hi) - P(lo)));
        return it->second + kk - 1;
    };
    for (uint32_t t = 0; t < triangles; ++t) {
        const uint32_t vA = m.triangles[3 * t], vB = m.triangles[3 * t + 1], vC = m.triangles[3 * t + 2];
        const Eigen::Vector3d A = P(vA), B = P(vB), C = P(vC);
        const Eigen::Vector3d cross = (B - A).cross(C - A);
        const double tri_area = 0.5 * cross.norm();
        if (tri_area > 0)
            for (int d = 0; d < 3; ++d) face_normal[3 * t + d] = cross[d] / (2 * tri_area);
        for (uint32_t j = 0; j <= res; ++j)
            for (uint32_t i = 0; i + j <= res; ++i) {
                uint32_t id;
                if (i == 0 && j == 0) id = vA;
                else if (i == res) id = vB;
                else if (j == res) id = vC;
                else if (j == 0) id = edge_point(vA, vB, i);
                else if (i + j == res) id = edge_point(vB, vC, j);
                else if (i == 0) id = edge_point(vA, vC, j);
                else id = add_point(A + (double(i) / res) * (B - A) + (double(j) / res) * (C - A));
                local[size_t(j) * (res + 1) + i] = id;
            }
        auto L = [&](uint32_t i, uint32_t j) { return local[size_t(j) * (res + 1) + i]; };
        for (uint32_t b = 0; b < res; ++b)
            for (uint32_t a = 0; a + b < res; ++a) {
                const uint32_t tx = (t * res + b) * res + a;
                corner.insert(corner.end(), {L(a, b), L(a + 1, b), L(a, b + 1)});
                texel.push_back(tx);
                parent.push_back(t);
                if (a + b + 1 < res) {
                    corner.insert(corner.end(), {L(a + 1, b), L(a + 1, b + 1), L(a, b + 1)});
                    texel.push_back(tx);
                    parent.push_back(t);
                }
            }
        area.resize(texel.size(), tri_area / double(subs_per_tri));
    }
    const size_t nsub = texel.size(), npts = pos.size() / 3;
    // Smooth normals: area-weighted face normals around each point.
    normal.assign(npts * 3, 0.0);
    for (size_t s = 0; s < nsub; ++s)
        for (int k = 0; k < 3; ++k)
            for (int d = 0; d < 3; ++d) normal[3 * corner[3 * s + k] + d] += area[s] * face_normal[3 * parent[s] + d];
    for (size_t p = 0; p < npts; ++p) {
        Eigen::Map<Eigen::Vector3d> n(&normal[3 * p]);
        const double len = n.norm();
        if (len > 0) n /= len;
    }
    cosine.resize(nsub * 3);
    for (size_t s = 0; s < nsub; ++s)
        for (int k = 0; k < 3; ++k) {
            const double* n = &normal[3 * corner[3 * s + k]];
            const double* f = &face_normal[3 * parent[s]];
            cosine[3 * s + k] = float(n[0] * f[0] + n[1] * f[1] + n[2] * f[2]);
        }
    // Neighbours across edges: sort the edges by their points; an edge
    // with exactly two sub-triangles joins them (others are open).
    std::vector<std::pair<uint64_t, uint32_t>> half(nsub * 3);
    for (size_t s = 0; s < nsub; ++s)
        for (int k = 0; k < 3; ++k) {
            const uint32_t p = corner[3 * s + k], q = corner[3 * s + (k + 1) % 3];
            half[3 * s + k] = {(uint64_t(std::min(p, q)) << 32) | std::max(p, q), uint32_t(3 * s + k)};
        }
    std::sort(half.begin(), half.end());
    nbr.assign(nsub * 3, -1);
    for (size_t i = 0; i < half.size();) {
        size_t j = i;
        while (j < half.size() && half[j].first == half[i].first) ++j;
        if (j - i == 2) {
            nbr[half[i].second] = int32_t(half[i + 1].second / 3);
            nbr[half[i + 1].second] = int32_t(half[i].second / 3);
        }
        i = j;
    }
}

FilmSurfacer::FilmSurfacer() = default;
FilmSurfacer::~FilmSurfacer() = default;

namespace {

uint32_t find(std::vector<uint32_t>& parent, uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
}

void unite(std::vector<uint32_t>& parent, uint32_t a, uint32_t b) {
    a = find(parent, a);
    b = find(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // smaller root: order-independent
}

}  // namespace

FilmLayer FilmSurfacer::build(const FilmView& film, double min_thickness) {
    const std::string who = "film layer of module '" + film.module + "'";
    const ftn_film_field& f = film.field;
    if (!film.mesh) throw OutputError(who + ": no mesh");
    if (f.resolution == 0) throw OutputError(who + ": resolution is 0");
    if (f.triangle_count != film.mesh->triangle_count())
        throw OutputError(who + ": the field covers " + std::to_string(f.triangle_count) + " triangles but mesh '" +
                          film.mesh->name + "' has " + std::to_string(film.mesh->triangle_count()));
    if (f.triangle_count > 0 && !f.thickness) throw OutputError(who + ": no thickness");
    if (!(min_thickness >= 0) || !std::isfinite(min_thickness))
        throw OutputError(who + ": min_thickness must be >= 0");

    Lattice* lat = nullptr;
    for (auto& l : cache_)
        if (l->matches(*film.mesh, f.resolution)) lat = l.get();
    if (!lat) {
        cache_.push_back(std::make_unique<Lattice>(*film.mesh, f.resolution));
        lat = cache_.back().get();
    }

    FilmLayer out;
    const size_t nsub = lat->texel.size();
    std::vector<int32_t> wet_index(nsub, -1);
    std::vector<uint32_t> wet;
    for (size_t s = 0; s < nsub; ++s) {
        const double h = f.thickness[lat->texel[s]];
        if (!(h >= 0) || !std::isfinite(h))
            throw OutputError(who + ": thickness " + std::to_string(h) + " in triangle " +
                              std::to_string(lat->texel[s] / (size_t(f.resolution) * f.resolution)) +
                              " (must be finite and >= 0)");
        if (h > 0) {
            wet_index[s] = int32_t(wet.size());
            wet.push_back(uint32_t(s));
        }
    }
    // Corner slots (3 per wet sub-triangle) joined across wet edges: one
    // output vertex per group, so corner-only contacts stay apart.
    const size_t nslot = wet.size() * 3;
    std::vector<uint32_t> parent(nslot);
    std::iota(parent.begin(), parent.end(), 0u);
    for (size_t w = 0; w < wet.size(); ++w) {
        const uint32_t s = wet[w];
        for (int k = 0; k < 3; ++k) {
            const int32_t n = lat->nbr[3 * s + k];
            if (n < 0 || uint32_t(n) < s || wet_index[n] < 0) continue;
            const uint32_t p = lat->corner[3 * s + k], q = lat->corner[3 * s + (k + 1) % 3];
            const size_t wn = size_t(wet_index[n]);
            for (int kn = 0; kn < 3; ++kn) {
                const uint32_t c = lat->corner[3 * n + kn];
                if (c == p) unite(parent, uint32_t(3 * w + k), uint32_t(3 * wn + kn));
                if (c == q) unite(parent, uint32_t(3 * w + (k + 1) % 3), uint32_t(3 * wn + kn));
            }
        }
    }
    std::vector<uint32_t> group(nslot);
    uint32_t groups = 0;
    std::vector<uint32_t> point;  // lattice point of each group
    for (size_t i = 0; i < nslot; ++i) {
        const uint32_t r = find(parent, uint32_t(i));
        if (r == i) {
            group[i] = groups++;
            point.push_back(lat->corner[3 * wet[i / 3] + i % 3]);
        } else {
            group[i] = group[r];  // r < i: already numbered
        }
    }
    // Area-weighted means per group: thickness, velocity, normal cosine.
    std::vector<double> sum_a(groups, 0.0), sum_ah(groups, 0.0), sum_ac(groups, 0.0), sum_av(3 * size_t(groups), 0.0);
    for (size_t w = 0; w < wet.size(); ++w) {
        const uint32_t s = wet[w], tx = lat->texel[s];
        const double a = lat->area[s], h_true = f.thickness[tx];
        const double h = std::max(h_true, min_thickness);
        out.water_volume += a * h_true;
        out.visual_volume += a * (h - h_true);
        for (int k = 0; k < 3; ++k) {
            const uint32_t g = group[3 * w + k];
            sum_a[g] += a;
            sum_ah[g] += a * h;
            sum_ac[g] += a * lat->cosine[3 * s + k];
            if (f.velocity)
                for (int d = 0; d < 3; ++d) sum_av[3 * g + d] += a * f.velocity[3 * size_t(tx) + d];
        }
    }
    out.points.resize(size_t(groups) * 6);
    out.velocity.resize(size_t(groups) * 6);
    out.thickness.resize(size_t(groups) * 2);
    for (uint32_t g = 0; g < groups; ++g) {
        const double h = sum_ah[g] / sum_a[g];
        const double c = std::max(0.5, sum_ac[g] / sum_a[g]);
        const double* p = &lat->pos[3 * point[g]];
        const double* n = &lat->normal[3 * point[g]];
        for (int d = 0; d < 3; ++d) {
            out.points[3 * g + d] = float(p[d] + n[d] * h / c);
            out.points[3 * (size_t(groups) + g) + d] = float(p[d]);
            const float v = float(sum_av[3 * g + d] / sum_a[g]);
            out.velocity[3 * g + d] = out.velocity[3 * (size_t(groups) + g) + d] = v;
        }
        out.thickness[g] = out.thickness[groups + g] = float(h);
    }
    // Top, bottom (reversed), and a wall on every edge without a wet neighbour.
    const uint32_t G = groups;
    out.triangles.reserve(wet.size() * 6);
    for (size_t w = 0; w < wet.size(); ++w) {
        const uint32_t g0 = group[3 * w], g1 = group[3 * w + 1], g2 = group[3 * w + 2];
        out.triangles.insert(out.triangles.end(), {g0, g1, g2, G + g0, G + g2, G + g1});
    }
    for (size_t w = 0; w < wet.size(); ++w) {
        const uint32_t s = wet[w];
        for (int k = 0; k < 3; ++k) {
            const int32_t n = lat->nbr[3 * s + k];
            if (n >= 0 && wet_index[n] >= 0) continue;
            const uint32_t v1 = group[3 * w + k], v2 = group[3 * w + (k + 1) % 3];
            out.triangles.insert(out.triangles.end(), {G + v1, G + v2, v2, G + v1, v2, v1});
        }
    }
    return out;
}

void write_film_ply(const std::filesystem::path& path, const std::string& module, const FilmLayer& layer) {
    char volumes[160];
    std::snprintf(volumes, sizeof volumes, "water_volume %.9g m^3 visual_volume %.9g m^3", layer.water_volume,
                  layer.visual_volume);
    write_mesh_ply(path, layer.points, layer.triangles, {},
                   {{{"thickness"}, &layer.thickness}, {{"vx", "vy", "vz"}, &layer.velocity}},
                   {"film layer of module " + module + " (closed: top, bottom on the stone, side walls)", volumes});
}

}  // namespace fountain::output
