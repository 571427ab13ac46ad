#include "scene/emitter_desc.hpp"

#include "scene/schema_entry.hpp"
#include "sim/errors.hpp"

#include <fountain/module.hpp>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace fountain {

using sdk::Param;

namespace {

constexpr double kMaxRate = 1e20;  // kg/s: beyond any pump, and where sums of doubles stop being exact ledgers
constexpr double kSurfaceTension = 0.0728;  // N/m, water at 20 C

// `key` as a number or a keyframed curve {keys: [[t, v], ...], interpolation}.
void add_curve(std::vector<Param>& s, Param value) {
    const std::string key = value.path;
    value.also(FTN_TYPE_MAP);
    value.doc += " (a number, or {keys: [[t, v], ...], interpolation: step | linear | smooth})";
    s.push_back(std::move(value));
    s.push_back(Param::make(key + ".keys", FTN_TYPE_LIST, "[[t, value], ...], times increasing"));
    s.push_back(Param::make(key + ".keys[]", FTN_TYPE_LIST, "[time (s), value]").sized(2));
    s.push_back(Param::make(key + ".keys[][]", FTN_TYPE_NUMBER, ""));
    s.push_back(Param::string(key + ".interpolation", "step | linear | smooth").defaults("linear"));
}

std::vector<Param> emitter_params() {
    std::vector<Param> s = {
        Param::string("module", "particle module fed"),
        Param::string("source", "a pool (heightfield module) the water is drawn from (recirculation); none: new water")
            .may_be_absent(),
        Param::string("shape", "point | disk | segment | triangle (or give a nozzle)").defaults("point"),
        Param::vector("position", 3, "", "m", "point: the point; nozzle: where it sits").may_be_absent(),
        Param::make("position[]", FTN_TYPE_NUMBER, ""),
        Param::vector("center", 3, "", "m", "disk: centre").may_be_absent(),
        Param::make("center[]", FTN_TYPE_NUMBER, ""),
        Param::vector("normal", 3, "[0, 0, 1]", "", "disk: normal"),
        Param::make("normal[]", FTN_TYPE_NUMBER, ""),
        Param::number("radius", "", "m", "disk: radius").may_be_absent().range(0, kLargestValue),
        Param::vector("a", 3, "", "m", "segment/triangle: first corner").may_be_absent(),
        Param::make("a[]", FTN_TYPE_NUMBER, ""),
        Param::vector("b", 3, "", "m", "segment/triangle: second corner").may_be_absent(),
        Param::make("b[]", FTN_TYPE_NUMBER, ""),
        Param::vector("c", 3, "", "m", "triangle: third corner").may_be_absent(),
        Param::make("c[]", FTN_TYPE_NUMBER, ""),
    };
    add_curve(s, Param::number("rate", "", "kg/s", "mass flow").may_be_absent().range(0, kMaxRate));
    add_curve(s, Param::number("flow", "", "L/min", "volume flow (instead of rate)")
                     .may_be_absent()
                     .range(0, kMaxRate * 60));
    for (Param e : std::vector<Param>{
             Param::number("particle_mass", "", "kg", "mass of one particle").required().range(1e-15, kLargestValue),
             Param::vector("velocity", 3, "[0, 0, 0]", "m/s",
                           "initial velocity (its direction, if outlet_area is set)"),
             Param::make("velocity[]", FTN_TYPE_NUMBER, ""),
             Param::number("speed_spread", "0", "", "relative spread: speed x uniform[1-s, 1+s]").range(0, 1),
             Param::number("start", "0", "s", "emission starts").range(0, kLargestValue),
             Param::number("stop", ".inf", "s", "emission stops").range(0, INFINITY),
             Param::number("outlet_area", "0", "m^2",
                           "if > 0: exit speed = rate / (density * outlet_area) along velocity")
                 .range(0, kLargestValue),
             Param::number("density", "1000", "kg/m^3", "water density").range(1e-3, 1e6),
             Param::map("nozzle", "a nozzle instead of a shape (docs/nozzles.md)").may_be_absent(),
             Param::string("nozzle.type", "jet | foam | fan | ring | bell | mist | weir"),
             Param::vector("nozzle.direction", 3, "[0, 0, 1]", "", "where the nozzle points"),
             Param::make("nozzle.direction[]", FTN_TYPE_NUMBER, ""),
             Param::number("nozzle.diameter", "", "m", "outlet diameter").may_be_absent().range(0, 1e3),
             Param::number("nozzle.area", "", "m^2", "outlet area").may_be_absent().range(0, 1e6),
             Param::number("nozzle.cv", "0.97", "", "velocity coefficient of a head").range(0.01, 1),
             Param::vector("nozzle.tilt_axis", 3, "", "", "axis the tilt turns the direction about").may_be_absent(),
             Param::make("nozzle.tilt_axis[]", FTN_TYPE_NUMBER, ""),
             Param::number("nozzle.breakup_length", "", "m", "jet, ring: length of the coherent column")
                 .may_be_absent().range(0, 1e4),
             Param::number("nozzle.drop_diameter", "", "m", "mean drop diameter").may_be_absent().range(1e-7, 10),
             Param::number("nozzle.rosin_rammler_n", "", "", "shape of the drop size distribution")
                 .may_be_absent().range(0.5, 50),
             Param::number("nozzle.spread_deg", "", "deg", "cone half-angle").may_be_absent().range(0, 90),
             Param::number("nozzle.drag_factor", "", "", "times the spray module's drag for the mean drop")
                 .may_be_absent().range(0, 1e6),
             Param::number("nozzle.angle", "", "deg", "fan: opening angle").may_be_absent().range(0, 180),
             Param::vector("nozzle.sheet_normal", 3, "", "", "fan: normal of the sheet's plane").may_be_absent(),
             Param::make("nozzle.sheet_normal[]", FTN_TYPE_NUMBER, ""),
             Param::integer("nozzle.count", "", "ring: number of jets").may_be_absent().range(1, 1e5),
             Param::number("nozzle.radius", "", "m", "ring: circle; bell: disc").may_be_absent().range(0, 1e4),
             Param::number("nozzle.gap", "", "m", "bell: gap under the disc").may_be_absent().range(0, 1e3),
             Param::number("nozzle.exit_angle", "", "deg", "bell: above the disc's plane (negative: below)")
                 .may_be_absent().range(-90, 90),
             Param::number("nozzle.length", "", "m", "weir: length of the lip").may_be_absent().range(0, 1e4),
             Param::vector("nozzle.along", 3, "", "", "weir: direction of the lip").may_be_absent(),
             Param::make("nozzle.along[]", FTN_TYPE_NUMBER, ""),
             Param::number("nozzle.thickness", "", "m", "weir: sheet thickness (absent: the critical depth)")
                 .may_be_absent().range(0, 1e3),
         })
        s.push_back(std::move(e));
    add_curve(s, Param::number("nozzle.head", "", "m", "pressure head: v = cv sqrt(2 g head)")
                     .may_be_absent()
                     .range(0, 1e5));
    add_curve(s, Param::number("nozzle.tilt", "", "deg",
                               "tilt of the direction (ring: towards the outside; negative: inwards)")
                     .may_be_absent()
                     .range(-180, 180));
    return s;
}

// The keys each nozzle type reads (besides type, direction, cv, head and
// the drop keys, which all take).
const std::map<std::string, std::vector<std::string>>& type_keys() {
    static const std::map<std::string, std::vector<std::string>> k = {
        {"jet", {"diameter", "area", "breakup_length", "tilt", "tilt_axis"}},
        {"foam", {"diameter", "area", "tilt", "tilt_axis"}},
        {"mist", {"diameter", "area", "tilt", "tilt_axis"}},
        {"fan", {"diameter", "area", "angle", "sheet_normal", "tilt", "tilt_axis"}},
        {"ring", {"diameter", "area", "count", "radius", "tilt", "breakup_length"}},
        {"bell", {"radius", "gap", "exit_angle"}},
        {"weir", {"length", "along", "thickness", "tilt", "tilt_axis"}},
    };
    return k;
}

// `path` is the curve's schema path ("rate", "nozzle.tilt").
Curve parse_curve(const std::string& f, const YAML::Node& n, const std::string& path, const std::string& what,
                  double lo, double hi, const std::string& unit) {
    if (!n.IsMap()) return Curve(as_number(f, n, what));  // the schema checked the range
    YAML::Node keys = n["keys"];
    if (keys.size() == 0) fail_at(f, keys, what + ".keys: needs at least one [t, value]");
    std::vector<double> t, v;
    for (size_t i = 0; i < keys.size(); ++i) {
        const std::string at = fmt::format("{}.keys[{}]", what, i);
        double ti = as_number(f, keys[i][0], at), vi = as_number(f, keys[i][1], at);
        if (!std::isfinite(ti)) fail_at(f, keys[i][0], at + ": the time must be finite");
        if (!t.empty() && !(ti > t.back()))
            fail_at(f, keys[i][0], fmt::format("{}: time {} s is not after the previous key's {} s (keys must be sorted "
                                               "by time, each time once)",
                                               at, ti, t.back()));
        if (!(vi >= lo && vi <= hi))
            fail_at(f, keys[i][1], fmt::format("{}: value {} is out of range [{}, {}] {}", at, vi, lo, hi, unit));
        t.push_back(ti);
        v.push_back(vi);
    }
    const YAML::Node interpolation = emitter_schema().value(n, path + ".interpolation");
    const std::string mode = as_string(f, interpolation, what + ".interpolation");
    Curve::Interpolation ip = Curve::Interpolation::Linear;
    if (mode == "step") ip = Curve::Interpolation::Step;
    else if (mode == "smooth") ip = Curve::Interpolation::Smooth;
    else if (mode != "linear")
        fail_at(f, interpolation,
                fmt::format("{}.interpolation: unknown '{}' (use step, linear or smooth)", what, mode));
    return Curve(std::move(t), std::move(v), ip);
}

Eigen::Vector3d unit_vector(const std::string& f, const YAML::Node& n, const std::string& what) {
    require_finite(f, n, what);
    Eigen::Vector3d v = vec3(f, n, what);
    if (v.norm() < 1e-12) fail_at(f, n, what + ": must not be zero");
    return v.normalized();
}

// `candidate` made perpendicular to the unit vector `dir` (zero if parallel).
Eigen::Vector3d perpendicular(const Eigen::Vector3d& dir, const Eigen::Vector3d& candidate) {
    Eigen::Vector3d p = candidate - candidate.dot(dir) * dir;
    return p.norm() > 1e-6 ? p.normalized() : Eigen::Vector3d::Zero();
}

double number_or(const std::string& f, const YAML::Node& n, const std::string& what, double fallback) {
    return n.IsDefined() && !n.IsNull() ? as_number(f, n, what) : fallback;
}

void parse_nozzle(const std::string& f, const YAML::Node& n, EmitterDesc& d, const std::string& where) {
    NozzleDesc& z = d.nozzle;
    const YAML::Node nz = n["nozzle"];
    const std::string at = where + ".nozzle";
    z.type = as_string(f, nz["type"], at + ".type");
    auto it = type_keys().find(z.type);
    if (it == type_keys().end())
        fail_at(f, nz["type"], fmt::format("{}.type: unknown nozzle type '{}' (use jet, foam, fan, ring, bell, mist or "
                                           "weir)",
                                           at, z.type));
    static const std::vector<std::string> common = {"type", "direction", "cv", "head", "drop_diameter",
                                                    "rosin_rammler_n", "spread_deg", "drag_factor"};
    for (auto k = nz.begin(); k != nz.end(); ++k) {
        const std::string key = k->first.Scalar();
        if (std::find(common.begin(), common.end(), key) != common.end()) continue;
        if (std::find(it->second.begin(), it->second.end(), key) != it->second.end()) continue;
        std::string list;
        for (const std::string& s : it->second) list += ", " + s;
        fail_at(f, k->first, fmt::format("{}.{}: not a parameter of a '{}' nozzle (it takes {}{})", at, key, z.type,
                                         "direction, head, cv, drop_diameter, rosin_rammler_n, spread_deg, drag_factor",
                                         list));
    }
    auto has = [&](const char* key) { return nz[key].IsDefined() && !nz[key].IsNull(); };
    auto need = [&](const char* key) {
        if (!has(key)) fail_at(f, nz, fmt::format("{}: a '{}' nozzle needs '{}'", at, z.type, key));
        return as_number(f, nz[key], at + "." + key);
    };

    z.direction = unit_vector(f, emitter_schema().value(nz, "nozzle.direction"), at + ".direction");
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    z.tilt_axis = has("tilt_axis") ? unit_vector(f, nz["tilt_axis"], at + ".tilt_axis")
                  : std::abs(z.direction.z()) > 0.999 ? Eigen::Vector3d(Eigen::Vector3d::UnitY())
                                                      : z.direction.cross(up).normalized();
    z.cv = as_number(f, emitter_schema().value(nz, "nozzle.cv"), at + ".cv");
    z.has_head = has("head");
    if (z.has_head) z.head = parse_curve(f, nz["head"], "nozzle.head", at + ".head", 0, 1e5, "m");
    if (has("tilt")) z.tilt = parse_curve(f, nz["tilt"], "nozzle.tilt", at + ".tilt", -180, 180, "deg");
    z.diameter = number_or(f, nz["diameter"], at + ".diameter", 0);
    z.area = number_or(f, nz["area"], at + ".area", 0);
    if (z.area == 0 && z.diameter > 0) z.area = M_PI * z.diameter * z.diameter / 4;
    if (z.diameter == 0 && z.area > 0) z.diameter = std::sqrt(4 * z.area / M_PI);

    double scale = z.diameter;  // the size a default drop diameter follows
    const double q_max = d.rate.max() / d.density;  // m^3/s
    if (z.type == "fan") {
        z.angle_deg = need("angle");
        if (!(z.angle_deg > 0)) fail_at(f, nz["angle"], at + ".angle: must be > 0");
        Eigen::Vector3d sn = has("sheet_normal") ? unit_vector(f, nz["sheet_normal"], at + ".sheet_normal")
                             : std::abs(z.direction.z()) < 0.9 ? up
                                                               : Eigen::Vector3d(Eigen::Vector3d::UnitY());
        z.sheet_normal = perpendicular(z.direction, sn);
        if (z.sheet_normal.norm() == 0)
            fail_at(f, nz["sheet_normal"], at + ".sheet_normal: must not be parallel to the direction");
    } else if (z.type == "ring") {
        z.count = static_cast<int>(need("count"));
        z.radius = need("radius");
        if (!(z.radius > 0)) fail_at(f, nz["radius"], at + ".radius: must be > 0");
        z.area *= z.count;
    } else if (z.type == "bell") {
        z.radius = need("radius");
        z.gap = need("gap");
        if (!(z.radius > 0)) fail_at(f, nz["radius"], at + ".radius: must be > 0");
        if (!(z.gap > 0)) fail_at(f, nz["gap"], at + ".gap: must be > 0");
        z.exit_angle_deg = number_or(f, nz["exit_angle"], at + ".exit_angle", 0);
        z.area = 2 * M_PI * z.radius * z.gap;
        scale = z.gap;
    } else if (z.type == "weir") {
        z.length = need("length");
        if (!(z.length > 0)) fail_at(f, nz["length"], at + ".length: must be > 0");
        Eigen::Vector3d al = has("along") ? unit_vector(f, nz["along"], at + ".along")
                             : std::abs(z.direction.z()) > 0.999 ? Eigen::Vector3d(Eigen::Vector3d::UnitX())
                                                                 : up.cross(z.direction).normalized();
        z.along = perpendicular(z.direction, al);
        if (z.along.norm() == 0) fail_at(f, nz["along"], at + ".along: must not be parallel to the direction");
        z.thickness = number_or(f, nz["thickness"], at + ".thickness", 0);
        z.area = z.length * z.thickness;
        // Without a thickness the sheet leaves at the critical depth (q^2 / g)^(1/3).
        scale = z.thickness > 0 ? z.thickness : std::cbrt(std::pow(q_max / z.length, 2) / d.gravity);
    }
    if (z.area <= 0 && !z.has_head && z.type != "weir")
        fail_at(f, nz, fmt::format("{}: a '{}' nozzle needs an outlet size ({}) for v = Q / A, or a 'head' for v = cv "
                                   "sqrt(2 g H)",
                                   at, z.type,
                                   z.type == "bell" ? "radius and gap" : "a diameter or area > 0"));
    if (z.diameter == 0 && z.type != "bell" && z.type != "weir") {  // head only: the area the peak flow needs
        const double v = z.cv * std::sqrt(2 * d.gravity * z.head.max());
        const int jets = z.type == "ring" ? z.count : 1;
        z.diameter = v > 0 ? std::sqrt(4 * q_max / v / jets / M_PI) : 0;
        scale = z.diameter;
    }

    const bool mist = z.type == "mist", foam = z.type == "foam";
    z.drop_diameter = number_or(f, nz["drop_diameter"], at + ".drop_diameter", mist ? 1e-4 : 1.89 * scale);
    z.rosin_rammler_n = number_or(f, nz["rosin_rammler_n"], at + ".rosin_rammler_n", 3);
    z.spread_deg = number_or(f, nz["spread_deg"], at + ".spread_deg", mist ? 15 : foam ? 6 : 0);
    z.drag_factor = number_or(f, nz["drag_factor"], at + ".drag_factor", mist ? 20 : foam ? 4 : 1);
    z.white_water = foam;
    if (z.type == "jet" || z.type == "ring") {
        z.has_breakup = true;
        if (has("breakup_length")) {
            z.breakup_length = as_number(f, nz["breakup_length"], at + ".breakup_length");
        } else if (z.diameter > 0) {  // turbulent jets: L / d = 8.51 We^0.32 at the peak exit speed
            const double v = z.has_head ? z.cv * std::sqrt(2 * d.gravity * z.head.max()) : q_max / z.area;
            const double we = d.density * v * v * z.diameter / kSurfaceTension;
            z.breakup_length = 8.51 * std::pow(we, 0.32) * z.diameter;
        }
    }
}

}  // namespace

