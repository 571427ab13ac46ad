#include "capillary.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

namespace fountain::surface {

namespace {

// Basis of a fit in (s, q), the offset in units of the fit radius: 1, s, q
// (a plane) and s^2/2, s q, q^2/2 (a quadratic); the coefficients are the
// value and derivatives at the texel.
template <int N>
Eigen::Matrix<double, N, 1> basis(double s, double q) {
    Eigen::Matrix<double, N, 1> b;
    if constexpr (N == 3) b << 1, s, q;
    else b << 1, s, q, s * s / 2, s * q, q * q / 2;
    return b;
}

// Weighted least squares: for samples at (s, q) with weights w, the
// coefficients that give the functionals E (columns, on the fit's
// coefficients) as sums over the samples, c_j = w_j basis_j^T M^-1 E.
// False if the samples do not determine the fit (M near singular).
template <int N, int F>
bool fit(const std::vector<Eigen::Vector2d>& at, const std::vector<double>& w, const Eigen::Matrix<double, N, F>& e,
         std::vector<Eigen::Matrix<double, F, 1>>& out) {
    Eigen::Matrix<double, N, N> m = Eigen::Matrix<double, N, N>::Zero();
    for (size_t j = 0; j < at.size(); ++j) {
        const auto phi = basis<N>(at[j].x(), at[j].y());
        m += w[j] * phi * phi.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(m);
    const auto& lambda = eig.eigenvalues();
    if (!(lambda(0) > 1e-9 * lambda(N - 1))) return false;
    const auto& v = eig.eigenvectors();
    const Eigen::Matrix<double, N, F> q = v * lambda.cwiseInverse().asDiagonal() * v.transpose() * e;
    out.resize(at.size());
    for (size_t j = 0; j < at.size(); ++j) out[j] = w[j] * (q.transpose() * basis<N>(at[j].x(), at[j].y()));
    return true;
}

}  // namespace

// A triangle's stencils, per used texel k entries [start[k], start[k + 1]):
// kappa_k = sum c (h_to - h_k) (the quadratic fit's lap), smooth_k = sum w
// kappa_to (the kernel average, sum w = 1), push_k = sum c (smooth_to -
// smooth_k) (the plane fit's gradient). On differences, so a level film
// gives exactly zero.
struct CapillaryPressure::Stencil {
    struct Scalar {
        uint32_t to;
        float c;
    };
    struct Vector {
        uint32_t to;
        float c[3];
    };
    std::vector<uint32_t> reach;  // triangles whose texels the stencils read (t among them)
    std::vector<uint32_t> lap_start, avg_start, grad_start;
    std::vector<Scalar> lap, avg;
    std::vector<Vector> grad;
};

CapillaryPressure::CapillaryPressure(const FilmMesh& mesh, uint32_t resolution, double kernel_radius)
    : mesh_(mesh), res_(resolution), eps_(kernel_radius) {
    const uint32_t tris = mesh.triangle_count();
    used_.assign(res_ * res_, 0);
    for (uint32_t b = 0, k = 0; b < res_; ++b)
        for (uint32_t a = 0; a + b < res_; ++a) used_[b * res_ + a] = k++;
    stencil_.resize(tris);
    kappa_.assign(size_t(tris) * res_ * res_, 0.0);
    smooth_.assign(size_t(tris) * res_ * res_, 0.0);
    level_.assign(tris, 0);
}

CapillaryPressure::~CapillaryPressure() = default;

double CapillaryPressure::fit_radius(uint32_t t) const {
    const FilmTriangle& f = mesh_.tri(t);
    const double spacing = std::sqrt(f.e1.cross(f.e2).norm()) / res_;  // sqrt(2 area) / res
    return std::max(0.5 * eps_, 3.0 * spacing);
}

double CapillaryPressure::stable_tension(double h, double density, double dt) const {
    if (!(h > 0 && dt > 0 && eps_ > 0)) return std::numeric_limits<double>::infinity();
    const double e2 = eps_ * eps_;
    return density * e2 * e2 / (h * kKernelStiffness * dt * dt);
}

// The triangles the stencils of t read: connected to t across welded
// edges (through such triangles) with a texel centre within `radius` of
// one of t's. Sorted: a fixed order of the sums.
std::vector<uint32_t> CapillaryPressure::reach_of(uint32_t t, double radius) const {
    std::vector<Vec3> mine;
    for (uint32_t b = 0; b < res_; ++b)
        for (uint32_t a = 0; a + b < res_; ++a) mine.push_back(mesh_.point(t, (a + 0.5) / res_, (b + 0.5) / res_));
    auto within = [&](uint32_t g) {
        for (uint32_t b = 0; b < res_; ++b)
            for (uint32_t a = 0; a + b < res_; ++a) {
                const Vec3 x = mesh_.point(g, (a + 0.5) / res_, (b + 0.5) / res_);
                for (const Vec3& y : mine)
                    if ((x - y).squaredNorm() < radius * radius) return true;
            }
        return false;
    };
    std::vector<uint32_t> queue{t}, found{t};
    std::unordered_set<uint32_t> visited{t};
    while (!queue.empty()) {
        const uint32_t q = queue.back();
        queue.pop_back();
        for (uint32_t g : mesh_.tri(q).neighbor)
            if (g != FTN_NONE && visited.insert(g).second && within(g)) found.push_back(g), queue.push_back(g);
    }
    std::sort(found.begin(), found.end());
    return found;
}

void CapillaryPressure::build(uint32_t t) {
    const double radius = fit_radius(t), reach_radius = std::max(radius, eps_);
    auto st = std::make_unique<Stencil>();
    st->reach = reach_of(t, reach_radius);
    struct Candidate {
        uint32_t slot;
        Vec3 x;
        double area;
    };
    std::vector<Candidate> near;
    for (uint32_t g : st->reach) {
        const FilmTriangle& f = mesh_.tri(g);
        const double cell = f.e1.cross(f.e2).norm() / (double(res_) * res_);
        for (uint32_t b = 0; b < res_; ++b)
            for (uint32_t a = 0; a + b < res_; ++a)
                near.push_back({(g * res_ + b) * res_ + a, mesh_.point(g, (a + 0.5) / res_, (b + 0.5) / res_),
                                a + b + 1 == res_ ? 0.5 * cell : cell});
    }
    const FilmTriangle& f = mesh_.tri(t);
    const Vec3 t1 = f.e1.normalized(), t2 = f.n.cross(t1);
    Eigen::Matrix<double, 6, 1> lap_of = Eigen::Matrix<double, 6, 1>::Zero();
    lap_of(3) = lap_of(5) = 1 / (radius * radius);  // h_xx + h_yy
    Eigen::Matrix<double, 3, 2> grad_of = Eigen::Matrix<double, 3, 2>::Zero();
    grad_of(1, 0) = grad_of(2, 1) = 1 / radius;
    std::vector<Eigen::Vector2d> at;
    std::vector<double> w;
    std::vector<uint32_t> to;
    std::vector<Eigen::Matrix<double, 1, 1>> c1;
    std::vector<Eigen::Matrix<double, 2, 1>> c2;
    for (uint32_t b = 0; b < res_; ++b)
        for (uint32_t a = 0; a + b < res_; ++a) {
            const uint32_t self = (t * res_ + b) * res_ + a;
            const Vec3 x = mesh_.point(t, (a + 0.5) / res_, (b + 0.5) / res_);
            // The fits: texels within the radius, in the tangent plane (the
            // offset's direction in the plane with its full length: across a
            // bend, the distance along the surface to first order).
            at.clear(), w.clear(), to.clear();
            double wsum = 0;
            st->avg_start.push_back(uint32_t(st->avg.size()));
            for (const Candidate& cand : near) {
                const Vec3 d = cand.x - x;
                const double d2 = d.squaredNorm();
                // The kernel average: the field's weights over the texel areas.
                if (d2 < eps_ * eps_ || cand.slot == self) {
                    const double s = 1 - d2 / (eps_ * eps_), kw = (cand.slot == self ? 1.0 : s * s) * cand.area;
                    st->avg.push_back({cand.slot, float(kw)});
                    wsum += kw;
                }
                const double r2 = d2 / (radius * radius);
                if (!(r2 < 1)) continue;
                double s = d.dot(t1), q = d.dot(t2);
                const double in_plane = std::hypot(s, q), len = std::sqrt(d2);
                if (in_plane > 0) s *= len / in_plane, q *= len / in_plane;
                else if (cand.slot != self) continue;
                at.emplace_back(s / radius, q / radius);
                w.push_back((1 - r2) * (1 - r2));
                to.push_back(cand.slot);
            }
            for (size_t e = st->avg_start.back(); e < st->avg.size(); ++e) st->avg[e].c = float(st->avg[e].c / wsum);
            st->lap_start.push_back(uint32_t(st->lap.size()));
            if (fit<6, 1>(at, w, lap_of, c1))
                for (size_t j = 0; j < to.size(); ++j)
                    if (to[j] != self) st->lap.push_back({to[j], float(c1[j](0))});
            st->grad_start.push_back(uint32_t(st->grad.size()));
            if (fit<3, 2>(at, w, grad_of, c2))
                for (size_t j = 0; j < to.size(); ++j)
                    if (to[j] != self) {
                        const Vec3 g = c2[j](0) * t1 + c2[j](1) * t2;
                        st->grad.push_back({to[j], {float(g.x()), float(g.y()), float(g.z())}});
                    }
        }
    st->lap_start.push_back(uint32_t(st->lap.size()));
    st->avg_start.push_back(uint32_t(st->avg.size()));
    st->grad_start.push_back(uint32_t(st->grad.size()));
    stencil_[t] = std::move(st);
}

void CapillaryPressure::update(const double* h, const uint32_t* tri, size_t n) {
    const uint32_t tris = mesh_.triangle_count(), per = res_ * res_;
    for (auto& list : lists_) {
        for (uint32_t t : list) level_[t] = 0;
        list.clear();
    }
    auto build_missing = [&](const std::vector<uint32_t>& list) {
        std::vector<uint32_t> fresh;
        for (uint32_t t : list)
            if (!stencil_[t]) fresh.push_back(t);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, fresh.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t q = r.begin(); q != r.end(); ++q) build(fresh[q]);
        });
    };
    // Level 3: the particles' triangles (their push is read); 2: within
    // their stencils' reach (the average is read there); 1: within reach of
    // those (lap h is read there).
    for (size_t i = 0; i < n; ++i)
        if (const uint32_t t = tri[i]; t < tris && level_[t] == 0) level_[t] = 3, lists_[2].push_back(t);
    build_missing(lists_[2]);
    for (int lv = 2; lv >= 1; --lv) {
        for (int from = 2; from >= lv; --from)
            for (uint32_t t : lists_[from])
                for (uint32_t g : stencil_[t]->reach)
                    if (level_[g] == 0) level_[g] = uint8_t(lv), lists_[lv - 1].push_back(g);
        build_missing(lists_[lv - 1]);
    }
    // lap h on all three levels, then its kernel average on levels 3 and 2.
    auto per_texel = [&](int lowest, auto&& f) {
        for (int lv = 2; lv >= lowest; --lv)
            tbb::parallel_for(tbb::blocked_range<size_t>(0, lists_[lv].size(), 16), [&](const tbb::blocked_range<size_t>& r) {
                for (size_t q = r.begin(); q != r.end(); ++q) {
                    const uint32_t t = lists_[lv][q];
                    const Stencil& st = *stencil_[t];
                    for (uint32_t b = 0; b < res_; ++b)
                        for (uint32_t a = 0; a + b < res_; ++a) f(st, t * per + b * res_ + a, used_[b * res_ + a]);
                }
            });
    };
    per_texel(0, [&](const Stencil& st, uint32_t i, uint32_t k) {
        double sum = 0;
        for (uint32_t e = st.lap_start[k]; e < st.lap_start[k + 1]; ++e) sum += double(st.lap[e].c) * (h[st.lap[e].to] - h[i]);
        kappa_[i] = sum;
    });
    per_texel(1, [&](const Stencil& st, uint32_t i, uint32_t k) {
        double sum = 0;
        for (uint32_t e = st.avg_start[k]; e < st.avg_start[k + 1]; ++e) sum += double(st.avg[e].c) * kappa_[st.avg[e].to];
        smooth_[i] = sum;
    });
}

Vec3 CapillaryPressure::push(uint32_t texel) const {
    const uint32_t per = res_ * res_, t = texel / per;
    if (level_[t] != 3) return Vec3::Zero();
    const Stencil& st = *stencil_[t];
    const uint32_t k = used_[texel % per];
    const double s0 = smooth_[texel];
    double g[3] = {0, 0, 0};
    for (uint32_t e = st.grad_start[k]; e < st.grad_start[k + 1]; ++e) {
        const Stencil::Vector& en = st.grad[e];
        const double d = smooth_[en.to] - s0;
        g[0] += double(en.c[0]) * d, g[1] += double(en.c[1]) * d, g[2] += double(en.c[2]) * d;
    }
    return Vec3(g[0], g[1], g[2]);
}

}  // namespace fountain::surface
