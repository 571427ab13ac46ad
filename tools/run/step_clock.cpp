#include "run/step_clock.hpp"

namespace fountain {

StepClock::StepClock(Simulation& sim) : sim_(sim) {
    for (Module* m : sim_.modules()) {
        order_.push_back(m);
        seconds_.emplace_back(m->name(), 0.0);
    }
    // Last among the script emitters, so the ones before it (Python's) count
    // as the host's work of the step.
    emitter_index_ = sim_.script_emitters.size();
    sim_.script_emitters.push_back([this](Simulation&, double) { mark_ = Clock::now(); });
    previous_on_module_step_ = sim_.on_module_step;
    sim_.on_module_step = [this](Simulation& s, Module& m) {
        mark_module(m);
        if (previous_on_module_step_) previous_on_module_step_(s, m);
    };
}

StepClock::~StepClock() {
    sim_.script_emitters.erase(sim_.script_emitters.begin() + static_cast<std::ptrdiff_t>(emitter_index_));
    sim_.on_module_step = previous_on_module_step_;
}

void StepClock::mark_module(const Module& m) {
    const Clock::time_point now = Clock::now();
    for (size_t i = 0; i < order_.size(); ++i)
        if (order_[i] == &m) seconds_[i].second += std::chrono::duration<double>(now - mark_).count();
    mark_ = now;
}

void StepClock::step_frame() {
    const Clock::time_point start = Clock::now();
    double before = 0;
    for (const auto& [_, s] : seconds_) before += s;
    sim_.step_frame();
    double after = 0;
    for (const auto& [_, s] : seconds_) after += s;
    host_ += std::chrono::duration<double>(Clock::now() - start).count() - (after - before);
}

}  // namespace fountain
