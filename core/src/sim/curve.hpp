// A value that is a constant or follows keyframes over time (a pump
// program): evaluated at a time and integrated exactly over an interval,
// so an emitter owes exactly the curve's integral.
#pragma once

#include <string>
#include <vector>

namespace fountain {

class Curve {
public:
    enum class Interpolation { Step, Linear, Smooth };

    Curve() = default;
    Curve(double value) : value_(value) {}  // NOLINT: a number is a constant curve
    // times strictly increasing, values the same length (checked by the parser).
    Curve(std::vector<double> times, std::vector<double> values, Interpolation interpolation);

    bool constant() const { return times_.empty(); }
    double at(double t) const;
    // The exact integral over [t0, t1] (t0 <= t1).
    double integral(double t0, double t1) const;
    double max() const;
    double min() const;
    // The same curve times `factor` (a unit conversion).
    Curve scaled(double factor) const;

private:
    // The integral from the first key to t (values held before and after the keys).
    double integral_to(double t) const;
    // The interpolation weight between two keys and its integral over [0, u].
    double shape(double u) const;
    double shape_integral(double u) const;

    double value_ = 0.0;
    std::vector<double> times_, values_, prefix_;  // prefix_[i]: integral from times_[0] to times_[i]
    Interpolation interpolation_ = Interpolation::Linear;
};

}  // namespace fountain
