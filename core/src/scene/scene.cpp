#include "scene/scene.hpp"

#include "scene/config_tree.hpp"
#include "scene/emitter_desc.hpp"
#include "scene/schema_entry.hpp"
#include "scene/wind_desc.hpp"
#include "scene/yaml_guard.hpp"
#include "sim/errors.hpp"

#include <fountain/module.hpp>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

namespace fountain {

using sdk::Param;

namespace {

// Names that become parts of output file names (OUT/<module>/..., per
// geometry): no path separators, NUL or control characters, not too long.
constexpr size_t kMaxNameLength = 100;
void check_file_name(const std::string& file, const YAML::Node& key, const std::string& what, const std::string& name) {
    auto bad = [&](const std::string& why) {
        std::string shown;
        for (unsigned char c : name.substr(0, 40))
            shown += (c < 0x20 || c == 0x7f) ? fmt::format("\\x{:02x}", c) : std::string(1, static_cast<char>(c));
        fail_at(file, key, fmt::format("{} name '{}{}' {} (it becomes part of output file names)", what, shown,
                                       name.size() > 40 ? "..." : "", why));
    };
    if (name.empty()) bad("is empty");
    if (name.size() > kMaxNameLength) bad(fmt::format("is longer than {} characters", kMaxNameLength));
    for (unsigned char c : name) {
        if (c == '/' || c == '\\') bad("holds a path separator");
        if (c < 0x20 || c == 0x7f) bad("holds a control character");
    }
    if (name == "." || name == "..") bad("is a folder name");
}

}  // namespace

const Schema& simulation_schema() {
    static const Schema s([] {
        std::vector<Param> p{
            Param::number("dt", "0.004166666666666667", "s", "fixed time step").range(1e-7, 1.0),
            Param::number("frame_rate", "24", "1/s", "output frames per second").range(1e-3, 1e4),
            Param::number("duration", "10", "s", "length of the run").range(0, 1e7),
            Param::vector("gravity", 3, "[0, 0, -9.81]", "m/s^2", "gravitational acceleration"),
            Param::make("gravity[]", FTN_TYPE_NUMBER, ""),
            Param::integer("seed", "0", "seed of every random number").range(0, 9.007199254740992e15),
            Param::map("bounds", "particles outside are culled (counted in the ledger)"),
            Param::vector("bounds.min", 3, "[-100, -100, -100]", "m", "lower corner"),
            Param::make("bounds.min[]", FTN_TYPE_NUMBER, ""),
            Param::vector("bounds.max", 3, "[100, 100, 100]", "m", "upper corner"),
            Param::make("bounds.max[]", FTN_TYPE_NUMBER, ""),
        };
        for (Param& w : wind_params()) p.push_back(std::move(w));
        return Schema::from_params(p);
    }());
    return s;
}

const Schema& geometry_schema() {
    static const Schema s = Schema::from_params({
        Param::string("mesh", "mesh file (OBJ, PLY, STL, glTF), relative to the scene"),
        Param::vector("translate", 3, "[0, 0, 0]", "m", "translation, applied last"),
        Param::make("translate[]", FTN_TYPE_NUMBER, ""),
        Param::vector("rotate_deg", 3, "[0, 0, 0]", "deg", "rotation about x, then y, then z"),
        Param::make("rotate_deg[]", FTN_TYPE_NUMBER, ""),
        Param::number("scale", "1", "", "uniform factor or [sx, sy, sz], applied first").also(FTN_TYPE_LIST),
        Param::make("scale[]", FTN_TYPE_NUMBER, ""),
        Param::number("restitution", "0.2", "", "bounce: fraction of the normal speed kept").range(0, 1),
        Param::number("friction", "0.3", "",
                      "bounce: Coulomb coefficient (tangential impulse at most friction x normal impulse)")
            .range(0, 1000),
        Param::boolean("sink", "false", "water that hits it is drained"),
        Param::number("weld_tolerance", "1e-7", "m", "vertices closer than this are merged").range(0, 1),
    });
    return s;
}

const Schema& output_schema() {
    static const Schema s = Schema::from_params({
        Param::string("dir", "output folder (the CLI's --out overrides it)").defaults("out"),
        Param::integer("every", "1", "write every Nth frame").range(1, 1e9),
        Param::boolean("preview", "true", "OSMesa preview frames").also(FTN_TYPE_MAP),
        Param::vector("preview.size", 2, "[960, 540]", "px", "width, height"),
        Param::make("preview.size[]", FTN_TYPE_INTEGER, "").in("px").range(16, 16384),
        Param::map("preview.camera", "camera (default: frames the scene)").may_be_absent(),
        Param::vector("preview.camera.eye", 3, "", "m", "eye point").required(),
        Param::make("preview.camera.eye[]", FTN_TYPE_NUMBER, ""),
        Param::vector("preview.camera.target", 3, "", "m", "look-at point").required(),
        Param::make("preview.camera.target[]", FTN_TYPE_NUMBER, ""),
        Param::vector("preview.camera.up", 3, "[0, 0, 1]", "", "up vector"),
        Param::make("preview.camera.up[]", FTN_TYPE_NUMBER, ""),
        Param::number("preview.camera.fov", "40", "deg", "vertical field of view").range(1, 179),
        Param::boolean("preview.video", "false", "also OUT/preview.mp4 when ffmpeg is installed"),
        Param::string("preview.water", "surface | points: film and spray as their surfaces or as points")
            .defaults("surface"),
        Param::boolean("spray_vdb", "false", "OpenVDB level set of the spray").also(FTN_TYPE_MAP),
        // OpenVDB refuses a scale whose cube is below 3e-15 (voxel < 1.44e-5 m).
        Param::number("spray_vdb.voxel", "0.005", "m", "voxel size").range(2e-5, 10),
        Param::number("spray_vdb.radius_scale", "1.0", "", "times the water-sphere radius").range(1e-3, 1e3),
        Param::boolean("spray_vdb.mesh", "false", "also a PLY mesh of the level set"),
        Param::boolean("spray_vdb.anisotropic", "false", "kernels stretched along each drop's neighbours"),
        Param::string("spray_vdb.compression", "mask | blosc | zip: active values only, or Blosc or zlib over them")
            .defaults("mask"),
        Param::boolean("particles", "false", "binary PLY per particle module and frame"),
        Param::boolean("pool_mesh", "false", "heightfield surface mesh per frame"),
        Param::boolean("wetmap", "false", "wet/dry atlases per surface module and frame"),
        Param::boolean("film_mesh", "false", "closed film layer mesh per film module and frame").also(FTN_TYPE_MAP),
        Param::number("film_mesh.min_thickness", "0", "m", "draw thinner wet texels this thick (0: off)").range(0, 1),
        Param::boolean("geometry", "false", "every scene geometry once as OBJ, in world space"),
    });
    return s;
}

namespace {

// yaml-cpp keeps the last of two equal keys without a word: refuse them.
void check_duplicate_keys(const YAML::Node& node, const std::string& file) {
    if (node.IsMap()) {
        std::map<std::string, YAML::Mark> seen;
        for (auto it = node.begin(); it != node.end(); ++it) {
            const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
            auto [pos, fresh] = seen.emplace(key, it->first.Mark());
            if (!fresh)
                fail_at(file, it->first,
                        fmt::format("duplicate key '{}' (first at line {})", key, pos->second.line + 1));
            check_duplicate_keys(it->second, file);
        }
    } else if (node.IsSequence()) {
        for (size_t i = 0; i < node.size(); ++i) check_duplicate_keys(node[i], file);
    }
}

}  // namespace

const std::vector<std::string>& scene_top_level_keys() {
    static const std::vector<std::string> keys = {"fountain", "simulation", "geometry", "modules",
                                                  "emitters", "transitions", "output"};
    return keys;
}

YAML::Node parse_yaml(const std::string& text, const std::string& file) {
    try {
        // Events first: no node is built from text that could crash or hang a walk over it.
        check_yaml_events(text, file, &scene_top_level_keys());
        YAML::Node root = YAML::Load(text);
        check_duplicate_keys(root, file);
        return root;
    } catch (const YAML::ParserException& e) {
        throw SceneError(file, e.mark.line + 1, e.mark.column + 1, "invalid YAML: " + e.msg);
    } catch (const YAML::Exception& e) {
        throw SceneError(file, 0, 0, "invalid YAML: " + e.msg);
    }
}

namespace {

void parse_simulation(SceneDesc& s, YAML::Node root) {
    const std::string& f = s.file;
    if (!root["simulation"].IsDefined() || root["simulation"].IsNull()) root["simulation"] = YAML::Node(YAML::NodeType::Map);
    YAML::Node sim = root["simulation"];
    simulation_schema().validate(sim, f, "simulation");
    s.dt = as_number(f, sim["dt"], "simulation.dt");
    s.frame_rate = as_number(f, sim["frame_rate"], "simulation.frame_rate");
    s.duration = as_number(f, sim["duration"], "simulation.duration");
    require_finite(f, sim["gravity"], "simulation.gravity");
    s.gravity = vec3(f, sim["gravity"], "simulation.gravity");
    s.wind = parse_wind(f, sim["wind"]);
    // Exactly, not through a double: 2^53 + 1 would pass the range and round.
    {
        const std::string text = sim["seed"].Scalar();
        errno = 0;
        char* end = nullptr;
        const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
        if (text.empty() || text[0] == '-' || *end || errno == ERANGE || v > (1ull << 53))
            fail_at(f, sim["seed"], fmt::format("simulation.seed: {} is out of range [0, 2^53 = {}]", text, 1ull << 53));
        s.seed = v;
    }
    require_finite(f, sim["bounds"], "simulation.bounds");
    s.bounds_min = vec3(f, sim["bounds"]["min"], "simulation.bounds.min");
    s.bounds_max = vec3(f, sim["bounds"]["max"], "simulation.bounds.max");
    for (int k = 0; k < 3; ++k)
        if (!(s.bounds_min[k] < s.bounds_max[k]))
            fail_at(f, sim["bounds"], "simulation.bounds: min must be below max on every axis");
    if (1.0 / s.frame_rate < s.dt * (1 - 1e-9))
        fail_at(f, sim["frame_rate"], fmt::format("simulation.frame_rate: a frame (1/{} s) is shorter than dt ({} s)",
                                                   s.frame_rate, s.dt));
}

void parse_geometry(SceneDesc& s, YAML::Node root) {
    const std::string& f = s.file;
    YAML::Node g = root["geometry"];
    if (!g.IsDefined() || g.IsNull()) return;
    if (!g.IsMap()) fail_at(f, g, "geometry must be a mapping of name -> {mesh, ...}");
    for (auto it = g.begin(); it != g.end(); ++it) {
        GeometryDesc d;
        d.name = it->first.Scalar();
        check_file_name(f, it->first, "geometry", d.name);
        YAML::Node n = it->second;
        geometry_schema().validate(n, f, "geometry." + d.name);
        require_finite(f, n, "geometry." + d.name);
        std::filesystem::path p(as_string(f, n["mesh"], "geometry." + d.name + ".mesh"));
        if (p.is_relative()) p = std::filesystem::path(s.dir) / p;
        std::error_code ec;
        const auto kind = std::filesystem::status(p, ec).type();
        if (kind == std::filesystem::file_type::not_found || kind == std::filesystem::file_type::none)
            fail_at(f, n["mesh"], fmt::format("geometry.{}.mesh: file not found: {}", d.name, p.string()));
        if (kind != std::filesystem::file_type::regular)  // never opened: a FIFO would block
            fail_at(f, n["mesh"], fmt::format("geometry.{}.mesh: {} is {}, not a mesh file", d.name, p.string(),
                                              kind == std::filesystem::file_type::directory ? "a folder"
                                              : kind == std::filesystem::file_type::fifo    ? "a FIFO"
                                                                                            : "not a regular file"));
        d.mesh_path = p.lexically_normal().string();
        d.transform.translate = vec3(f, n["translate"], "translate");
        d.transform.rotate_deg = vec3(f, n["rotate_deg"], "rotate_deg");
        YAML::Node sc = n["scale"];
        if (sc.IsSequence()) {
            if (sc.size() != 3) fail_at(f, sc, "geometry." + d.name + ".scale: expected a number or 3 numbers");
            d.transform.scale = vec3(f, sc, "scale");
        } else {
            d.transform.scale.setConstant(as_number(f, sc, "scale"));
        }
        if ((d.transform.scale.array() == 0).any()) fail_at(f, sc, "geometry." + d.name + ".scale: must not be zero");
        d.restitution = as_number(f, n["restitution"], "restitution");
        d.friction = as_number(f, n["friction"], "friction");
        d.sink = n["sink"].as<bool>();
        d.weld_tolerance = as_number(f, n["weld_tolerance"], "weld_tolerance");
        d.node = n;
        s.geometry.push_back(std::move(d));
    }
}

void parse_modules(SceneDesc& s, YAML::Node root) {
    const std::string& f = s.file;
    YAML::Node m = root["modules"];
    if (!m.IsDefined() || m.IsNull() || (m.IsMap() && m.size() == 0))
        fail_at(f, root, "the scene has no modules (add a 'modules' mapping)");
    if (!m.IsMap()) fail_at(f, m, "modules must be a mapping of name -> {type, ...}");
    for (auto it = m.begin(); it != m.end(); ++it) {
        ModuleDesc d;
        d.name = it->first.Scalar();
        if (d.name.empty() || d.name.find_first_of(" .[]>") != std::string::npos)
            fail_at(f, it->first, "module name '" + d.name + "' must be non-empty without spaces, dots, brackets or '>'");
        check_file_name(f, it->first, "module", d.name);
        d.config = it->second;
        if (!d.config.IsMap()) fail_at(f, d.config, "modules." + d.name + " must be a mapping with a 'type'");
        YAML::Node t = d.config["type"];
        if (!t.IsDefined() || !t.IsScalar()) fail_at(f, d.config, "modules." + d.name + ": missing required key 'type'");
        d.type = t.Scalar();
        s.modules.push_back(std::move(d));
    }
}

void parse_transitions(SceneDesc& s, YAML::Node root) {
    const std::string& f = s.file;
    YAML::Node t = root["transitions"];
    if (!t.IsDefined()) return;
    std::vector<TransitionDesc> out;
    if (t.IsNull()) {
        s.transitions = out;  // explicitly none
        return;
    }
    if (!t.IsSequence()) fail_at(f, t, "transitions must be a list of {from, to, on}");
    static const Schema schema = Schema::from_params({
        Param::string("from", "source module"),
        Param::string("to", "target module"),
        Param::string("on", "port: an exit port of 'from' or an entry port of 'to'"),
    });
    for (size_t i = 0; i < t.size(); ++i) {
        YAML::Node n = t[i];
        schema.validate(n, f, "transitions[" + std::to_string(i) + "]");
        TransitionDesc d{n["from"].Scalar(), n["to"].Scalar(), n["on"].Scalar(), n};
        for (size_t j = 0; j < out.size(); ++j)
            if (out[j].from == d.from && out[j].to == d.to && out[j].on == d.on)
                fail_at(f, n, fmt::format("transitions[{}]: {} -> {} on '{}' is listed twice (first as transitions[{}], "
                                          "line {})",
                                          i, d.from, d.to, d.on, j, out[j].node.Mark().line + 1));
        out.push_back(std::move(d));
    }
    s.transitions = std::move(out);
}

void parse_output(SceneDesc& s, YAML::Node root) {
    const std::string& f = s.file;
    YAML::Node o = root["output"];
    s.has_output_section = o.IsDefined() && !o.IsNull();
    if (!s.has_output_section) {
        root["output"] = YAML::Node(YAML::NodeType::Map);
        o = root["output"];
    }
    const bool preview_named = o.IsMap() && o["preview"].IsDefined();
    output_schema().validate(o, f, "output");
    OutputSettings& out = s.output;
    // Like every path in the scene, relative to the scene's folder.
    std::filesystem::path dir(o["dir"].Scalar());
    out.dir = (dir.is_relative() ? std::filesystem::path(s.dir) / dir : dir).lexically_normal().string();
    out.every = static_cast<int>(as_number(f, o["every"], "every"));
    YAML::Node p = o["preview"];
    if (p.IsMap()) {
        out.preview.enabled = true;
        YAML::Node size = p["size"];
        if (!size.IsDefined()) {
            out.preview.width = 960;
            out.preview.height = 540;
        } else {
            out.preview.width = static_cast<int>(as_number(f, size[0], "size"));
            out.preview.height = static_cast<int>(as_number(f, size[1], "size"));
        }
        YAML::Node cam = p["camera"];
        if (cam.IsDefined() && cam.IsMap()) {
            out.preview.has_camera = true;
            require_finite(f, cam, "output.preview.camera");
            for (int k = 0; k < 3; ++k) {
                out.preview.eye[k] = as_number(f, cam["eye"][k], "eye");
                out.preview.target[k] = as_number(f, cam["target"][k], "target");
                out.preview.up[k] = as_number(f, cam["up"][k], "up");
            }
            out.preview.fov = as_number(f, cam["fov"], "fov");
            Eigen::Vector3d eye(out.preview.eye), target(out.preview.target), up(out.preview.up);
            Eigen::Vector3d view = target - eye;
            if (view.norm() < 1e-9) fail_at(f, cam["eye"], "output.preview.camera: eye and target coincide");
            if (up.norm() < 1e-9 || view.normalized().cross(up.normalized()).norm() < 1e-6)
                fail_at(f, cam["up"], "output.preview.camera.up: must not be zero or parallel to the view direction");
        }
        out.preview.video = p["video"].as<bool>();
        const std::string water = p["water"].Scalar();
        if (water != "surface" && water != "points")
            fail_at(f, p["water"], "output.preview.water must be 'surface' or 'points' (got '" + water + "')");
        out.preview.water_points = water == "points";
    } else {
        out.preview.enabled = p.as<bool>();
    }
    YAML::Node v = o["spray_vdb"];
    if (v.IsMap()) {
        out.spray_vdb.enabled = true;
        out.spray_vdb.voxel = as_number(f, v["voxel"], "voxel");
        // Voxel coordinates are 32-bit: the bounds must stay well inside them.
        const double reach = std::max(s.bounds_min.cwiseAbs().maxCoeff(), s.bounds_max.cwiseAbs().maxCoeff());
        if (reach / out.spray_vdb.voxel > 1073741824.0)
            fail_at(f, v["voxel"], fmt::format("output.spray_vdb.voxel: simulation.bounds reach {} m, {:.3g} voxels of {} m "
                                               "from the origin; OpenVDB's coordinates hold 2^30 (a larger voxel or "
                                               "smaller bounds)",
                                               reach, reach / out.spray_vdb.voxel, out.spray_vdb.voxel));
        out.spray_vdb.radius_scale = as_number(f, v["radius_scale"], "radius_scale");
        out.spray_vdb.mesh = v["mesh"].as<bool>();
        out.spray_vdb.anisotropic = v["anisotropic"].as<bool>();
        const std::string codec = v["compression"].Scalar();
        if (codec == "mask") out.spray_vdb.compression = VdbCompression::ActiveMask;
        else if (codec == "blosc") out.spray_vdb.compression = VdbCompression::Blosc;
        else if (codec == "zip") out.spray_vdb.compression = VdbCompression::Zip;
        else
            fail_at(f, v["compression"],
                    "output.spray_vdb.compression must be 'mask', 'blosc' or 'zip' (got '" + codec + "')");
    } else {
        out.spray_vdb.enabled = v.as<bool>();
    }
    out.preview.requested = preview_named;
    auto locate = [&](const std::string& name) {  // the key itself, not its value
        SceneLocation l{f};
        for (const auto& kv : o)
            if (kv.first.Scalar() == name && has_location(kv.first.Mark()))
                l.line = kv.first.Mark().line + 1, l.column = kv.first.Mark().column + 1;
        return l;
    };
    out.preview.where = locate("preview");
    out.spray_vdb.where = locate("spray_vdb");
    out.particles = o["particles"].as<bool>();
    out.pool_mesh = o["pool_mesh"].as<bool>();
    out.wetmap = o["wetmap"].as<bool>();
    YAML::Node fm = o["film_mesh"];
    if (fm.IsMap()) {
        out.film_mesh.enabled = true;
        out.film_mesh.min_thickness = as_number(f, fm["min_thickness"], "min_thickness");
    } else {
        out.film_mesh.enabled = fm.as<bool>();
    }
    out.geometry = o["geometry"].as<bool>();
}

}  // namespace

SceneDesc parse_scene(YAML::Node root, const std::string& file, const std::string& dir) {
    SceneDesc s;
    s.file = file;
    s.dir = dir;
    s.root = root;
    if (!root.IsDefined() || root.IsNull()) throw SceneError(file, 1, 1, "the scene is empty");
    if (!root.IsMap()) fail_at(file, root, "the scene must be a mapping with the keys fountain, simulation, modules, ...");
    const std::vector<std::string>& known = scene_top_level_keys();
    for (auto it = root.begin(); it != root.end(); ++it) {
        std::string key = it->first.Scalar();
        if (std::find(known.begin(), known.end(), key) == known.end()) {
            std::string hint = closest_match(key, known);
            fail_at(file, it->first,
                    "unknown top-level key '" + key + "'" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
        }
    }
    YAML::Node version = root["fountain"];
    if (!version.IsDefined()) fail_at(file, root, "missing 'fountain: 1' (the scene format version)");
    if (!(value_type(version) & FTN_TYPE_INTEGER) || version.Scalar() != "1")
        fail_at(file, version, "unsupported scene format version '" + version.Scalar() + "' (this engine reads 1)");
    parse_simulation(s, root);
    parse_geometry(s, root);
    parse_modules(s, root);
    s.emitters = parse_emitters(s.file, root);
    parse_transitions(s, root);
    parse_output(s, root);
    return s;
}

}  // namespace fountain