const Schema& emitter_schema() {
    static const Schema s = Schema::from_params(emitter_params());
    return s;
}

double max_particles_in_memory() {
    // A particle costs its batch entry, its store entry and its channels:
    // about 256 bytes; half the machine's memory is what one step may take.
    const double pages = double(sysconf(_SC_PHYS_PAGES)), page = double(sysconf(_SC_PAGE_SIZE));
    const double memory = pages > 0 && page > 0 ? pages * page : 4e9;
    return 0.5 * memory / 256.0;
}

std::vector<EmitterDesc> parse_emitters(const std::string& f, YAML::Node root) {
    std::vector<EmitterDesc> out;
    YAML::Node e = root["emitters"];
    if (!e.IsDefined() || e.IsNull()) return out;
    if (!e.IsMap()) fail_at(f, e, "emitters must be a mapping of name -> {module, shape or nozzle, ...}");
    const YAML::Node sim = root["simulation"];
    const double dt = as_number(f, sim["dt"], "simulation.dt");
    const double gravity = vec3(f, sim["gravity"], "simulation.gravity").norm();
    for (auto it = e.begin(); it != e.end(); ++it) {
        EmitterDesc d;
        d.name = it->first.Scalar();
        // Reads go through a const view and defaults are read from the schema,
        // not merged in: yaml-cpp keeps every node a mutable lookup or a merge
        // makes as long as the scene lives, and scenes may hold many emitters.
        const YAML::Node n = it->second;
        auto at = [&](const char* key) { return emitter_schema().value(n, key); };
        std::string where = "emitters." + d.name;
        if (!n.IsMap()) fail_at(f, n, where + " must be a mapping");
        const bool nozzle = n["nozzle"].IsDefined() && !n["nozzle"].IsNull();
        auto given = [&](const char* key) { return n[key].IsDefined() && !n[key].IsNull(); };
        if (nozzle)
            for (const char* k : {"shape", "velocity", "outlet_area", "center", "normal", "radius", "a", "b", "c"})
                if (given(k))
                    fail_at(f, n[k], fmt::format("{}.{}: an emitter with a nozzle has no '{}' (the nozzle's type, size "
                                                 "and direction say how it emits)",
                                                 where, k, k));
        const bool has_rate = given("rate"), has_flow = given("flow");
        if (has_rate && has_flow)
            fail_at(f, n["flow"], where + ".flow: give either 'rate' (kg/s) or 'flow' (L/min), not both");
        if (!has_rate && !has_flow) fail_at(f, n, where + ": missing required key 'rate' (kg/s; or 'flow' in L/min)");
        emitter_schema().check(n, f, where);
        require_finite(f, n["position"], where);
        for (const char* k : {"center", "normal", "a", "b", "c", "velocity"}) require_finite(f, n[k], where + "." + k);
        d.module = as_string(f, n["module"], where + ".module");
        if (given("source")) d.source = as_string(f, n["source"], where + ".source");
        d.shape = nozzle ? "nozzle" : as_string(f, at("shape"), where + ".shape");
        d.particle_mass = as_number(f, n["particle_mass"], "particle_mass");
        d.speed_spread = as_number(f, at("speed_spread"), "speed_spread");
        d.start = as_number(f, at("start"), "start");
        d.stop = as_number(f, at("stop"), "stop");
        if (d.stop < d.start) fail_at(f, at("stop"), where + ".stop: must not be before start");
        d.density = as_number(f, at("density"), "density");
        d.gravity = gravity;
        const char* rate_key = has_rate ? "rate" : "flow";
        if (has_rate) d.rate = parse_curve(f, n["rate"], "rate", where + ".rate", 0, kMaxRate, "kg/s");
        else d.rate = parse_curve(f, n["flow"], "flow", where + ".flow", 0, kMaxRate * 60, "L/min").scaled(d.density / 60000);
        if (d.rate.max() > kMaxRate)
            fail_at(f, n[rate_key], fmt::format("{}.{}: {} kg/s is above the {} kg/s an emitter may carry", where,
                                                rate_key, d.rate.max(), kMaxRate));
        // What one step owes must fit in memory (it is emitted at once).
        const double per_step = d.rate.max() * dt / d.particle_mass;
        if (!(per_step <= max_particles_in_memory()))
            fail_at(f, n[rate_key],
                    fmt::format("{}.{}: {:.3g} kg/s with particle_mass {} kg is {:.3g} particles per step of {} s, more "
                                "than this machine's memory holds ({:.3g}); raise particle_mass or lower the rate",
                                where, rate_key, d.rate.max(), d.particle_mass, per_step, dt, max_particles_in_memory()));
        auto need = [&](const char* key) {
            if (!given(key)) fail_at(f, n, fmt::format("{}: shape '{}' needs '{}'", where, d.shape, key));
        };
        if (nozzle) {
            if (!given("position")) fail_at(f, n, where + ": a nozzle needs 'position' (where it sits)");
            d.position = vec3(f, n["position"], "position");
            parse_nozzle(f, n, d, where);
            d.node = n;
            out.push_back(std::move(d));
            continue;
        }
        if (d.shape == "point") {
            need("position");
            d.position = vec3(f, n["position"], "position");
        } else if (d.shape == "disk") {
            need("center");
            need("radius");
            d.center = vec3(f, n["center"], "center");
            d.normal = vec3(f, at("normal"), "normal");
            d.radius = as_number(f, n["radius"], "radius");
            if (d.normal.norm() < 1e-12) fail_at(f, at("normal"), where + ".normal: must not be zero");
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
            fail_at(f, at("shape"), fmt::format("{}.shape: unknown shape '{}' (use point, disk, segment or triangle, or "
                                               "give a nozzle)",
                                               where, d.shape));
        }
        d.velocity = vec3(f, at("velocity"), "velocity");
        d.outlet_area = as_number(f, at("outlet_area"), "outlet_area");
        if (d.outlet_area > 0 && d.velocity.norm() < 1e-12)
            fail_at(f, at("velocity"), where + ".velocity: with outlet_area it gives the direction and must not be zero");
        d.node = n;
        out.push_back(std::move(d));
    }
    return out;
}

}  // namespace fountain
