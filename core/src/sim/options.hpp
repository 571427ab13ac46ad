// How a simulation is loaded: plugins, seed, threads, --set overrides.
#pragma once

#include "geometry/mesh.hpp"

#include <fountain/plugin.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fountain {

struct Options {
    std::vector<std::string> plugin_paths;  // files or folders, before FOUNTAIN_PLUGIN_PATH
    std::optional<uint64_t> seed;           // overrides simulation.seed
    int threads = 0;                        // 0: TBB's default
    std::vector<std::string> overrides;     // "path.to.key=value" (value in YAML syntax)
    bool load_builtin_plugins = true;
    // Geometry built in code (tests, benchmarks), after the scene's own.
    std::vector<geometry::Mesh> meshes;
    // Module types from descriptors in this process (tests), registered by
    // type name next to the loaded plugins'.
    std::vector<const ftn_module_desc*> module_types;
    // The most particles the stores and the step's hand-overs may hold
    // together; 0: what half this machine's memory holds (tests lower it).
    double max_particles = 0;
};

}  // namespace fountain
