// Binding a scene to the loaded module types: plugins, geometry, module
// instances (type and schema checked), transitions, create(), emitters.
// Every check that one part of the scene names another lives here or in
// wire_transitions (transitions.cpp).
#include "plugin/plugin_loader.hpp"
#include "scene/config_tree.hpp"
#include "sim/memory_meshes.hpp"
#include "sim/simulation_impl.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace fountain {

std::unique_ptr<Simulation> Simulation::load(const std::string& scene_path, const Options& options) {
    std::error_code ec;
    if (fs::is_directory(scene_path, ec)) throw SceneError(scene_path, 0, 0, "is a folder, not a scene file");
    std::ifstream in(scene_path, std::ios::binary);
    if (!in) throw SceneError(scene_path, 0, 0, "cannot open the scene file");
    std::stringstream ss;
    ss << in.rdbuf();
    fs::path dir = fs::absolute(scene_path).parent_path();
    return from_yaml(ss.str(), scene_path, dir.string(), options);
}

std::unique_ptr<Simulation> Simulation::from_yaml(const std::string& text, const std::string& file,
                                                  const std::string& base_dir, const Options& options) {
    std::unique_ptr<Simulation> sim(new Simulation());
    Impl& I = *sim->impl_;
    I.options = options;

    YAML::Node root = parse_yaml(text, file);
    for (const std::string& o : options.overrides) {
        if (!root.IsMap()) break;
        try {
            apply_override(root, o);
        } catch (const std::invalid_argument& e) {
            throw SceneError(file, 0, 0, e.what());
        }
    }
    if (options.seed && root.IsMap()) root["simulation"]["seed"] = *options.seed;
    try {
        sim->impl_->build(root, file, base_dir);
    } catch (const SceneError& e) {
        // A value set with --set has no place in the file to point at.
        if (e.line == 0 && !options.overrides.empty())
            throw SceneError(e.file, 0, 0, e.message + " (a value given with --set?)");
        throw;
    }
    return sim;
}

void Simulation::Impl::build(YAML::Node root, const std::string& file, const std::string& base_dir) {
    Impl& I = *this;
    I.scene = parse_scene(root, file, base_dir);
    SceneDesc& S = I.scene;
    if (options.threads > 0)
        I.threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                          static_cast<size_t>(options.threads));

    // Plugins: the paths given, then the built-ins and FOUNTAIN_PLUGIN_PATH.
    PluginRegistry& reg = PluginRegistry::global();
    for (const std::string& p : options.plugin_paths) reg.load_path(p);
    if (options.load_builtin_plugins) reg.load_defaults();
    for (const ftn_module_desc* d : options.module_types) reg.add_in_process(d);

    load_geometry(file);
    make_modules(file);
    wire_transitions(file);
    create_instances(file);
    bind_emitters(file);

    I.steps_per_frame = std::max(1, static_cast<int>(std::lround(1.0 / (S.frame_rate * S.dt))));
}

void Simulation::Impl::load_geometry(const std::string& file) {
    Impl& I = *this;
    SceneDesc& S = I.scene;
    // Geometry, welded once for every module.
    for (const GeometryDesc& g : S.geometry) {
        try {
            auto mesh = std::make_unique<geometry::Mesh>(
                geometry::load_mesh(g.name, g.mesh_path, g.transform, g.weld_tolerance));
            mesh->restitution = g.restitution;
            mesh->friction = g.friction;
            mesh->sink = g.sink;
            for (const std::string& w : mesh->report.warnings) spdlog::warn("{}", w);
            I.meshes.push_back(std::move(mesh));
        } catch (const geometry::GeometryError& e) {
            fail_at(file, g.node["mesh"], fmt::format("geometry.{}: {}", g.name, e.what()));
        }
    }
    add_meshes_in_memory(I.meshes, options.meshes, file);
}

void Simulation::Impl::make_modules(const std::string& file) {
    Impl& I = *this;
    SceneDesc& S = I.scene;
    PluginRegistry& reg = PluginRegistry::global();
    // Module instances: types and schemas first, so transitions can be wired
    // (and hand-over geometry named) before anything is created.
    for (ModuleDesc& md : S.modules) {
        const LoadedModuleType* t = reg.find_type(md.type);
        if (!t) {
            std::vector<std::string> names;
            std::string all;
            for (const auto* x : reg.types()) {
                names.push_back(x->desc.type);
                all += (all.empty() ? "" : ", ") + std::string(x->desc.type);
            }
            std::string hint = closest_match(md.type, names);
            fail_at(file, md.config["type"],
                    fmt::format("modules.{}: unknown module type '{}'{} (loaded types: {})", md.name, md.type,
                                hint.empty() ? "" : " (did you mean '" + hint + "'?)", all.empty() ? "none" : all));
        }
        Schema schema;
        try {
            schema = Schema::from_descs(t->params.data(), static_cast<uint32_t>(t->params.size()));
        } catch (const std::invalid_argument& e) {
            throw PluginError(fmt::format("{}: module type '{}' has a broken schema: {}", t->plugin_path, md.type,
                                          e.what()));
        }
        schema.validate(md.config, file, "modules." + md.name, {"type"});
        auto m = std::unique_ptr<Module>(new Module());
        m->name_ = md.name;
        m->type_ = md.type;
        m->desc_ = t->desc;
        m->desc_.params = t->params.data();
        m->desc_.channels = t->channels.data();
        m->desc_.ports = t->ports.data();
        if (m->has_particles()) {
            try {
                m->store_ = std::make_unique<ParticleStore>(t->channels);
            } catch (const std::invalid_argument& e) {
                throw PluginError(fmt::format("module type '{}': {}", md.type, e.what()));
            }
        }
        m->host_ = std::make_unique<Module::HostContext>();
        m->host_->sim = &I;
        m->host_->module = m.get();
        m->host_->config = md.config;
        m->host_->prefix = "modules." + md.name;
        m->host_->exits.assign(t->ports.size(), nullptr);
        I.modules.push_back(std::move(m));
    }
}

