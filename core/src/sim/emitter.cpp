#include "sim/emitter.hpp"

#include <fountain/random.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace fountain {

namespace {

constexpr double kDeg = M_PI / 180.0;

void put(std::vector<double>& a, size_t i, const Eigen::Vector3d& v) {
    a[3 * i] = v[0], a[3 * i + 1] = v[1], a[3 * i + 2] = v[2];
}

// A direction within `half_angle` (rad) of the unit vector `d`, uniform in
// solid angle, from two uniforms.
Eigen::Vector3d in_cone(const Eigen::Vector3d& d, double half_angle, double u1, double u2) {
    if (half_angle <= 0) return d;
    const double c = 1 - u1 * (1 - std::cos(half_angle)), s = std::sqrt(std::max(0.0, 1 - c * c));
    const Eigen::Vector3d e1 = d.unitOrthogonal(), e2 = d.cross(e1);
    return c * d + s * (std::cos(2 * M_PI * u2) * e1 + std::sin(2 * M_PI * u2) * e2);
}

}  // namespace

void EmittedBatch::clear() {
    position.clear(), velocity.clear(), mass.clear();
    diameter.clear(), drag_scale.clear(), breakup_age.clear(), white_water.clear();
}

Emitter::Emitter(EmitterDesc desc, uint32_t index) : desc_(std::move(desc)), index_(index) {}

double Emitter::speed(double rate, double t) const {
    const NozzleDesc& z = desc_.nozzle;
    if (desc_.shape != "nozzle") {
        if (desc_.outlet_area > 0) return rate / (desc_.density * desc_.outlet_area);
        return desc_.velocity.norm();
    }
    if (z.has_head) return z.cv * std::sqrt(2 * desc_.gravity * std::max(0.0, z.head.at(t)));
    if (z.type == "weir" && z.thickness <= 0)  // critical flow over the lip: v = (g q)^(1/3)
        return std::cbrt(desc_.gravity * rate / (desc_.density * z.length));
    return rate / (desc_.density * z.area);
}

void Emitter::emit(double t, double dt, uint64_t seed, uint64_t first_id, EmittedBatch& out,
                   const std::function<double(double)>& draw) {
    out.clear();
    const double t0 = std::max(t, desc_.start), t1 = std::min(t + dt, desc_.stop);
    if (!(t1 > t0)) return;
    const double mass = desc_.rate.integral(t0, t1);
    if (!(mass > 0)) return;
    due_ += mass;
    // The tiny tolerance keeps exact multiples (rate * dt = k * mass) from
    // slipping a particle to the next step through rounding.
    auto n = static_cast<size_t>(std::floor(due_ / desc_.particle_mass * (1 + 1e-12)));
    if (n == 0) return;
    const double asked = static_cast<double>(n) * desc_.particle_mass;
    due_ = std::max(0.0, due_ - asked);
    out.mass.assign(n, desc_.particle_mass);
    if (draw) {  // only what the pool gave: whole particles, then the remainder
        const double got = std::max(0.0, draw(asked));
        due_ += std::max(0.0, asked - got);
        const auto whole = static_cast<size_t>(std::floor(got / desc_.particle_mass * (1 + 1e-12)));
        out.mass.assign(std::min(whole, n), desc_.particle_mass);
        const double rest = got - static_cast<double>(out.mass.size()) * desc_.particle_mass;
        // A rounding's difference goes into the last particle, a real
        // shortfall's remainder is a particle of its own.
        if (!out.mass.empty() && std::abs(rest) <= 1e-9 * desc_.particle_mass) out.mass.back() += rest;
        else if (rest > 0) out.mass.push_back(rest);
        n = out.mass.size();
        if (n == 0) return;
    }
    out.position.resize(3 * n);
    out.velocity.resize(3 * n);
    const double rate = mass / (t1 - t0);  // the step's mean rate gives the speed
    if (desc_.shape == "nozzle") place_nozzle(n, rate, 0.5 * (t0 + t1), seed, first_id, out);
    else place_shape(n, rate, seed, first_id, out);
}

void Emitter::place_shape(size_t n, double rate, uint64_t seed, uint64_t first_id, EmittedBatch& out) const {
    const uint64_t stream = 0xE417000000ull + index_;
    Eigen::Vector3d dir = desc_.velocity.norm() > 0 ? desc_.velocity.normalized() : Eigen::Vector3d::Zero();
    const double base_speed = speed(rate, 0);
    // A basis of the disk's plane.
    Eigen::Vector3d nrm = desc_.normal.normalized();
    Eigen::Vector3d e1 = nrm.unitOrthogonal(), e2 = nrm.cross(e1);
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
        put(out.position, i, p);
        put(out.velocity, i, dir * s);
    }
}

