// The output views of a simulation's current frame.
#pragma once

#include "output/manifest.hpp"
#include "output/snapshot.hpp"
#include "sim/simulation.hpp"

namespace fountain {

// films = false leaves out the film fields (asking for one makes the film
// module work out its texel velocities, and a copy of it is the largest
// part of a frame's copy): for writers that do not read them.
output::Snapshot snapshot_of(const Simulation& sim, bool films = true);

// The run's clock and modules (with the capabilities each answers) for
// OUT/fountain.json; the run goes from the current frame to last_frame.
output::RunInfo run_info_of(const Simulation& sim, int last_frame);

// What this build's writers can do.
struct OutputSupport {
    bool preview = false, openvdb = false;
};
OutputSupport build_output_support();

// The scene's output settings for a build: the default preview is dropped
// when the build has no renderer (asking for it explicitly is refused by
// check_output_support).
OutputSettings effective_output(const Simulation& sim, OutputSupport support = build_output_support());

// Throws SceneError, located at the key, if the scene asks for an output
// the build cannot write (a preview without OSMesa, spray_vdb without
// OpenVDB): checked right after loading, before anything is written.
void check_output_support(const Simulation& sim, OutputSupport support = build_output_support());

}  // namespace fountain
