// Scene emitters: a mass flow (kg/s) turned into particles of a fixed
// mass, positioned on a point, disk, segment or triangle by counter-based
// random numbers, so a run is the same for any thread count.
#pragma once

#include "scene/scene.hpp"

#include <cstdint>
#include <vector>

namespace fountain {

struct EmittedBatch {
    std::vector<double> position, velocity, mass;  // 3n, 3n, n
    size_t size() const { return mass.size(); }
};

class Emitter {
public:
    Emitter(EmitterDesc desc, uint32_t index);
    const EmitterDesc& desc() const { return desc_; }
    // Particles due in [t, t + dt); ids first_id, first_id + 1, ... seed
    // the positions.
    void emit(double t, double dt, uint64_t seed, uint64_t first_id, EmittedBatch& out);
    // Exit speed: |velocity|, or rate / (density * outlet_area).
    double speed() const;
    // The mass owed between steps (all its state), for restarts.
    double due() const { return due_; }
    void set_due(double due) { due_ = due; }

private:
    EmitterDesc desc_;
    uint32_t index_;
    double due_ = 0.0;  // mass owed but not yet emitted, kg
};

}  // namespace fountain
