// Wet/dry texture: res x res texels per triangle addressed by (u, v)
// as FTN_CAP_WETMAP lays them out. Every texel decays by exp(-rate dt) per
// step. Two layers: the visible map (a particle sets the texel it is on to
// 1) and the trail that lowers friction (fed when a particle moves out of a
// texel), so a particle never slides on its own wetness, only on what
// earlier water left behind.
//
// The trail measures how much water runs over a texel. With no saturation
// flow set, any passing particle sets it to 1 (a binary trail). With a
// saturation flow q_sat (kg/(m s), flow per unit width), each passing
// particle of mass m adds m * rate / (q_sat * l) for a texel of width l, so
// under a steady flow q per width the trail settles at q / q_sat: a thin
// film (low flow) stays nearly as rough as dry stone, a thick one (high
// flow) runs on a fully wet texel. That is what lets the flow rate decide
// whether the film glides or shoots off an edge, although particles never
// interact directly.
#pragma once

#include "texel_index.hpp"

#include <fountain/huge_pages.hpp>

#include <fountain/plugin.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

namespace fountain::surface {

class WetMap {
public:
    using Layer = std::vector<float, sdk::ZeroedPageAllocator<float>>;

    // triangle_areas (m^2, one per triangle) and saturation_flow are needed
    // only for the flow-based trail (saturation_flow > 0).
    WetMap(uint32_t triangle_count, uint32_t resolution, double drying_rate, double wet_friction_factor,
           double saturation_flow = 0, const std::vector<double>& triangle_areas = {});

    uint32_t resolution() const { return res_; }
    uint32_t triangle_count() const { return tris_; }
    const Layer& texels() const { return texels_; }
    Layer& texels() { return texels_; }

    // Index of the texel holding (u, v) of triangle t; (u, v) in the closed triangle.
    uint32_t texel(uint32_t t, double u, double v) const { return texel_index(res_, t, u, v); }
    uint32_t texel(uint32_t t, double u, double v, uint32_t& column, uint32_t& row) const {
        return texel_index(res_, t, u, v, column, row);
    }
    // The same by table, for the step's loop (texel_index.hpp; valid while
    // the map lives).
    TexelLookup lookup() const { return TexelLookup{cells_.data(), double(res_), res_ + 1, res_ * res_}; }
    // Friction multiplier at a texel: 1 dry, wet_friction_factor on a full trail.
    // The magnitude: a binary trail's mark (mark_trail) is its sign bit.
    double friction_factor(uint32_t texel) const { return friction_of_trail(trail_at(texel), wet_factor_); }
    // The same in two parts (the step reads the trail a particle at a time
    // and works out the factors a batch at a time, on vector lanes).
    float trail_at(uint32_t texel) const {
        float t;
        __atomic_load(&trail_[texel], &t, __ATOMIC_RELAXED);  // may be marked meanwhile
        return t;
    }
    double wet_friction_factor() const { return wet_factor_; }
    // min(|t|, 1) as the bits' integer min (the floats' order for |t|; a
    // NaN's bits lie above 1's, so it gives 1, as |t| < 1 ? |t| : 1 does):
    // no branch, so the step's lanes loop is vectorised.
    static double friction_of_trail(float t, double wet_factor) {
        const uint32_t w = std::min(std::bit_cast<uint32_t>(t) & 0x7fffffffu, std::bit_cast<uint32_t>(1.0f));
        return 1.0 - (1.0 - wet_factor) * double(std::bit_cast<float>(w));
    }
    // Binary trail (no saturation flow): the step marks the texels particles
    // left by setting the trail's sign bit, which readers ignore, so every
    // reader sees the value from before the step whatever the order of the
    // threads; the next dry() turns marks into 1 (as wet() would have). All
    // markers of a texel store the same bits.
    bool binary_trail() const { return trail_gain_.empty(); }
    // `tri`: the triangle holding the texel (saves a division per call).
    void mark_trail(uint32_t texel, uint32_t tri) {
        std::atomic_ref<float> t(trail_[texel]);
        t.store(-std::fabs(t.load(std::memory_order_relaxed)), std::memory_order_relaxed);
        touch_triangle(tri);
    }
    const Layer& trail() const { return trail_; }
    Layer& trail() { return trail_; }

    // Sets one texel (of triangle `tri`) of the visible map wet (safe from
    // several threads: all writers store 1).
    void set_visible(uint32_t texel, uint32_t tri) {
        std::atomic_ref<float>(texels_[texel]).store(1.0f, std::memory_order_relaxed);
        touch_triangle(tri);
    }
    // One step of drying over all texels (parallel, independent texels);
    // resolves the trail marks of the last step first.
    void dry(double dt);
    // Sets the listed texels of the visible map wet and feeds the trail
    // texels (trail[i] left by a particle of mass[i]); FTN_NONE entries are
    // skipped. Binary writes store 1 and flow sums run in index order, so
    // the result does not depend on the thread count.
    void wet(const std::vector<uint32_t>& visible, const std::vector<uint32_t>& trail, const double* mass);
    // After the layers were written from outside (a resumed state): finds
    // the triangles with a nonzero texel again.
    void refresh_live();

private:
    uint32_t tris_, res_;
    double rate_, wet_factor_;
    Layer texels_, trail_;
    std::vector<TexelCell> cells_;  // lookup()'s table
    std::vector<double> trail_gain_;  // per triangle: trail added per kg; empty: binary
    // Per triangle: some texel of it was written. The others hold +0 in
    // both layers, which drying leaves as they are, so dry() skips them and
    // a step costs what the water touched, not the whole mesh.
    std::vector<uint8_t> live_;

    void touch_triangle(uint32_t tri) { std::atomic_ref<uint8_t>(live_[tri]).store(1, std::memory_order_relaxed); }
};

}  // namespace fountain::surface
