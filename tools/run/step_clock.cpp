#include "run/step_clock.hpp"

namespace fountain {

StepClock::StepClock(Simulation& sim) : sim_(sim) {
    for (Module* m : sim_.modules()) {
        order_.push_back(m);
        seconds_.emplace_back(m->name(), 0.0);
    }
    // The simulation's timing marks (not hooks that may read between steps,
    // so the steps of a frame still carry FTN_STEP_UNREAD): after the script
    // emitters, so they count as the host's work of the step, and after
    // each module.
    previous_on_mark_ = sim_.on_mark;
    sim_.on_mark = [this](const Module* m) {
        if (m) mark_module(*m);
        else mark_ = Clock::now();
        if (previous_on_mark_) previous_on_mark_(m);
    };
}

StepClock::~StepClock() { sim_.on_mark = previous_on_mark_; }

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
