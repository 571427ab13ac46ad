#include "spatial_order.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <functional>
#include <memory>
#include <utility>

namespace fountain::surface {

namespace {
constexpr size_t kBlock = 16384;  // particles per task; results do not depend on it
constexpr uint32_t kDigitBits = 11;

template <size_t S>
void gather(std::byte* to, const std::byte* from, const uint32_t* perm, size_t begin, size_t end) {
    for (size_t j = begin; j != end; ++j) std::memcpy(to + j * S, from + size_t(perm[j]) * S, S);
}
}  // namespace

double order_breaks(const uint32_t* triangle, size_t n) {
    if (n < 2) return 0.0;
    const size_t breaks = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(1, n, kBlock), size_t(0),
        [&](const tbb::blocked_range<size_t>& r, size_t acc) {
            for (size_t i = r.begin(); i != r.end(); ++i) acc += triangle[i] < triangle[i - 1];
            return acc;
        },
        std::plus<size_t>());
    return double(breaks) / double(n - 1);
}

std::vector<uint32_t> stable_order(const std::vector<uint32_t>& keys) {
    const size_t n = keys.size();
    std::vector<uint32_t> perm(n), next(n);
    for (size_t i = 0; i < n; ++i) perm[i] = uint32_t(i);
    const uint32_t top = keys.empty() ? 0 : *std::max_element(keys.begin(), keys.end());
    const uint32_t bits = uint32_t(std::bit_width(top));
    std::vector<size_t> count(size_t(1) << kDigitBits);
    for (uint32_t shift = 0; shift < bits; shift += kDigitBits) {
        const uint32_t mask = (1u << kDigitBits) - 1;
        std::fill(count.begin(), count.end(), 0);
        for (size_t i = 0; i < n; ++i) ++count[(keys[i] >> shift) & mask];
        size_t at = 0;
        for (size_t& c : count) at += std::exchange(c, at);
        for (size_t j = 0; j < n; ++j) {
            const uint32_t i = perm[j];
            next[count[(keys[i] >> shift) & mask]++] = i;
        }
        perm.swap(next);
    }
    return perm;
}

void permute_particles(const ftn_particles& p, const std::vector<size_t>& extra_strides, const uint32_t* perm) {
    const size_t n = p.count;
    struct Channel {
        void* data;
        size_t stride;
    };
    std::vector<Channel> all = {{p.position, 24}, {p.velocity, 24}, {p.mass, 8}, {p.id, 8}, {p.position_prev, 24}};
    for (uint32_t j = 0; j < p.channel_count; ++j) all.push_back({p.channels[j], extra_strides[j]});
    size_t widest = 0;
    for (const Channel& c : all) widest = std::max(widest, c.stride);
    std::unique_ptr<std::byte[]> scratch(new std::byte[n * widest]);
    for (const Channel& c : all) {
        if (!c.data) continue;
        const auto* from = static_cast<const std::byte*>(c.data);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kBlock), [&](const tbb::blocked_range<size_t>& r) {
            switch (c.stride) {  // a fixed size per element: an inlined move, not a call to memcpy
                case 4: gather<4>(scratch.get(), from, perm, r.begin(), r.end()); break;
                case 8: gather<8>(scratch.get(), from, perm, r.begin(), r.end()); break;
                case 16: gather<16>(scratch.get(), from, perm, r.begin(), r.end()); break;
                case 24: gather<24>(scratch.get(), from, perm, r.begin(), r.end()); break;
                default:
                    for (size_t j = r.begin(); j != r.end(); ++j)
                        std::memcpy(scratch.get() + j * c.stride, from + perm[j] * c.stride, c.stride);
            }
        });
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kBlock), [&](const tbb::blocked_range<size_t>& r) {
            std::memcpy(static_cast<std::byte*>(c.data) + r.begin() * c.stride, scratch.get() + r.begin() * c.stride,
                        r.size() * c.stride);
        });
    }
}

bool SpatialOrder::due(double breaks) {
    if (std::exchange(fresh_, false)) floor_ = breaks;
    owed_ += std::max(0.0, breaks - floor_);
    if (owed_ < kSortCost) return false;
    owed_ = 0;
    fresh_ = true;
    return true;
}

}  // namespace fountain::surface
