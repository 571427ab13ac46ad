// The scene file: parsed and validated core sections (simulation,
// geometry, emitters, transitions, output). Module sections are checked
// later against their plugin's schema.
#pragma once

#include "geometry/mesh.hpp"
#include "scene/emitter_desc.hpp"
#include "scene/output_settings.hpp"
#include "scene/schema.hpp"

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <vector>

namespace fountain {

struct GeometryDesc {
    std::string name, mesh_path;  // mesh_path resolved against the scene folder
    geometry::Transform transform;
    double restitution = 0.2, friction = 0.3, weld_tolerance = 1e-7;
    bool sink = false;
    YAML::Node node;  // for error locations
};

struct ModuleDesc {
    std::string name, type;
    YAML::Node config;  // the module's mapping (with "type")
};

struct TransitionDesc {
    std::string from, to, on;
    YAML::Node node;  // invalid for default wiring
};

struct SceneDesc {
    std::string file;  // as given, for messages
    std::string dir;   // folder for relative paths
    double dt = 1.0 / 240, frame_rate = 24, duration = 10;
    Eigen::Vector3d gravity{0, 0, -9.81};
    ftn_wind wind{};  // simulation.wind (wind_desc.hpp)
    uint64_t seed = 0;
    Eigen::Vector3d bounds_min{-100, -100, -100}, bounds_max{100, 100, 100};
    std::vector<GeometryDesc> geometry;
    std::vector<ModuleDesc> modules;
    std::vector<EmitterDesc> emitters;
    std::optional<std::vector<TransitionDesc>> transitions;  // none: default wiring
    OutputSettings output;
    bool has_output_section = false;
    YAML::Node root;
};

// Parse YAML text (throws SceneError with the location of a syntax error).
YAML::Node parse_yaml(const std::string& text, const std::string& file);
// The keys a scene's root mapping may have.
const std::vector<std::string>& scene_top_level_keys();
// Validate the core sections of `root` (defaults merged in place).
SceneDesc parse_scene(YAML::Node root, const std::string& file, const std::string& dir);

// The core's own schemas, for docs and --list-plugins --json.
const Schema& simulation_schema();
const Schema& geometry_schema();
const Schema& output_schema();

}  // namespace fountain
