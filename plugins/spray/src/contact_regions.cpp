#include "contact_regions.hpp"

#include "cell_slab.hpp"

#include <Eigen/Geometry>
#include <btBulletCollisionCommon.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace fountain::spray {

namespace {

using V3 = Eigen::Vector3d;

V3 vertex(const ftn_mesh& m, uint32_t t, int k) {
    const double* p = m.vertices + 3 * size_t(m.triangles[3 * size_t(t) + k]);
    return {p[0], p[1], p[2]};
}

// As the occupancy grid: Bullet's hits lie inside the triangle enlarged by
// 3e-4 about its centroid; we take 1e-3.
constexpr double kEnlarge = 1e-3;

// The triangles of one mesh whose BVH boxes meet a box.
struct Gather : btTriangleCallback {
    std::vector<uint32_t>* out = nullptr;
    uint32_t first = 0;
    void processTriangle(btVector3*, int, int triangle) override { out->push_back(first + uint32_t(triangle)); }
};

// Whether the convex polygon meets {q : f_i(q) <= 0 for all i}, f_i(q) =
// n_i.q - c_i (Sutherland-Hodgman, one half-space after the other).
bool meets(Polygon p, const V3* n, const double* c, int planes) {
    for (int i = 0; i < planes && p.size > 0; ++i) {
        Polygon out;
        for (int k = 0; k < p.size; ++k) {
            const V3 &a = p.v[k], &b = p.v[(k + 1) % p.size];
            const double fa = n[i].dot(a) - c[i], fb = n[i].dot(b) - c[i];
            if (fa <= 0) out.v[out.size++] = a;
            if ((fa <= 0) != (fb <= 0) && out.size < 9) out.v[out.size++] = a + (fa / (fa - fb)) * (b - a);
        }
        p = out;
    }
    return p.size > 0;
}

}  // namespace

