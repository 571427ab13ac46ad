#include "film_velocity.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <unordered_set>

namespace fountain::surface {

FilmVelocity::FilmVelocity(const FilmMesh& mesh, double kernel_radius) : mesh_(mesh), eps_(kernel_radius) {
    const uint32_t tris = mesh.triangle_count();
    mass_.assign(tris, 0.0);
    momentum_.assign(tris, Vec3::Zero());
    velocity_.assign(tris, Vec3::Zero());
    stamp_.assign(tris, 0);
    needed_mark_.assign(tris, 0);
    patch_.resize(tris);
}

const std::vector<std::pair<uint32_t, double>>& FilmVelocity::patch(uint32_t t) {
    if (!patch_[t].empty()) return patch_[t];  // built: it holds t itself
    const FilmTriangle& f = mesh_.tri(t);
    const Vec3 c = mesh_.centroid(t);
    double b = 0;
    for (const Vec3& p : {f.a, Vec3(f.a + f.e1), Vec3(f.a + f.e2)}) b = std::max(b, (p - c).norm());
    const double r = eps_ + b, r2 = r * r;
    std::vector<std::pair<uint32_t, double>> found{{t, 1.0}};
    std::vector<uint32_t> queue{t};
    std::unordered_set<uint32_t> visited{t};
    while (!queue.empty()) {
        const uint32_t q = queue.back();
        queue.pop_back();
        for (uint32_t g : mesh_.tri(q).neighbor) {
            if (g == FTN_NONE || !visited.insert(g).second) continue;
            const double d2 = (mesh_.centroid(g) - c).squaredNorm();
            if (!(d2 < r2)) continue;
            const double s = 1 - d2 / r2;
            found.emplace_back(g, s * s);
            queue.push_back(g);
        }
    }
    std::sort(found.begin(), found.end());
    patch_[t] = std::move(found);
    return patch_[t];
}

void FilmVelocity::update(const uint32_t* tri, const double* mass, const double* vel, size_t n) {
    const uint32_t tris = mesh_.triangle_count();
    for (uint32_t t : wet_) mass_[t] = 0, momentum_[t].setZero();
    wet_.clear();
    if (++epoch_ == 0) {
        std::fill(stamp_.begin(), stamp_.end(), 0);
        std::fill(needed_mark_.begin(), needed_mark_.end(), 0);
        epoch_ = 1;
    }
    for (size_t i = 0; i < n; ++i) {
        const uint32_t t = tri[i];
        if (t >= tris || !(mass[i] > 0)) continue;
        if (mass_[t] == 0) wet_.push_back(t);
        mass_[t] += mass[i];
        momentum_[t] += mass[i] * Vec3(vel[3 * i], vel[3 * i + 1], vel[3 * i + 2]);
    }
    // The triangles the walk can test an edge on: those with water and the
    // ones next to them (a particle crossing several edges in a step beyond
    // them uses its own velocity), each once.
    needed_.clear();
    auto need = [this](uint32_t t) {
        if (needed_mark_[t] != epoch_) needed_mark_[t] = epoch_, needed_.push_back(t);
    };
    for (uint32_t t : wet_) {
        need(t);
        for (uint32_t g : mesh_.tri(t).neighbor)
            if (g != FTN_NONE) need(g);
    }
    // Each triangle's velocity on its own (its patch built by the one task
    // that needs it): the same bits for any thread count and order.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, needed_.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t q = r.begin(); q != r.end(); ++q) {
            const uint32_t t = needed_[q];
            double m = 0;
            Vec3 p = Vec3::Zero();
            for (const auto& [g, w] : patch(t)) m += w * mass_[g], p += w * momentum_[g];
            if (!(m > 0)) continue;
            velocity_[t] = p / m;
            stamp_[t] = epoch_;
        }
    });
}

}  // namespace fountain::surface
