#include "sim/emitter.hpp"

#include <fountain/random.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace fountain {

Emitter::Emitter(EmitterDesc desc, uint32_t index) : desc_(std::move(desc)), index_(index) {}

double Emitter::speed() const {
    if (desc_.outlet_area > 0) return desc_.rate / (desc_.density * desc_.outlet_area);
    return desc_.velocity.norm();
}

void Emitter::emit(double t, double dt, uint64_t seed, uint64_t first_id, EmittedBatch& out) {
    out.position.clear();
    out.velocity.clear();
    out.mass.clear();
    double active = std::min(t + dt, desc_.stop) - std::max(t, desc_.start);
    if (active <= 0 || desc_.rate <= 0) return;
    due_ += desc_.rate * active;
    // The tiny tolerance keeps exact multiples (rate * dt = k * mass) from
    // slipping a particle to the next step through rounding.
    auto n = static_cast<size_t>(std::floor(due_ / desc_.particle_mass * (1 + 1e-12)));
    if (n == 0) return;
    due_ = std::max(0.0, due_ - static_cast<double>(n) * desc_.particle_mass);

    const uint64_t stream = 0xE417000000ull + index_;
    Eigen::Vector3d dir = desc_.velocity.norm() > 0 ? desc_.velocity.normalized() : Eigen::Vector3d::Zero();
    double base_speed = speed();
    // A basis of the disk's plane.
    Eigen::Vector3d nrm = desc_.normal.normalized();
    Eigen::Vector3d e1 = nrm.unitOrthogonal(), e2 = nrm.cross(e1);

    out.position.resize(3 * n);
    out.velocity.resize(3 * n);
    out.mass.assign(n, desc_.particle_mass);
    for (size_t i = 0; i < n; ++i) {
        uint64_t id = first_id + i;
        auto u = [&](uint64_t k) { return ftn_random_uniform(seed, stream, id, 0, k); };
        Eigen::Vector3d p;
        if (desc_.shape == "point") {
            p = desc_.position;
        } else if (desc_.shape == "disk") {
            double r = desc_.radius * std::sqrt(u(0)), phi = 2 * M_PI * u(1);
            p = desc_.center + r * (std::cos(phi) * e1 + std::sin(phi) * e2);
        } else if (desc_.shape == "segment") {
            p = desc_.a + u(0) * (desc_.b - desc_.a);
        } else {  // triangle: fold the unit square onto the triangle
            double a = u(0), b = u(1);
            if (a + b > 1) {
                a = 1 - a;
                b = 1 - b;
            }
            p = desc_.a + a * (desc_.b - desc_.a) + b * (desc_.c - desc_.a);
        }
        double s = base_speed * (1 + desc_.speed_spread * (2 * u(2) - 1));
        Eigen::Vector3d v = dir * s;
        for (int k = 0; k < 3; ++k) {
            out.position[3 * i + k] = p[k];
            out.velocity[3 * i + k] = v[k];
        }
    }
}

}  // namespace fountain
