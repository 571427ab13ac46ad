// A region of the x-y plane given in the scene as a list of points: two
// points are an axis-aligned box (two opposite corners), three or more a
// simple polygon (even-odd rule). Used for the mask and the drain.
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

    bool contains(double x, double y) const;
    bool is_box() const { return points_.size() == 2; }

private:
    std::vector<std::array<double, 2>> points_;
    double lo_[2]{}, hi_[2]{};
};

}  // namespace fountain::wave
