#include "vdb/drop_kernels.hpp"

#include "output/output_error.hpp"

#include <Eigen/Eigenvalues>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

namespace fountain::vdb {
namespace {

using output::OutputError;

struct Drops {
    std::vector<Eigen::Vector3d> pos;
    std::vector<Eigen::Vector3f> vel;
    std::vector<double> radius, volume;
};

Drops gather(const std::vector<const output::ParticleSet*>& sets, double radius_scale) {
    Drops d;
    for (const output::ParticleSet* s : sets) {
        if (s->count > 0 && (!s->position || !s->mass || !s->velocity))
            throw OutputError("spray surfacing: particle set '" + s->module + "' lacks position, velocity or mass");
        if (!(s->density > 0))
            throw OutputError("spray surfacing: particle set '" + s->module + "' has density <= 0");
        const double k = 3.0 / (4.0 * std::numbers::pi * s->density);
        for (size_t i = 0; i < s->count; ++i) {
            const double* p = s->position + 3 * i;
            const double* v = s->velocity + 3 * i;
            const double m = s->mass[i];
            if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]) || !std::isfinite(v[0]) ||
                !std::isfinite(v[1]) || !std::isfinite(v[2]) || !std::isfinite(m) || m < 0)
                throw OutputError("spray surfacing: particle " + std::to_string(i) + " of '" + s->module +
                                  "' has a non-finite position or velocity, or a negative/non-finite mass");
            d.pos.emplace_back(p[0], p[1], p[2]);
            d.vel.emplace_back(float(v[0]), float(v[1]), float(v[2]));
            d.radius.push_back(std::cbrt(k * m) * radius_scale);
            d.volume.push_back(m / s->density);
        }
    }
    return d;
}

// A kernel whose iso-surface is the ellipsoid with these axes (columns of
// R, unit) and semi-axis lengths.
DropKernel make_kernel(const Eigen::Vector3d& centre, const Eigen::Matrix3d& R, const Eigen::Vector3d& semi) {
    DropKernel k;
    k.centre = centre;
    const Eigen::Vector3d support = semi / iso_q();
    k.G = R * support.cwiseInverse().asDiagonal() * R.transpose();
    for (int d = 0; d < 3; ++d) k.half_box[d] = (R.row(d).transpose().cwiseProduct(support)).norm();
    return k;
}

}  // namespace

double iso_q() { return std::sqrt(1.0 - std::cbrt(kIsoLevel)); }

std::vector<DropKernel> isotropic_kernels(const std::vector<const output::ParticleSet*>& sets, double radius_scale,
                                          double min_radius, double reach) {
    const Drops d = gather(sets, radius_scale);
    std::vector<DropKernel> out(d.pos.size());
    for (size_t i = 0; i < out.size(); ++i) {
        const double r = std::max(d.radius[i], min_radius) * reach * iso_q();
        out[i] = make_kernel(d.pos[i], Eigen::Matrix3d::Identity(), Eigen::Vector3d::Constant(r));
        out[i].velocity = d.vel[i];
        out[i].volume = d.volume[i];
    }
    return out;
}

std::vector<DropKernel> anisotropic_kernels(const std::vector<const output::ParticleSet*>& sets,
                                            double radius_scale) {
    const Drops d = gather(sets, radius_scale);
    const size_t n = d.pos.size();
    std::vector<DropKernel> out(n);
    if (n == 0) return out;
    // Neighbours through a hash grid of cells one (largest) search radius wide.
    double cell = 0;
    for (double r : d.radius) cell = std::max(cell, kSearchRadii * r);
    if (!(cell > 0)) cell = 1;
    auto cell_of = [&](const Eigen::Vector3d& p) {
        return Eigen::Vector3i(int(std::floor(p.x() / cell)), int(std::floor(p.y() / cell)),
                               int(std::floor(p.z() / cell)));
    };
    // 21 bits a coordinate, offset so keys grow with z for fixed x and y:
    // the three cells dz = -1, 0, 1 are one run of the sorted keys.
    auto key_of = [](const Eigen::Vector3i& c) {
        auto bits = [](int v) { return uint64_t(uint32_t(v + (1 << 20)) & 0x1fffff); };
        return (bits(c.x()) << 42) | (bits(c.y()) << 21) | bits(c.z());
    };
    std::vector<std::pair<uint64_t, uint32_t>> sorted(n);
    for (size_t i = 0; i < n; ++i) sorted[i] = {key_of(cell_of(d.pos[i])), uint32_t(i)};
    std::sort(sorted.begin(), sorted.end());
    std::vector<uint64_t> keys(n);
    std::vector<Eigen::Vector3d> spos(n);  // positions in key order: the scans read memory in order
    for (size_t k = 0; k < n; ++k) keys[k] = sorted[k].first, spos[k] = d.pos[sorted[k].second];

    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t i = range.begin(); i != range.end(); ++i) {
            const Eigen::Vector3d& xi = d.pos[i];
            const double h = kSearchRadii * d.radius[i];
            const Eigen::Vector3i c = cell_of(xi);
            double wsum = 0;
            int count = 0;
            Eigen::Vector3d mean = Eigen::Vector3d::Zero();
            Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // sum w x x^T, relative to xi
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const uint64_t first = key_of(c + Eigen::Vector3i(dx, dy, -1));
                    const uint64_t last = key_of(c + Eigen::Vector3i(dx, dy, 1));
                    const size_t begin = size_t(std::lower_bound(keys.begin(), keys.end(), first) - keys.begin());
                    for (size_t k = begin; k < n && keys[k] <= last; ++k) {
                        const Eigen::Vector3d rel = spos[k] - xi;
                        const double d2 = rel.squaredNorm();
                        if (d2 >= h * h) continue;
                        const double q = std::sqrt(d2) / h, w = 1 - q * q * q;
                        wsum += w;
                        mean += w * rel;
                        second += w * rel * rel.transpose();
                        if (sorted[k].second != i) ++count;
                    }
                }
            mean /= wsum;  // the drop itself has weight 1
            const double r = d.radius[i];
            DropKernel k;
            if (count < kMinNeighbours) {
                k = make_kernel(xi, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Constant(r));
            } else {
                const Eigen::Matrix3d cov = second / wsum - mean * mean.transpose();
                Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
                Eigen::Vector3d sd = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
                const double largest = sd.maxCoeff();
                if (!(largest > 0)) {
                    k = make_kernel(xi, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Constant(r));
                } else {
                    sd = sd.cwiseMax(largest / kMaxStretch);
                    // Same volume as the sphere of radius r: a b c = r^3.
                    const Eigen::Vector3d semi = r * sd / std::cbrt(sd.prod());
                    k = make_kernel(xi + kSmoothing * mean, eig.eigenvectors(), semi);
                }
            }
            k.velocity = d.vel[i];
            k.volume = d.volume[i];
            out[i] = k;
        }
    });
    // In cell order: drops rasterised together then lie close together.
    std::vector<DropKernel> ordered(n);
    for (size_t k = 0; k < n; ++k) ordered[k] = out[sorted[k].second];
    return ordered;
}

}  // namespace fountain::vdb
