// A sum carried with its rounding (Neumaier's compensated summation): many
// small masses added to a large total (a long run's millions of drops, a
// pool's drain step after step) stay within a rounding or two of the exact
// total. A plain sum of equal masses drifts by one rounding a term, the same
// way each time: 1e7 drops of 0.2 g add up 1.8e-10 short, and the drift
// grows with the count, towards the mass ledger's 1e-9 in a long run.
// Header-only: the host and plugins share it.
#pragma once

#include <cmath>

namespace fountain {

struct RunningSum {
    double sum = 0, carry = 0;  // the total is sum + carry; both are state

    void add(double v) {
        const double t = sum + v;
        carry += std::abs(sum) >= std::abs(v) ? (sum - t) + v : (v - t) + sum;
        sum = t;
    }
    double value() const { return sum + carry; }
};

}  // namespace fountain
