// Scene emitters: a mass flow (kg/s, constant or a pump program) turned
// into particles of a fixed mass, placed on a point, disk, segment or
// triangle, or leaving a nozzle (docs/nozzles.md), by counter-based random
// numbers, so a run is the same for any thread count.
#pragma once

#include "scene/emitter_desc.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <vector>

namespace fountain {

struct EmittedBatch {
    std::vector<double> position, velocity, mass;  // 3n, 3n, n
    // Nozzles only (else empty): per particle, for the target's channels of
    // these names (docs/nozzles.md): drop diameter (m), drag factor, age at
    // which the jet breaks up (s), white water (0 or 1).
    std::vector<double> diameter, drag_scale, breakup_age, white_water;
    size_t size() const { return mass.size(); }
    void clear();
};

class Emitter {
public:
    Emitter(EmitterDesc desc, uint32_t index);
    const EmitterDesc& desc() const { return desc_; }
    // Particles due in [t, t + dt): the rate's exact integral over the
    // active part of the step, less what earlier steps emitted. Ids
    // first_id, first_id + 1, ... seed the positions.
    // With `draw` (a recirculating emitter, `source`): draw(kg) takes the
    // mass due from the pool and returns what it got; only that is emitted
    // (whole particles, the last one holding the remainder) and the rest
    // stays owed.
    void emit(double t, double dt, uint64_t seed, uint64_t first_id, EmittedBatch& out,
              const std::function<double(double)>& draw = {});
    // Exit speed at a rate (kg/s) and time: a shape's |velocity|, or
    // rate / (density * outlet area), or cv sqrt(2 g head).
    double speed(double rate, double t) const;
    double speed() const { return speed(desc_.rate.at(0), 0); }
    // The mass owed between steps (all its state), for restarts.
    double due() const { return due_; }
    void set_due(double due) { due_ = due; }

private:
    void place_shape(size_t n, double rate, uint64_t seed, uint64_t first_id, EmittedBatch& out) const;
    void place_nozzle(size_t n, double rate, double t, uint64_t seed, uint64_t first_id, EmittedBatch& out) const;

    EmitterDesc desc_;
    uint32_t index_;
    double due_ = 0.0;  // mass owed but not yet emitted, kg
};

}  // namespace fountain
