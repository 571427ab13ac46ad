#include "wet_map.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>

namespace fountain::surface {

WetMap::WetMap(uint32_t triangle_count, uint32_t resolution, double drying_rate, double wet_friction_factor,
               double saturation_flow, const std::vector<double>& triangle_areas)
    : tris_(triangle_count), res_(resolution), rate_(drying_rate), wet_factor_(wet_friction_factor),
      texels_(size_t(triangle_count) * resolution * resolution), trail_(texels_.size()),
      cells_(texel_cells(resolution)), live_(triangle_count, 0) {
    if (saturation_flow > 0 && triangle_areas.size() == triangle_count) {
        // A texel covers 2 A / res^2 of the triangle; its width is the root.
        trail_gain_.resize(triangle_count);
        for (uint32_t t = 0; t < triangle_count; ++t) {
            double width = std::sqrt(2.0 * triangle_areas[t]) / resolution;
            trail_gain_[t] = width > 0 ? rate_ / (saturation_flow * width) : 0.0;
        }
    }
}

namespace {

void set_wet(WetMap::Layer& a, const std::vector<uint32_t>& list, std::vector<uint8_t>& live, uint32_t per_triangle) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, list.size(), 1 << 14), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
            // Random texels: fetch a later one's line early.
            if (size_t j = i + 16; j < r.end() && list[j] != FTN_NONE) __builtin_prefetch(&a[list[j]], 1);
            if (list[i] == FTN_NONE) continue;
            std::atomic_ref<float>(a[list[i]]).store(1.0f, std::memory_order_relaxed);
            std::atomic_ref<uint8_t>(live[list[i] / per_triangle]).store(1, std::memory_order_relaxed);
        }
    });
}

}  // namespace

void WetMap::dry(double dt) {
    const bool marks = binary_trail();  // marked texels become 1 (then dry with the rest)
    if (rate_ <= 0 && !marks) return;
    const float keep = rate_ > 0 ? float(std::exp(-rate_ * dt)) : 1.0f;
    // Both layers in one pass (same products), the live triangles' texels only.
    const size_t per_triangle = size_t(res_) * res_;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tris_, 1024), [&](const tbb::blocked_range<size_t>& tr) {
        for (size_t t = tr.begin(); t != tr.end(); ++t) {
            if (!live_[t]) continue;
            const size_t b = t * per_triangle, e = b + per_triangle;
            for (size_t i = b; i != e; ++i) texels_[i] *= keep;
            if (marks)
                for (size_t i = b; i != e; ++i) trail_[i] = (std::signbit(trail_[i]) ? 1.0f : trail_[i]) * keep;
            else
                for (size_t i = b; i != e; ++i) trail_[i] *= keep;
        }
    });
}

void WetMap::wet(const std::vector<uint32_t>& visible, const std::vector<uint32_t>& trail, const double* mass) {
    const uint32_t per_triangle = res_ * res_;
    set_wet(texels_, visible, live_, per_triangle);
    if (trail_gain_.empty()) {
        set_wet(trail_, trail, live_, per_triangle);
        return;
    }
    // Sequential: float sums in a fixed order; only particles that changed
    // texel this step are listed, so this is a small part of the step.
    for (size_t i = 0; i < trail.size(); ++i) {
        uint32_t k = trail[i];
        if (k == FTN_NONE) continue;
        live_[k / per_triangle] = 1;
        float& w = trail_[k];
        w = std::min(4.0f, w + float(mass[i] * trail_gain_[k / per_triangle]));  // bounded: dries back in time
    }
}

void WetMap::refresh_live() {
    const size_t per_triangle = size_t(res_) * res_;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tris_, 1024), [&](const tbb::blocked_range<size_t>& tr) {
        for (size_t t = tr.begin(); t != tr.end(); ++t) {
            uint8_t any = 0;
            // Bits, not values: a marked -0 in the trail counts as written.
            for (size_t i = t * per_triangle; i != (t + 1) * per_triangle; ++i)
                any |= uint8_t(std::bit_cast<uint32_t>(texels_[i]) != 0 || std::bit_cast<uint32_t>(trail_[i]) != 0);
            live_[t] = any;
        }
    });
}

}  // namespace fountain::surface
