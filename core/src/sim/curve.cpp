#include "sim/curve.hpp"

#include <algorithm>
#include <cmath>

namespace fountain {

Curve::Curve(std::vector<double> times, std::vector<double> values, Interpolation interpolation)
    : times_(std::move(times)), values_(std::move(values)), interpolation_(interpolation) {
    if (times_.size() == 1) {  // one key: a constant
        value_ = values_[0];
        times_.clear();
        values_.clear();
        return;
    }
    prefix_.assign(times_.size(), 0.0);
    for (size_t i = 1; i < times_.size(); ++i) {
        const double h = times_[i] - times_[i - 1];
        prefix_[i] = prefix_[i - 1] + h * (values_[i - 1] + (values_[i] - values_[i - 1]) * shape_integral(1.0));
    }
}

// Step holds the earlier key; Linear is u; Smooth is 3u^2 - 2u^3 (no
// overshoot between keys, zero slope at them, so a ramp has no kink).
double Curve::shape(double u) const {
    switch (interpolation_) {
        case Interpolation::Step: return 0.0;
        case Interpolation::Linear: return u;
        case Interpolation::Smooth: return u * u * (3.0 - 2.0 * u);
    }
    return u;
}

double Curve::shape_integral(double u) const {
    switch (interpolation_) {
        case Interpolation::Step: return 0.0;
        case Interpolation::Linear: return 0.5 * u * u;
        case Interpolation::Smooth: return u * u * u * (1.0 - 0.5 * u);
    }
    return 0.5 * u * u;
}

double Curve::at(double t) const {
    if (constant()) return value_;
    if (t <= times_.front()) return values_.front();
    if (t >= times_.back()) return values_.back();
    const size_t i = size_t(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
    const double u = (t - times_[i]) / (times_[i + 1] - times_[i]);
    return values_[i] + (values_[i + 1] - values_[i]) * shape(u);
}

double Curve::integral_to(double t) const {
    if (t <= times_.front()) return (t - times_.front()) * values_.front();
    if (t >= times_.back()) return prefix_.back() + (t - times_.back()) * values_.back();
    const size_t i = size_t(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
    const double h = times_[i + 1] - times_[i];
    const double u = (t - times_[i]) / h;
    return prefix_[i] + h * (values_[i] * u + (values_[i + 1] - values_[i]) * shape_integral(u));
}

double Curve::integral(double t0, double t1) const {
    if (constant()) return value_ * (t1 - t0);
    return integral_to(t1) - integral_to(t0);
}

double Curve::max() const { return constant() ? value_ : *std::max_element(values_.begin(), values_.end()); }
Curve Curve::scaled(double factor) const {
    Curve c = *this;
    c.value_ *= factor;
    for (double& v : c.values_) v *= factor;
    for (double& p : c.prefix_) p *= factor;
    return c;
}

double Curve::min() const { return constant() ? value_ : *std::min_element(values_.begin(), values_.end()); }

}  // namespace fountain
