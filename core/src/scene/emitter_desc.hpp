// Scene emitters: what an emitter entry of the scene says (a shape or a
// nozzle, a flow that may follow a pump program, timing) and its parsing
// and checks.
#pragma once

#include "scene/schema.hpp"
#include "sim/curve.hpp"

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace fountain {

// A nozzle from a fountain builder's specification (docs/nozzles.md).
struct NozzleDesc {
    std::string type;  // jet | foam | fan | ring | bell | mist | weir
    Eigen::Vector3d direction = Eigen::Vector3d::UnitZ(), tilt_axis = Eigen::Vector3d::UnitY(),
                    sheet_normal = Eigen::Vector3d::UnitZ(), along = Eigen::Vector3d::UnitX();
    double area = 0;        // outlet area, m^2 (0 with a head: the head gives the speed)
    bool has_head = false;  // speed = cv sqrt(2 g head)
    Curve head, tilt;       // m, deg
    double cv = 0.97;
    double diameter = 0;       // jet, foam, mist, ring (each jet): outlet diameter, m
    double breakup_length = 0;  // jet, foam, ring: coherent column, m
    double drop_diameter = 0, rosin_rammler_n = 3;  // mean drop diameter, m; distribution shape
    double spread_deg = 0, drag_factor = 1;
    bool white_water = false;
    double angle_deg = 0;           // fan: opening angle
    int count = 0;                  // ring: jets
    double radius = 0;              // ring: circle; bell: disc
    double gap = 0, exit_angle_deg = 0;  // bell
    double length = 0, thickness = 0;    // weir: lip length; sheet thickness (0: critical depth)
    bool has_breakup = false;       // jet and ring: drag starts at the breakup
};

struct EmitterDesc {
    std::string name, module, shape;  // shape "nozzle" when `nozzle` is given
    std::string source;               // a pool to draw the water from; empty: new water
    Eigen::Vector3d position = Eigen::Vector3d::Zero(), center = Eigen::Vector3d::Zero(),
                    normal = Eigen::Vector3d::UnitZ(), a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero(),
                    c = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
    Curve rate;  // kg/s (a `flow` in L/min is converted)
    double radius = 0, particle_mass = 0, speed_spread = 0, start = 0, stop = 0;
    double outlet_area = 0, density = 1000;  // outlet_area > 0: speed = rate / (density * area)
    double gravity = 9.81;                   // |g|, m/s^2, for a nozzle's head
    NozzleDesc nozzle;
    YAML::Node node;
};

// The `emitters` section of `root` (defaults merged in place; the
// simulation section already checked); throws SceneError at the offending
// key.
std::vector<EmitterDesc> parse_emitters(const std::string& file, YAML::Node root);

// The most particles this machine's memory holds: about half of it, at the
// bytes a particle costs. One emitter may owe at most this many in a step,
// and all stores and hand-overs together hold at most this many.
double max_particles_in_memory();

// The emitter schema, for docs and --list-plugins --json.
const Schema& emitter_schema();

}  // namespace fountain
