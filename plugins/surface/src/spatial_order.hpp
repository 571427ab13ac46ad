// The film's particles kept in the order of their texel (triangle, then
// texel in it), so consecutive particles read the same triangle record and
// wet-map / field lines instead of random ones (docs/surface.md, "Speed").
// The order is restored when the disorder since the last sort has cost
// about what a sort costs; every particle keeps all its channels, only its
// index changes.
#pragma once

#include <fountain/module.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fountain::surface {

// Share of particles i > 0 whose triangle is below particle i - 1's: 0 when
// in order, about 1/2 for a random order. Integer counts: the same for any
// thread count.
double order_breaks(const uint32_t* triangle, size_t n);

// Puts every channel of the view in the order perm gives (new index j holds
// what index perm[j] held), channel by channel through one scratch buffer
// of n times the widest channel. extra_strides[j]: bytes per particle of
// extra channel j. The fates are not moved (the host zeroes them before
// step: call this before any is set).
void permute_particles(const ftn_particles& p, const std::vector<size_t>& extra_strides, const uint32_t* perm);

// The stable order of the keys (a least-significant-digit radix sort of
// 11-bit digits, as many as the largest key needs): perm[j] is the index of
// the j-th smallest key, equal keys in their index order.
std::vector<uint32_t> stable_order(const std::vector<uint32_t>& keys);

class SpatialOrder {
public:
    // What a sort costs, in steps of the extra time one break a particle
    // costs a step (measured with bench_surface: docs/surface.md, "Speed").
    static constexpr double kSortCost = 0.4;

    // Called at the start of each step with the share of order breaks;
    // says whether to sort now. A step's own motion breaks the order of
    // the particles that changed triangle, so the first step after a sort
    // sets the floor a sort cannot go below; the breaks above it, summed
    // over the steps since, are the time the disorder has cost, and when
    // they reach a sort's cost it sorts (a rent-or-buy rule: the disorder
    // paid for is at most the sorts' cost, whatever the rate of decay).
    bool due(double breaks);

    // What the rule has counted, for a saved state (a restarted run sorts
    // at the same steps, so its store's order is the same too).
    std::vector<double> saved() const { return {owed_, floor_, fresh_ ? 1.0 : 0.0}; }
    void restore(const std::vector<double>& s) { owed_ = s[0], floor_ = s[1], fresh_ = s[2] != 0; }

private:
    double owed_ = 0;
    double floor_ = 0;   // the breaks of the first step after the last sort
    bool fresh_ = false;  // this step is the first after a sort
};

}  // namespace fountain::surface
