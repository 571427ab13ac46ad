#include "wet_map.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>

namespace fountain::surface {

WetMap::WetMap(uint32_t triangle_count, uint32_t resolution, double drying_rate, double wet_friction_factor)
    : tris_(triangle_count), res_(resolution), rate_(drying_rate), wet_factor_(wet_friction_factor),
      texels_(size_t(triangle_count) * resolution * resolution, 0.0f), trail_(texels_.size(), 0.0f) {}

namespace {

void scale(std::vector<float>& a, float keep) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, a.size(), 1 << 14), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) a[i] *= keep;
    });
}

void set_wet(std::vector<float>& a, const std::vector<uint32_t>& list) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, list.size(), 1 << 14), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i)
            if (list[i] != FTN_NONE) std::atomic_ref<float>(a[list[i]]).store(1.0f, std::memory_order_relaxed);
    });
}

}  // namespace

void WetMap::dry(double dt) {
    if (rate_ <= 0) return;
    const float keep = float(std::exp(-rate_ * dt));
    scale(texels_, keep);
    scale(trail_, keep);
}

void WetMap::wet(const std::vector<uint32_t>& visible, const std::vector<uint32_t>& trail) {
    set_wet(texels_, visible);
    set_wet(trail_, trail);
}

}  // namespace fountain::surface
