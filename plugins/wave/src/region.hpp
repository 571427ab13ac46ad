// A region of the x-y plane: from a list of points, two points are an
// axis-aligned box (two opposite corners), three or more a simple polygon
// (even-odd rule); or a circle (centre, radius) or an annulus (centre,
// inner and outer radius) as exact primitives. Used for the mask and the
// drain; the mask's boundary also gives the rim's outward normal.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace fountain::wave {

class Region {
public:
    // Throws sdk::Error naming `what` for fewer than two points, non-finite
    // coordinates, an empty box or a polygon of zero area.
    Region(std::vector<std::array<double, 2>> points, const std::string& what);
    // A disk [cx, cy, r] (r > 0) or an annulus [cx, cy, r_inner, r_outer]
    // (0 <= r_inner < r_outer); throws sdk::Error naming `what` otherwise.
    static Region circle(const std::array<double, 3>& c, const std::string& what);
    static Region annulus(const std::array<double, 4>& c, const std::string& what);

    bool contains(double x, double y) const;
    bool is_box() const { return kind_ == Kind::box; }
    // Unit outward normal of the region's boundary nearest to (x, y).
    std::array<double, 2> outward_normal(double x, double y) const;

private:
    enum class Kind { box, polygon, annulus };
    Region() = default;
    Kind kind_ = Kind::polygon;
    std::vector<std::array<double, 2>> points_;
    double lo_[2]{}, hi_[2]{};
    double cx_ = 0, cy_ = 0, r_in_ = 0, r_out_ = 0;  // annulus (a disk: r_in = 0)
};

}  // namespace fountain::wave