// Random keys per particle: 0, 1 position; 2 speed; 3, 4 cone; 5 drop size;
// 6 the angle of a fan, ring or bell.
void Emitter::place_nozzle(size_t n, double rate, double t, uint64_t seed, uint64_t first_id,
                           EmittedBatch& out) const {
    const NozzleDesc& z = desc_.nozzle;
    const uint64_t stream = 0xE417000000ull + index_;
    const double v = speed(rate, t);
    const double tilt = z.tilt.at(t) * kDeg;
    // The aimed direction: `direction` turned by the tilt about tilt_axis
    // (a ring tilts each jet towards the outside instead).
    Eigen::Vector3d dir = z.direction;
    if (z.type != "ring" && tilt != 0) dir = Eigen::AngleAxisd(tilt, z.tilt_axis) * dir;
    const Eigen::Vector3d e1 = z.direction.unitOrthogonal(), e2 = z.direction.cross(e1);  // the outlet's plane
    // Rosin-Rammler: F(d) = 1 - exp(-(d / X)^n), mean X Gamma(1 + 1/n).
    const double x_rr = z.drop_diameter / std::tgamma(1 + 1 / z.rosin_rammler_n);
    const double breakup = z.has_breakup && v > 0 ? z.breakup_length / v : 0.0;
    for (auto* a : {&out.diameter, &out.drag_scale, &out.breakup_age, &out.white_water}) a->resize(n);
    for (size_t i = 0; i < n; ++i) {
        const uint64_t id = first_id + i;
        auto u = [&](uint64_t k) { return ftn_random_uniform(seed, stream, id, 0, k); };
        const double r_disk = 0.5 * z.diameter * std::sqrt(u(0)), phi_disk = 2 * M_PI * u(1);
        const Eigen::Vector3d on_disk = r_disk * (std::cos(phi_disk) * e1 + std::sin(phi_disk) * e2);
        Eigen::Vector3d p = desc_.position, d = dir;
        if (z.type == "fan") {  // a flat sheet: the angle spread evenly over the opening
            const Eigen::Vector3d b = z.sheet_normal.cross(dir).normalized();
            const double a = (u(6) - 0.5) * z.angle_deg * kDeg;
            d = std::cos(a) * dir + std::sin(a) * b;
            p += on_disk;
        } else if (z.type == "ring") {  // jet k of N on the circle, by id: the counts stay N-fold even
            const uint64_t k = id % uint64_t(z.count);
            const double a = 2 * M_PI * double(k) / z.count;
            const Eigen::Vector3d radial = std::cos(a) * e1 + std::sin(a) * e2;
            const double r_jet = 0.5 * z.diameter * std::sqrt(u(0)), phi_jet = 2 * M_PI * u(1);
            p += z.radius * radial + r_jet * (std::cos(phi_jet) * e1 + std::sin(phi_jet) * e2);
            d = std::cos(tilt) * z.direction + std::sin(tilt) * radial;
        } else if (z.type == "bell") {  // the gap's rim, at the exit angle above the disc's plane
            const double a = 2 * M_PI * u(6), x = z.exit_angle_deg * kDeg;
            const Eigen::Vector3d radial = std::cos(a) * e1 + std::sin(a) * e2;
            const Eigen::Vector3d across = -std::sin(x) * radial + std::cos(x) * z.direction;
            d = std::cos(x) * radial + std::sin(x) * z.direction;
            p += z.radius * radial + (u(0) - 0.5) * z.gap * across;
        } else if (z.type == "weir") {  // along the lip
            p += (u(0) - 0.5) * z.length * z.along;
        } else {  // jet, foam, mist: the outlet disc
            p += on_disk;
        }
        d = in_cone(d, z.spread_deg * kDeg, u(3), u(4));
        const double s = v * (1 + desc_.speed_spread * (2 * u(2) - 1));
        put(out.position, i, p);
        put(out.velocity, i, s * d);
        // Drops: Rosin-Rammler by inversion, kept within [0.1, 5] times the
        // mean; drag per unit mass goes as 1 / d (quadratic drag). A nozzle
        // without a size (a head of zero) has no drop size either.
        const double dd = z.drop_diameter > 0
                              ? std::clamp(x_rr * std::pow(-std::log1p(-u(5)), 1 / z.rosin_rammler_n),
                                           0.1 * z.drop_diameter, 5 * z.drop_diameter)
                              : 0.0;
        out.diameter[i] = dd;
        out.drag_scale[i] = dd > 0 ? z.drag_factor * z.drop_diameter / dd : z.drag_factor;
        out.breakup_age[i] = breakup;
        out.white_water[i] = z.white_water ? 1.0 : 0.0;
    }
}

}  // namespace fountain
