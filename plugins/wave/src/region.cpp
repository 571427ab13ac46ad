#include "region.hpp"

#include <fountain/module.hpp>

#include <algorithm>
#include <cmath>

namespace fountain::wave {

Region::Region(std::vector<std::array<double, 2>> points, const std::string& what) : points_(std::move(points)) {
    if (points_.size() < 2)
        throw sdk::Error(what + ": a region needs two corners (a box) or at least three points (a polygon), got " +
                         std::to_string(points_.size()));
    for (const auto& p : points_)
        if (!std::isfinite(p[0]) || !std::isfinite(p[1])) throw sdk::Error(what + ": a point is not a finite number");
    if (is_box()) {
        for (int k = 0; k < 2; ++k) {
            lo_[k] = std::min(points_[0][k], points_[1][k]);
            hi_[k] = std::max(points_[0][k], points_[1][k]);
        }
        if (!(hi_[0] > lo_[0] && hi_[1] > lo_[1]))
            throw sdk::Error(what + ": the box's two corners must differ in both x and y");
        return;
    }
    double area2 = 0;  // shoelace formula, twice the signed area
    for (size_t i = 0, n = points_.size(); i < n; ++i) {
        const auto& a = points_[i];
        const auto& b = points_[(i + 1) % n];
        area2 += a[0] * b[1] - b[0] * a[1];
    }
    if (std::abs(area2) <= 0) throw sdk::Error(what + ": the polygon has zero area (all points on a line?)");
}

bool Region::contains(double x, double y) const {
    if (is_box()) return x >= lo_[0] && x < hi_[0] && y >= lo_[1] && y < hi_[1];
    // Crossing number: count edges crossed by a ray towards +x.
    bool inside = false;
    for (size_t i = 0, n = points_.size(), j = n - 1; i < n; j = i++) {
        const auto& a = points_[i];
        const auto& b = points_[j];
        if ((a[1] > y) != (b[1] > y) && x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0]) inside = !inside;
    }
    return inside;
}

}  // namespace fountain::wave
