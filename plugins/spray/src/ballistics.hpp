// Free flight of one particle over a time span: gravity plus air drag.
//
// Drag model (per unit mass, so it does not depend on how an emitter splits
// water into particles):   a = g - c1 v - c2 |v| v
// with c1 = drag.linear [1/s] and c2 = drag.quadratic [1/m].
//
// Over one span the quadratic term is linearised at the span's start speed,
// c = c1 + c2 |v0|, and the linear ODE  v' = g - c v  is then solved exactly:
//   v(t) = v0 e^{-ct} + g t phi1(ct)
//   x(t) = x0 + v0 t phi1(ct) + g t^2 phi2(ct)
//   phi1(z) = (1 - e^{-z}) / z,  phi2(z) = (z - 1 + e^{-z}) / z^2.
// This is exact for linear drag, exact for gravity alone (c = 0 gives
// x0 + v0 t + g t^2 / 2), unconditionally stable (the velocity only decays
// towards the terminal velocity), and its fixed point is the exact terminal
// velocity of the quadratic model, g = c1 v + c2 |v| v.
//
// Wind: drag acts on the velocity relative to the air, a = g - c (v - w).
// For a steady wind w over the span, u = v - w obeys the same linear ODE,
// so the flight stays exact: v(t) = w + u0 e^{-ct} + g t phi1(ct),
// x(t) = x0 + w t + u0 t phi1(ct) + g t^2 phi2(ct). The drift velocity is
// the terminal velocity g / c shifted by the wind. Without drag (c = 0)
// the air has no effect.
#pragma once

#include <Eigen/Core>

#include <cmath>

namespace fountain::spray {

using Vec3 = Eigen::Vector3d;

struct Drag {
    double linear = 0.0;     // c1, 1/s
    double quadratic = 0.0;  // c2, 1/m
};

class Flight {
public:
    Flight(const Vec3& x0, const Vec3& v0, const Vec3& g, const Drag& drag, const Vec3& wind = Vec3::Zero())
        : x0_(x0), v0_(v0), g_(g), w_(wind),
          c_(drag.linear + (drag.quadratic != 0.0 ? drag.quadratic * (v0 - wind).norm() : 0.0)),
          windy_(c_ != 0.0 && !wind.isZero(0.0)) {
        if (windy_) v0_ = v0 - wind;  // the velocity relative to the air
    }

    Vec3 position(double t) const {
        if (c_ == 0.0) return x0_ + v0_ * t + g_ * (0.5 * t * t);
        const Phi f(c_ * t);
        if (windy_) return x0_ + w_ * t + v0_ * (t * f.phi1) + g_ * (t * t * f.phi2);
        return x0_ + v0_ * (t * f.phi1) + g_ * (t * t * f.phi2);
    }
    Vec3 velocity(double t) const {
        if (c_ == 0.0) return v0_ + g_ * t;
        const Phi f(c_ * t);
        if (windy_) return w_ + v0_ * f.decay + g_ * (t * f.phi1);
        return v0_ * f.decay + g_ * (t * f.phi1);
    }

private:
    // e^{-z}, phi1, phi2 for z >= 0, without cancellation near z = 0.
    struct Phi {
        double decay, phi1, phi2;
        explicit Phi(double z) {
            const double em = std::expm1(-z);
            decay = 1.0 + em;
            phi1 = z > 0.0 ? -em / z : 1.0;
            // z + expm1(-z) loses digits for small z: use the series there.
            phi2 = z < 1e-3 ? 0.5 - z / 6.0 + z * z / 24.0 - z * z * z / 120.0 : (z + em) / (z * z);
        }
    };

    Vec3 x0_, v0_, g_, w_;  // v0_: relative to the air when windy_
    double c_;
    bool windy_;
};

}  // namespace fountain::spray