void Simulation::Impl::create_instances(const std::string& file) {
    Impl& I = *this;
    SceneDesc& S = I.scene;
    // Create the instances.
    for (size_t mi = 0; mi < I.modules.size(); ++mi) {
        Module& m = *I.modules[mi];
        ftn_host& h = m.host_->host;
        fill_host_services(*m.host_);

        // Geometry that the targets of this module's hand-overs own (their
        // `geometry` parameter): through entry ports the module must let
        // particles cross it; through exit ports it says where water goes.
        std::vector<std::string> handover_names;
        for (const auto& t : I.transitions)
            if (t->from == &m) {
                YAML::Node g = find_path(t->to->host_->config, "geometry");
                if (g.IsDefined() && g.IsScalar() && I.mesh(g.Scalar())) handover_names.push_back(g.Scalar());
            }
        std::vector<const char*> handover;
        for (const std::string& s : handover_names) handover.push_back(s.c_str());

        ftn_create_info ci{};
        ci.struct_size = sizeof ci;
        ci.instance_name = m.name_.c_str();
        ci.dt = S.dt;
        for (int k = 0; k < 3; ++k) {
            ci.gravity[k] = S.gravity[k];
            ci.bounds_min[k] = S.bounds_min[k];
            ci.bounds_max[k] = S.bounds_max[k];
        }
        ci.seed = S.seed;
        ci.scene_dir = S.dir.c_str();
        ci.handover_geometries = handover.data();
        ci.handover_geometry_count = static_cast<uint32_t>(handover.size());
        ci.wind = S.wind;
        char err[2048] = {0};
        void* instance = nullptr;
        ftn_status st = m.desc_.create(&h, &ci, &instance, err, sizeof err);
        if (st != FTN_OK || !instance) {
            std::string message = *err ? err : "create failed";
            // A plugin's message may start with the location the host gave
            // it (config_location): use it as the error's place, once.
            const std::string prefix = file + ":";
            if (message.compare(0, prefix.size(), prefix) == 0) {
                int line = 0, column = 0, used = 0;
                if (std::sscanf(message.c_str() + prefix.size(), "%d:%d: %n", &line, &column, &used) == 2 && used > 0)
                    throw SceneError(file, line, column,
                                     fmt::format("modules.{} ({}): {}", m.name_, m.type_, message.substr(prefix.size() + used)));
            }
            YAML::Node node = m.host_->config;
            fail_at(file, node, fmt::format("modules.{} ({}): {}", m.name_, m.type_, message));
        }
        m.instance_ = instance;
    }
    I.ledger.start(I.modules);
    I.ledger.rest(I.modules);
}

void Simulation::Impl::bind_emitters(const std::string& file) {
    Impl& I = *this;
    SceneDesc& S = I.scene;
    // Emitters feed particle modules.
    uint32_t ei = 0;
    for (const EmitterDesc& e : S.emitters) {
        Module* m = I.find(e.module);
        if (!m) fail_at(file, e.node["module"], fmt::format("emitters.{}: unknown module '{}'", e.name, e.module));
        if (!m->has_particles())
            fail_at(file, e.node["module"], fmt::format("emitters.{}: module '{}' ({}) holds no particles", e.name,
                                                        e.module, m->type_));
        I.emitters.emplace_back(e, ei++);
        I.pools.push_back(nullptr);
        if (e.source.empty()) continue;
        // Recirculation: the source must be a pool that can give water, by
        // its capability (any module offering a heightfield with withdraw).
        Module* pool = I.find(e.source);
        if (!pool) fail_at(file, e.node["source"], fmt::format("emitters.{}.source: unknown module '{}'", e.name, e.source));
        const auto* api = static_cast<const ftn_heightfield_api*>(pool->capability(FTN_CAP_HEIGHTFIELD));
        if (!api)
            fail_at(file, e.node["source"],
                    fmt::format("emitters.{}.source: module '{}' ({}) is not a pool: it offers no heightfield ({}) to "
                                "draw water from",
                                e.name, e.source, pool->type_, FTN_CAP_HEIGHTFIELD));
        if (api->struct_size < offsetof(ftn_heightfield_api, withdraw) + sizeof api->withdraw || !api->withdraw)
            fail_at(file, e.node["source"],
                    fmt::format("emitters.{}.source: module '{}' ({}) cannot give water (its heightfield has no "
                                "withdraw; a plugin built before recirculation)",
                                e.name, e.source, pool->type_));
        I.pools.back() = pool;
    }
}

}  // namespace fountain
