// The output views of a simulation's current frame.
#pragma once

#include "sim/simulation.hpp"
#include "snapshot.hpp"

namespace fountain {

output::Snapshot snapshot_of(const Simulation& sim);

// The scene's output settings for this build: the default preview is
// dropped when the build has no renderer (asking for it explicitly still
// fails with a clear error).
OutputSettings effective_output(const Simulation& sim);

}  // namespace fountain
