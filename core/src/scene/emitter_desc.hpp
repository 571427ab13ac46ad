// Scene emitters: what an emitter entry of the scene says (shape, rate,
// speed, timing) and its parsing and checks.
#pragma once

#include "scene/schema.hpp"

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace fountain {

struct EmitterDesc {
    std::string name, module, shape;
    Eigen::Vector3d position = Eigen::Vector3d::Zero(), center = Eigen::Vector3d::Zero(),
                    normal = Eigen::Vector3d::UnitZ(), a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero(),
                    c = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
    double radius = 0, rate = 0, particle_mass = 0, speed_spread = 0, start = 0, stop = 0;
    double outlet_area = 0, density = 1000;  // outlet_area > 0: speed = rate / (density * area)
    YAML::Node node;
};

// The `emitters` section of `root` (defaults merged in place); throws
// SceneError at the offending key.
std::vector<EmitterDesc> parse_emitters(const std::string& file, YAML::Node root);

// The emitter schema, for docs and --list-plugins --json.
const Schema& emitter_schema();

}  // namespace fountain
