// The output views of a simulation's current frame.
#pragma once

#include "sim/simulation.hpp"
#include "snapshot.hpp"

namespace fountain {

output::Snapshot snapshot_of(const Simulation& sim);

}  // namespace fountain
