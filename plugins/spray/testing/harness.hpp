// The spray module driven through its C descriptor, the way the engine does:
// defaults merged, create, insert new particles, step, compact.
#pragma once

#include "fake_host.hpp"
#include "particle_buffer.hpp"

#include <fountain/plugin.h>

#include <string>
#include <vector>

namespace fountain::spray::kit {

class Harness {
public:
    Harness();
    ~Harness();
    Harness(const Harness&) = delete;
    Harness& operator=(const Harness&) = delete;

    // Settings used by create() and step(); change them before create().
    double dt = 0.01;
    Eigen::Vector3d gravity{0, 0, -9.81};
    Eigen::Vector3d bounds_min{-100, -100, -100}, bounds_max{100, 100, 100};
    std::vector<std::string> handover;
    ftn_wind wind{};  // the scene's wind (still air)

    FakeHost host;
    ParticleBuffer particles;
    const ftn_module_desc* desc = nullptr;
    void* instance = nullptr;
    std::string error;  // message of the last failed call
    double time = 0.0;
    uint64_t step_index = 0;

    ftn_status create();
    // Adds particles and calls insert() for them (origin: emitter "test").
    ftn_status emit(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& v,
                    const std::vector<double>& m);
    // One step; the fates stay set until compact().
    ftn_status step();
    FateCounts compact() { return particles.remove_fated(); }
    // step() + compact() n times, summing the fates; stops at an error.
    ftn_status run(int steps, FateCounts* total = nullptr);

private:
    char err_[1024] = {0};
};

}  // namespace fountain::spray::kit
