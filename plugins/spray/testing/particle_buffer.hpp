// Host-side particle storage for tests and benchmarks: the standard channels
// plus spray's own (age, diameter, drag_scale, breakup_age, white_water, at
// their defaults when added), handed to the module as an ftn_particles view, and the
// compaction the engine does after a step.
#pragma once

#include <fountain/plugin.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace fountain::spray::kit {

struct FateCounts {
    size_t drained = 0, culled = 0, other = 0;
};

class ParticleBuffer {
public:
    // Appends one particle with a fresh id; returns its index.
    size_t add(const Eigen::Vector3d& x, const Eigen::Vector3d& v, double mass);
    void reserve(size_t n);
    size_t size() const { return mass.size(); }

    // A view of all particles for one call; fate is zeroed (the host does that).
    ftn_particles* view();
    size_t fate_count() const { return fate_count_; }

    // Removes particles whose fate is set and returns how many of each.
    FateCounts remove_fated();

    Eigen::Vector3d x(size_t i) const { return {position[3 * i], position[3 * i + 1], position[3 * i + 2]}; }
    Eigen::Vector3d v(size_t i) const { return {velocity[3 * i], velocity[3 * i + 1], velocity[3 * i + 2]}; }

    std::vector<double> position, velocity, mass, position_prev, age;
    std::vector<double> diameter, drag_scale, breakup_age, white_water;  // spray's other channels
    std::vector<uint64_t> id;
    std::vector<uint32_t> fate;

private:
    uint64_t next_id_ = 1;
    size_t fate_count_ = 0;
    // The extra channels in spray's order, each with its default.
    std::vector<double>* extra(int k) {
        std::vector<double>* c[] = {&age, &diameter, &drag_scale, &breakup_age, &white_water};
        return c[k];
    }
    static constexpr int kChannels = 5;
    static constexpr double kDefaults[kChannels] = {0.0, 0.0, 1.0, 0.0, 0.0};
    void* channels_[kChannels] = {nullptr};
    ftn_particles view_{};
};

}  // namespace fountain::spray::kit
