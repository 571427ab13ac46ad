// Wet/dry texture (§2.6): res x res texels per triangle addressed by (u, v)
// as FTN_CAP_WETMAP lays them out. Particles set their texel to 1, every
// texel decays by exp(-rate dt) per step, and friction is scaled down on
// wet texels.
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
    // Friction multiplier at a texel: 1 dry, wet_friction_factor fully wet.
    double friction_factor(uint32_t texel) const { return 1.0 - (1.0 - wet_factor_) * double(texels_[texel]); }

    // One step of drying over all texels (parallel, independent texels).
    void dry(double dt);
    // Sets the listed texels wet; FTN_NONE entries are skipped. Every write
    // stores 1, so the result does not depend on the order.
    void wet(const std::vector<uint32_t>& texels);

private:
    uint32_t tris_, res_;
    double rate_, wet_factor_;
    std::vector<float> texels_;
};

}  // namespace fountain::surface
