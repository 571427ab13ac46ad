#include "scene/emitter_desc.hpp"

#include "scene/schema_entry.hpp"
#include "sim/simulation.hpp"

#include <fmt/format.h>

#include <cmath>

namespace fountain {

const Schema& emitter_schema() {
    static const Schema s({
        entry("module", FTN_TYPE_STRING, std::nullopt, "", "particle module fed"),
        entry("shape", FTN_TYPE_STRING, "point", "", "point | disk | segment | triangle"),
        optional(vec("position", 3, std::nullopt, "m", "point: the point")),
        elems("position"),
        optional(vec("center", 3, std::nullopt, "m", "disk: centre")),
        elems("center"),
        vec("normal", 3, "[0, 0, 1]", "", "disk: normal"),
        elems("normal"),
        ranged(optional(entry("radius", FTN_TYPE_NUMBER, std::nullopt, "m", "disk: radius")), 0, kHuge),
        optional(vec("a", 3, std::nullopt, "m", "segment/triangle: first corner")),
        elems("a"),
        optional(vec("b", 3, std::nullopt, "m", "segment/triangle: second corner")),
        elems("b"),
        optional(vec("c", 3, std::nullopt, "m", "triangle: third corner")),
        elems("c"),
        ranged(entry("rate", FTN_TYPE_NUMBER, std::nullopt, "kg/s", "mass flow"), 0, kHuge),
        ranged(entry("particle_mass", FTN_TYPE_NUMBER, std::nullopt, "kg", "mass of one particle"), 1e-15, kHuge),
        vec("velocity", 3, "[0, 0, 0]", "m/s", "initial velocity (its direction, if outlet_area is set)"),
        elems("velocity"),
        ranged(entry("speed_spread", FTN_TYPE_NUMBER, "0", "", "relative spread: speed x uniform[1-s, 1+s]"), 0, 1),
        ranged(entry("start", FTN_TYPE_NUMBER, "0", "s", "emission starts"), 0, kHuge),
        ranged(entry("stop", FTN_TYPE_NUMBER, ".inf", "s", "emission stops"), 0, INFINITY),
        ranged(entry("outlet_area", FTN_TYPE_NUMBER, "0", "m^2",
                     "if > 0: exit speed = rate / (density * outlet_area) along velocity"),
               0, kHuge),
        ranged(entry("density", FTN_TYPE_NUMBER, "1000", "kg/m^3", "water density for outlet_area"), 1e-3, 1e6),
    });
    return s;
}

std::vector<EmitterDesc> parse_emitters(const std::string& f, YAML::Node root) {
    std::vector<EmitterDesc> out;
    YAML::Node e = root["emitters"];
    if (!e.IsDefined() || e.IsNull()) return out;
    if (!e.IsMap()) fail_at(f, e, "emitters must be a mapping of name -> {module, shape, ...}");
    for (auto it = e.begin(); it != e.end(); ++it) {
        EmitterDesc d;
        d.name = it->first.Scalar();
        YAML::Node n = it->second;
        std::string where = "emitters." + d.name;
        emitter_schema().validate(n, f, where);
        require_finite(f, n["position"], where);
        for (const char* k : {"center", "normal", "a", "b", "c", "velocity"}) require_finite(f, n[k], where + "." + k);
        d.module = as_string(f, n["module"], where + ".module");
        d.shape = as_string(f, n["shape"], where + ".shape");
        auto need = [&](const char* key) {
            if (!n[key].IsDefined() || n[key].IsNull())
                fail_at(f, n, fmt::format("{}: shape '{}' needs '{}'", where, d.shape, key));
        };
        if (d.shape == "point") {
            need("position");
            d.position = vec3(f, n["position"], "position");
        } else if (d.shape == "disk") {
            need("center");
            need("radius");
            d.center = vec3(f, n["center"], "center");
            d.normal = vec3(f, n["normal"], "normal");
            d.radius = as_number(f, n["radius"], "radius");
            if (d.normal.norm() < 1e-12) fail_at(f, n["normal"], where + ".normal: must not be zero");
        } else if (d.shape == "segment" || d.shape == "triangle") {
            need("a");
            need("b");
            d.a = vec3(f, n["a"], "a");
            d.b = vec3(f, n["b"], "b");
            if (d.shape == "triangle") {
                need("c");
                d.c = vec3(f, n["c"], "c");
            }
        } else {
            fail_at(f, n["shape"], fmt::format("{}.shape: unknown shape '{}' (use point, disk, segment or triangle)",
                                               where, d.shape));
        }
        d.rate = as_number(f, n["rate"], "rate");
        d.particle_mass = as_number(f, n["particle_mass"], "particle_mass");
        d.velocity = vec3(f, n["velocity"], "velocity");
        d.speed_spread = as_number(f, n["speed_spread"], "speed_spread");
        d.start = as_number(f, n["start"], "start");
        d.stop = as_number(f, n["stop"], "stop");
        if (d.stop < d.start) fail_at(f, n["stop"], where + ".stop: must not be before start");
        d.outlet_area = as_number(f, n["outlet_area"], "outlet_area");
        d.density = as_number(f, n["density"], "density");
        if (d.outlet_area > 0 && d.velocity.norm() < 1e-12)
            fail_at(f, n["velocity"], where + ".velocity: with outlet_area it gives the direction and must not be zero");
        d.node = n;
        out.push_back(std::move(d));
    }
    return out;
}

}  // namespace fountain