ContactRegions::ContactRegions(const std::vector<Source>& sources, double extent) {
    const double mu = 1e-9 * extent + 1e-12;  // far above rounding (~1e-16 of the coordinates)
    uint32_t total = 0;
    for (const Source& s : sources) {
        first_.push_back(total);
        total += s.mesh->triangle_count;
    }
    region_.resize(total);
    // The enlarged triangles, and how far a BVH box may lie from them.
    std::vector<V3> tri(size_t(3) * total);
    std::vector<double> reach(sources.size(), 0.0);
    for (size_t c = 0; c < sources.size(); ++c)
        for (uint32_t t = 0; t < sources[c].mesh->triangle_count; ++t) {
            V3 p[3];
            for (int k = 0; k < 3; ++k) p[k] = vertex(*sources[c].mesh, t, k);
            const V3 g = (p[0] + p[1] + p[2]) / 3.0;
            for (int k = 0; k < 3; ++k) {
                tri[3 * size_t(first_[c] + t) + k] = g + (1.0 + kEnlarge) * (p[k] - g);
                reach[c] = std::max(reach[c], 2 * kEnlarge * (p[k] - g).norm());
            }
        }

    std::vector<std::vector<uint32_t>> lists(total);
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, total), [&](const tbb::blocked_range<uint32_t>& r) {
        std::vector<uint32_t> candidates;
        for (uint32_t t = r.begin(); t != r.end(); ++t) {
            const uint32_t c = collider_of(t);
            Region& rg = region_[t];
            const ftn_mesh& m = *sources[c].mesh;
            const uint32_t local = t - first_[c];
            const V3 p[3] = {vertex(m, local, 0), vertex(m, local, 1), vertex(m, local, 2)};
            const V3 cr = (p[1] - p[0]).cross(p[2] - p[0]);
            const double area2 = cr.norm();
            const double l[3] = {(p[1] - p[0]).norm(), (p[2] - p[1]).norm(), (p[0] - p[2]).norm()};
            const double per = l[0] + l[1] + l[2];
            if (!(area2 > 1e-12 * per * per) || !std::isfinite(area2)) continue;  // degenerate: no region
            rg.n = cr / area2;
            rg.d = rg.n.dot(p[0]);
            // Bullet's plane test rounds its unnormalised normal; a thin
            // triangle's normal rounds worse (1 / sin of its sharpest angle).
            rg.margin = mu * (l[0] * l[2] / area2);
            const double r_in = area2 / per;
            const V3 centre = (l[1] * p[0] + l[2] * p[1] + l[0] * p[2]) / per;  // incentre
            for (int k = 0; k < 3; ++k) rg.m[k] = (p[(k + 1) % 3] - p[k]).cross(rg.n).normalized();
            const V3 g = (p[0] + p[1] + p[2]) / 3.0;
            for (int k = 0; k < 3; ++k)
                rg.edge[k] = rg.m[k].dot(g) + (1.0 + kEnlarge) * rg.m[k].dot(p[k] - g) + rg.margin;
            // The triangles whose enlarged form meets the prism {q : m[k].q
            // <= side[k], |n.q - d| <= h}, inflated by mu; lo, hi: the
            // prism's bounds.
            auto gather_prism = [&](const double* side, double h, const V3& lo, const V3& hi,
                                    std::vector<uint32_t>& out) {
                V3 n[5];
                double off[5];
                for (int k = 0; k < 3; ++k) n[k] = rg.m[k], off[k] = side[k] + mu;
                n[3] = rg.n, off[3] = rg.d + h + mu;
                n[4] = -rg.n, off[4] = -rg.d + h + mu;
                out.clear();
                for (size_t s = 0; s < sources.size(); ++s) {
                    candidates.clear();
                    Gather cb;
                    cb.out = &candidates;
                    cb.first = first_[s];
                    const V3 blo = lo.array() - (reach[s] + mu), bhi = hi.array() + (reach[s] + mu);
                    sources[s].shape->processAllTriangles(&cb, btVector3(blo.x(), blo.y(), blo.z()),
                                                          btVector3(bhi.x(), bhi.y(), bhi.z()));
                    for (uint32_t u : candidates) {
                        Polygon piece;
                        for (int k = 0; k < 3; ++k) piece.v[k] = tri[3 * size_t(u) + k];
                        piece.size = 3;
                        if (meets(piece, n, off, 5)) out.push_back(u);
                    }
                }
                std::sort(out.begin(), out.end());
                out.erase(std::unique(out.begin(), out.end()), out.end());
            };
            // The region for grow factor f (about the incentre) and band h.
            auto gather = [&](double f, double h, std::vector<uint32_t>& out) {
                double side[3];
                V3 lo = V3::Constant(INFINITY), hi = V3::Constant(-INFINITY);
                for (int k = 0; k < 3; ++k) {
                    side[k] = rg.m[k].dot(centre) + f * r_in;
                    const V3 q = centre + f * (p[k] - centre);
                    for (double s : {-1.0, 1.0}) {
                        lo = lo.cwiseMin(q + s * h * rg.n);
                        hi = hi.cwiseMax(q + s * h * rg.n);
                    }
                }
                gather_prism(side, h, lo, hi, out);
            };
            // Outer: grown to twice the size, a band of one inradius; halved
            // while it lists too many.
            std::vector<uint32_t>& list = lists[t];
            double grow = 1.0, h = r_in;
            for (int tries = 0; tries < 4; ++tries, grow *= 0.5, h *= 0.5) {
                gather(1.0 + grow, h, list);
                if (list.size() <= kMaxList) break;
            }
            if (list.size() > kMaxList || list.empty()) {
                list.clear();
                continue;
            }
            rg.h = h;
            for (int k = 0; k < 3; ++k) rg.e[k] = rg.m[k].dot(centre) + (1.0 + grow) * r_in;
            // Inner: shrunk by 5%, only t itself in it (a drop well inside its
            // face tests one triangle).
            std::vector<uint32_t> inner;
            for (int k = 0; k < 3; ++k) rg.e_inner[k] = rg.m[k].dot(centre) + 0.95 * r_in;
            for (double hi_ : {h, 0.25 * h, 0.0625 * h}) {
                gather(0.95, hi_, inner);
                if (inner.size() == 1 && inner[0] == t) {
                    rg.h_inner = hi_;
                    break;
                }
            }
            // Beside each edge k: the inner region's other two sides, its
            // side k moved a little beyond the edge (inside the full
            // region's), a band within the full one's; kept where t and at
            // most kEdgeOthers others meet it (one band for the three).
            for (double he : {h, 0.25 * h}) {
                bool any = false;
                for (int k = 0; k < 3; ++k) {
                    rg.e_edge[k] = -INFINITY;
                    for (double beyond : {1.1, 1.04, 1.015}) {
                        double side[3] = {rg.e_inner[0], rg.e_inner[1], rg.e_inner[2]};
                        side[k] = std::min(rg.m[k].dot(centre) + beyond * r_in, rg.e[k]);
                        // The prism's corners: where two of its sides meet
                        // on the plane, then +-he along the normal.
                        V3 lo = V3::Constant(INFINITY), hi = V3::Constant(-INFINITY);
                        for (int j = 0; j < 3; ++j) {
                            const int a = (j + 1) % 3, b = (j + 2) % 3;
                            Eigen::Matrix3d M;
                            M.row(0) = rg.m[a], M.row(1) = rg.m[b], M.row(2) = rg.n;
                            const V3 q = M.inverse() * V3(side[a] + mu, side[b] + mu, rg.d);
                            for (double s : {-1.0, 1.0}) {
                                lo = lo.cwiseMin(q + s * (he + mu) * rg.n);
                                hi = hi.cwiseMax(q + s * (he + mu) * rg.n);
                            }
                        }
                        gather_prism(side, he, lo, hi, inner);
                        const auto own = std::find(inner.begin(), inner.end(), t);
                        if (own != inner.end()) inner.erase(own);
                        if (inner.size() <= kEdgeOthers) {
                            rg.e_edge[k] = side[k];
                            for (uint32_t o = 0; o < kEdgeOthers; ++o)
                                rg.others[k][o] = o < inner.size() ? inner[o] : kNoTriangle;
                            any = true;
                            break;
                        }
                    }
                }
                if (any) {
                    rg.h_edge = he;
                    break;
                }
            }
        }
    });
    plane_.resize(total);
    for (uint32_t t = 0; t < total; ++t) {
        Region& rg = region_[t];
        plane_[t] = {{rg.n.x(), rg.n.y(), rg.n.z()}, rg.d, rg.margin};
        rg.first = uint32_t(list_.size());
        rg.count = uint32_t(lists[t].size());
        // The listed triangles' bounds (enlarged, as for the grid, and
        // widened by mu), and the frame over them: 2 * kHalfSteps steps
        // across.
        V3 lo = V3::Constant(INFINITY), hi = V3::Constant(-INFINITY);
        for (uint32_t u : lists[t])
            for (int k = 0; k < 3; ++k) {
                lo = lo.cwiseMin((tri[3 * size_t(u) + k].array() - mu).matrix());
                hi = hi.cwiseMax((tri[3 * size_t(u) + k].array() + mu).matrix());
            }
        if (!lists[t].empty()) {
            for (int k = 0; k < 3; ++k) rg.frame[k] = lo[k];
            rg.frame[3] = 2.0 * kHalfSteps / std::max((hi - lo).maxCoeff(), 1e-300);
        }
        for (uint32_t u : lists[t]) {
            Listed e{};
            e.triangle = u;
            const V3 a = tri[3 * size_t(u)], b = tri[3 * size_t(u) + 1], c = tri[3 * size_t(u) + 2];
            for (int k = 0; k < 3; ++k) {
                e.lo[k] = step_below(rg.frame[k], rg.frame[3], std::min({a[k], b[k], c[k]}) - mu);
                e.hi[k] = step_above(rg.frame[k], rg.frame[3], std::max({a[k], b[k], c[k]}) + mu);
            }
            list_.push_back(e);
        }
        rg.short2 = INFINITY;
        for (uint32_t u : lists[t]) rg.short2 = std::min(rg.short2, sources[collider_of(u)].short2);
    }
}

}  // namespace fountain::spray
