// Times each module's step while it lives, through the simulation's timing
// marks (on_mark: once the script emitters have run, and after each
// module; a mark already set is kept and still called). A module's time
// runs from the previous mark in its step; the first module's includes the
// scene's emitters. Emits nothing, so the simulation's results are
// unchanged.
#pragma once

#include "sim/simulation.hpp"

#include <chrono>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace fountain {

class StepClock {
public:
    explicit StepClock(Simulation& sim);
    ~StepClock();  // takes its hooks out again
    StepClock(const StepClock&) = delete;
    StepClock& operator=(const StepClock&) = delete;

    // Steps one frame; its wall time goes to the modules and the host.
    void step_frame();
    // Seconds per module (in step order) and the rest of the steps.
    const std::vector<std::pair<std::string, double>>& modules() const { return seconds_; }
    double host() const { return host_; }

private:
    using Clock = std::chrono::steady_clock;
    void mark_module(const Module& m);

    Simulation& sim_;
    std::vector<const Module*> order_;
    std::vector<std::pair<std::string, double>> seconds_;
    double host_ = 0;
    Clock::time_point mark_{};
    std::function<void(const Module*)> previous_on_mark_;
};

}  // namespace fountain
