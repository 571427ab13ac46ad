// Wet/dry texture (§2.6): res x res texels per triangle addressed by (u, v)
// as FTN_CAP_WETMAP lays them out. Every texel decays by exp(-rate dt) per
// step. Two layers: the visible map (a particle sets the texel it is on to
// 1) and the trail that lowers friction (a particle sets a texel to 1 when it
// moves out of it), so a particle never slides on its own wetness, only on
// what earlier water left behind.
#pragma once

#include <fountain/plugin.h>

#include <cstdint>
#include <vector>

namespace fountain::surface {

class WetMap {
public:
    WetMap(uint32_t triangle_count, uint32_t resolution, double drying_rate, double wet_friction_factor);

    uint32_t resolution() const { return res_; }
    uint32_t triangle_count() const { return tris_; }
    const std::vector<float>& texels() const { return texels_; }
    std::vector<float>& texels() { return texels_; }

    // Index of the texel holding (u, v) of triangle t; (u, v) in the closed triangle.
    uint32_t texel(uint32_t t, double u, double v) const {
        int a = int(u * res_), b = int(v * res_);
        a = a < 0 ? 0 : (a >= int(res_) ? int(res_) - 1 : a);
        b = b < 0 ? 0 : (b >= int(res_) ? int(res_) - 1 : b);
        if (a + b >= int(res_)) (a > b ? a : b) -= 1;  // on the diagonal: the used texel beside it
        return (t * res_ + uint32_t(b)) * res_ + uint32_t(a);
    }
    // Friction multiplier at a texel: 1 dry, wet_friction_factor on a full trail.
    double friction_factor(uint32_t texel) const { return 1.0 - (1.0 - wet_factor_) * double(trail_[texel]); }
    const std::vector<float>& trail() const { return trail_; }
    std::vector<float>& trail() { return trail_; }

    // One step of drying over all texels (parallel, independent texels).
    void dry(double dt);
    // Sets the listed texels of the visible map and of the trail wet;
    // FTN_NONE entries are skipped. Every write stores 1, so the result does
    // not depend on the order.
    void wet(const std::vector<uint32_t>& visible, const std::vector<uint32_t>& trail);

private:
    uint32_t tris_, res_;
    double rate_, wet_factor_;
    std::vector<float> texels_, trail_;
};

}  // namespace fountain::surface
