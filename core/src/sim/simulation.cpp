#include "sim/simulation.hpp"

#include "plugin/plugin_loader.hpp"
#include "scene/config_tree.hpp"
#include "scene/scene.hpp"
#include "sim/emitter.hpp"
#include "sim/state_file.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace fountain {

SceneError::SceneError(std::string f, int l, int c, std::string m)
    : std::runtime_error(l > 0 ? fmt::format("{}:{}:{}: error: {}", f, l, c, m) : fmt::format("{}: error: {}", f, m)),
      file(std::move(f)),
      line(l),
      column(c),
      message(std::move(m)) {}

double Ledger::imbalance() const { return (emitted - alive - held - drained - culled) / std::max(emitted, 1e-30); }

// ---------------------------------------------------------------------------
// Internal state

namespace {

// One wired transition between two module instances.
struct Transition {
    std::string name;       // "film->spray"
    Module* from = nullptr;
    Module* to = nullptr;
    uint32_t port = 0;      // exit: port of `from`; entry: port of `to`
    bool entry = false;
    TransitionStats stats;
    // Extra channels both sides have (target index, source index).
    std::vector<std::pair<size_t, size_t>> shared_channels;
};

// Particles waiting to be inserted into `target` at the end of the step.
struct Batch {
    Module* target = nullptr;
    uint32_t origin = FTN_INSERT_TRANSFER;
    std::string source;
    std::vector<double> position, velocity, mass, prev;
    std::vector<uint64_t> id;
    std::vector<uint32_t> tags;
    std::vector<std::pair<size_t, std::vector<std::byte>>> extras;  // target channel, bytes
    size_t size() const { return mass.size(); }
};

}  // namespace

struct Module::HostContext {
    Simulation::Impl* sim = nullptr;
    Module* module = nullptr;
    YAML::Node config;
    std::string prefix;  // "modules.film"
    std::deque<std::string> strings;
    ftn_host host{};
    // exit port -> transition (nullptr if unwired)
    std::vector<Transition*> exits;
    bool warned_unwired = false;
};

struct Simulation::Impl {
    SceneDesc scene;
    Options options;
    std::unique_ptr<tbb::global_control> threads;
    std::vector<std::unique_ptr<geometry::Mesh>> meshes;
    std::vector<std::unique_ptr<Module>> modules;
    std::vector<std::unique_ptr<Transition>> transitions;
    std::vector<Emitter> emitters;
    std::vector<Batch> staged;
    std::vector<double> field_held0;  // per module (fields)
    double emitted = 0, drained = 0, culled = 0;
    uint64_t next_id = 1;
    uint64_t step_index = 0;
    double time = 0;
    int frame = 0;
    int steps_per_frame = 1;
    std::vector<uint32_t> claims;
    std::vector<std::vector<size_t>> per_port;  // scratch of route_exits: leavers per exit port
    std::vector<size_t> removed;                 // scratch: indices leaving a store
    EmittedBatch emitted_batch;

    Module* find(const std::string& name) const {
        for (const auto& m : modules)
            if (m->name_ == name) return m.get();
        return nullptr;
    }
    const geometry::Mesh* mesh(const std::string& name) const {
        for (const auto& m : meshes)
            if (m->name == name) return m.get();
        return nullptr;
    }
    ftn_step_info step_info() const {
        ftn_step_info s{};
        s.struct_size = sizeof s;
        s.dt = scene.dt;
        s.time = time;
        s.step = step_index;
        s.seed = scene.seed;
        for (int k = 0; k < 3; ++k) {
            s.gravity[k] = scene.gravity[k];
            s.bounds_min[k] = scene.bounds_min[k];
            s.bounds_max[k] = scene.bounds_max[k];
        }
        return s;
    }

    [[noreturn]] void module_failed(const Module& m, const char* what, const char* err) const {
        throw PluginError(fmt::format("module '{}' ({}): {} failed: {}", m.name_, m.type_, what,
                                      err && *err ? err : "no message"));
    }

    void insert(Module& target, size_t n, const double* pos, const double* vel, const double* mass, const double* prev,
                const uint64_t* ids, const uint32_t* tags, uint32_t origin, const std::string& source,
                const std::vector<std::pair<size_t, std::vector<std::byte>>>* extras = nullptr);
    void stage_from_store(Transition& t, ParticleStore& src, const std::vector<size_t>& which, const uint32_t* tags);
    void flush_staged();
    void route_exits(Module& m);
    void run_claims();
    void emit_from_emitters();
    // Everything from the parsed YAML to created modules and wired transitions.
    void build(YAML::Node root, const std::string& file, const std::string& base_dir);
};

// ---------------------------------------------------------------------------
// Host callbacks (the ftn_host vtable)

namespace {

Module::HostContext* ctx_of(void* ctx) { return static_cast<Module::HostContext*>(ctx); }

void host_log(void* ctx, uint32_t level, const char* message) {
    auto* c = ctx_of(ctx);
    std::string text = fmt::format("[{}] {}", c->module->name(), message ? message : "");
    switch (level) {
        case FTN_LOG_DEBUG: spdlog::debug(text); break;
        case FTN_LOG_INFO: spdlog::info(text); break;
        case FTN_LOG_WARNING: spdlog::warn(text); break;
        default: spdlog::error(text); break;
    }
}

uint32_t host_config_type(void* ctx, const char* path) {
    return value_type(find_path(ctx_of(ctx)->config, path ? path : ""));
}

ftn_status host_config_number(void* ctx, const char* path, double* out) {
    YAML::Node n = find_path(ctx_of(ctx)->config, path ? path : "");
    if (!(value_type(n) & FTN_TYPE_NUMBER)) return FTN_NOT_FOUND;
    *out = as_number("", n, path);
    return FTN_OK;
}

ftn_status host_config_bool(void* ctx, const char* path, int* out) {
    YAML::Node n = find_path(ctx_of(ctx)->config, path ? path : "");
    if (value_type(n) != FTN_TYPE_BOOL) return FTN_NOT_FOUND;
    *out = n.Scalar() == "true";
    return FTN_OK;
}

ftn_status host_config_string(void* ctx, const char* path, const char** out) {
    auto* c = ctx_of(ctx);
    YAML::Node n = find_path(c->config, path ? path : "");
    if (!n.IsDefined() || !n.IsScalar()) return FTN_NOT_FOUND;
    c->strings.push_back(n.Scalar());
    *out = c->strings.back().c_str();
    return FTN_OK;
}

ftn_status host_config_length(void* ctx, const char* path, size_t* out) {
    YAML::Node n = find_path(ctx_of(ctx)->config, path ? path : "");
    if (!n.IsDefined() || !(n.IsSequence() || n.IsMap())) return FTN_NOT_FOUND;
    *out = n.size();
    return FTN_OK;
}

const char* host_config_location(void* ctx, const char* path) {
    auto* c = ctx_of(ctx);
    YAML::Node n = find_path(c->config, path ? path : "");
    YAML::Mark m = n.IsDefined() ? n.Mark() : YAML::Mark::null_mark();
    if (!has_location(m)) m = c->config.Mark();
    c->strings.push_back(m.is_null() ? std::string() : location_string(c->sim->scene.file, m));
    return c->strings.back().c_str();
}

uint32_t host_geometry_count(void* ctx) { return static_cast<uint32_t>(ctx_of(ctx)->sim->meshes.size()); }

ftn_status host_geometry_at(void* ctx, uint32_t index, ftn_mesh* out) {
    auto& meshes = ctx_of(ctx)->sim->meshes;
    if (index >= meshes.size() || !out) return FTN_NOT_FOUND;
    ftn_mesh v = meshes[index]->view();
    std::memcpy(out, &v, std::min<size_t>(out->struct_size ? out->struct_size : sizeof v, sizeof v));
    return FTN_OK;
}

ftn_status host_geometry(void* ctx, const char* name, ftn_mesh* out) {
    auto& meshes = ctx_of(ctx)->sim->meshes;
    for (uint32_t i = 0; i < meshes.size(); ++i)
        if (name && meshes[i]->name == name) return host_geometry_at(ctx, i, out);
    return FTN_NOT_FOUND;
}

ftn_status host_spawn(void* ctx, uint32_t port, size_t n, const double* position, const double* velocity,
                      const double* mass) {
    auto* c = ctx_of(ctx);
    if (port >= c->exits.size()) return FTN_INVALID_ARGUMENT;
    Transition* t = c->exits[port];
    if (!t) return FTN_NOT_CONNECTED;
    if (n == 0) return FTN_OK;
    if (!position || !velocity || !mass) return FTN_INVALID_ARGUMENT;
    for (size_t i = 0; i < n; ++i) {
        if (!(mass[i] > 0) || !std::isfinite(mass[i])) return FTN_INVALID_ARGUMENT;
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(position[3 * i + k]) || !std::isfinite(velocity[3 * i + k])) return FTN_INVALID_ARGUMENT;
    }
    Batch b;
    b.target = t->to;
    b.origin = FTN_INSERT_TRANSFER;
    b.source = c->module->name();
    b.position.assign(position, position + 3 * n);
    b.velocity.assign(velocity, velocity + 3 * n);
    b.prev = b.position;
    b.mass.assign(mass, mass + n);
    for (size_t i = 0; i < n; ++i) {
        b.id.push_back(c->sim->next_id++);
        t->stats.mass += mass[i];
    }
    t->stats.count += n;
    c->sim->staged.push_back(std::move(b));
    return FTN_OK;
}

int host_port_connected(void* ctx, uint32_t port) {
    auto* c = ctx_of(ctx);
    if (port < c->exits.size() && c->exits[port]) return 1;
    for (const auto& t : c->sim->transitions)
        if (t->entry && t->to == c->module && t->port == port) return 1;
    return 0;
}

}  // namespace

// ---------------------------------------------------------------------------
// Module

const void* Module::capability(const char* id) const {
    if (!desc_.get_capability || !instance_) return nullptr;
    return desc_.get_capability(instance_, id);
}

double Module::mass() const {
    if (store_) return store_->total_mass();
    if (!desc_.field_mass) return 0.0;
    ftn_field_mass fm{};
    fm.struct_size = sizeof fm;
    desc_.field_mass(instance_, &fm);
    return fm.held;
}

// ---------------------------------------------------------------------------
// Moving particles between modules

void Simulation::Impl::insert(Module& target, size_t n, const double* pos, const double* vel, const double* mass,
                              const double* prev, const uint64_t* ids, const uint32_t* tags, uint32_t origin,
                              const std::string& source,
                              const std::vector<std::pair<size_t, std::vector<std::byte>>>* extras) {
    if (n == 0) return;
    ParticleStore& s = *target.store_;
    size_t first = s.append(n);
    std::memcpy(s.position() + 3 * first, pos, 3 * n * sizeof(double));
    std::memcpy(s.velocity() + 3 * first, vel, 3 * n * sizeof(double));
    std::memcpy(s.mass() + first, mass, n * sizeof(double));
    std::memcpy(s.position_prev() + 3 * first, prev ? prev : pos, 3 * n * sizeof(double));
    std::memcpy(s.id() + first, ids, n * sizeof(uint64_t));
    if (extras)
        for (const auto& [channel, bytes] : *extras) {
            size_t stride = s.channel(channel).stride();
            std::memcpy(static_cast<std::byte*>(s.data(channel)) + first * stride, bytes.data(), n * stride);
        }
    if (target.desc_.insert) {
        ftn_insert_info info{};
        info.struct_size = sizeof info;
        info.origin = origin;
        info.source = source.c_str();
        info.tags = tags;
        info.time = time;
        ftn_particles view = s.view();
        char err[1024] = {0};
        if (target.desc_.insert(target.instance_, &info, &view, first, n, err, sizeof err) != FTN_OK)
            module_failed(target, "insert", err);
    }
}

// Copy the listed particles of `src` (ascending indices; tags[k] for the
// k-th, or none) into a batch for t.to.
void Simulation::Impl::stage_from_store(Transition& t, ParticleStore& src, const std::vector<size_t>& which,
                                        const uint32_t* tags) {
    if (which.empty()) return;
    Batch b;
    b.target = t.to;
    b.source = t.from->name_;
    const size_t n = which.size();
    b.position.reserve(3 * n);
    b.velocity.reserve(3 * n);
    b.prev.reserve(3 * n);
    b.mass.reserve(n);
    b.id.reserve(n);
    for (const auto& sc : t.shared_channels) b.extras.push_back({sc.first, {}});
    const double *p = src.position(), *v = src.velocity(), *m = src.mass(), *pp = src.position_prev();
    const uint64_t* id = src.id();
    for (size_t i : which) {
        b.position.insert(b.position.end(), p + 3 * i, p + 3 * i + 3);
        b.velocity.insert(b.velocity.end(), v + 3 * i, v + 3 * i + 3);
        b.prev.insert(b.prev.end(), pp + 3 * i, pp + 3 * i + 3);
        b.mass.push_back(m[i]);
        b.id.push_back(id[i]);
        if (tags) b.tags.push_back(tags[i]);
        for (size_t k = 0; k < t.shared_channels.size(); ++k) {
            size_t sc = t.shared_channels[k].second;
            size_t stride = src.channel(sc).stride();
            const std::byte* data = static_cast<const std::byte*>(src.data(sc)) + i * stride;
            b.extras[k].second.insert(b.extras[k].second.end(), data, data + stride);
        }
        t.stats.count += 1;
        t.stats.mass += m[i];
    }
    staged.push_back(std::move(b));
}

void Simulation::Impl::flush_staged() {
    // Inserted in staging order: modules in scene order, particles in index order.
    std::vector<Batch> batches;
    batches.swap(staged);
    for (Batch& b : batches)
        insert(*b.target, b.size(), b.position.data(), b.velocity.data(), b.mass.data(), b.prev.data(), b.id.data(),
               b.tags.empty() ? nullptr : b.tags.data(), b.origin, b.source, &b.extras);
}

// One scan of the fates; everything after it is proportional to the
// particles that leave, not to the module's size.
void Simulation::Impl::route_exits(Module& m) {
    ParticleStore& s = *m.store_;
    if (s.fate_count() == 0 || s.size() == 0) return;
    const uint32_t* fate = s.fate();
    const uint32_t ports = m.desc_.port_count;
    removed.clear();
    per_port.resize(ports);
    for (auto& v : per_port) v.clear();
    const double* mass = s.mass();
    size_t unwired = 0;
    for (size_t i = 0; i < s.size(); ++i) {
        uint32_t f = fate[i];
        if (f == FTN_FATE_STAY) continue;
        removed.push_back(i);
        if (f == FTN_FATE_DRAINED) {
            drained += mass[i];
        } else if (f == FTN_FATE_CULLED) {
            culled += mass[i];
        } else if (f >= 1 && f <= ports) {
            if (m.host_->exits[f - 1]) {
                per_port[f - 1].push_back(i);
            } else {
                culled += mass[i];
                ++unwired;
            }
        } else {
            throw PluginError(fmt::format("module '{}' ({}): step set an invalid fate {} on particle {}", m.name_,
                                          m.type_, f, s.id()[i]));
        }
    }
    if (unwired && !m.host_->warned_unwired) {
        m.host_->warned_unwired = true;
        spdlog::warn("module '{}': {} particles left through a port no transition uses; they are culled", m.name_,
                     unwired);
    }
    for (uint32_t k = 0; k < ports; ++k) stage_from_store(*m.host_->exits[k], s, per_port[k], nullptr);
    s.remove(removed);
}

void Simulation::Impl::run_claims() {
    for (auto& tp : transitions) {
        Transition& t = *tp;
        if (!t.entry) continue;
        ParticleStore& src = *t.from->store_;
        if (src.size() == 0) continue;
        claims.assign(src.size(), 0);
        ftn_particles view = src.view();
        view.fate = nullptr;
        view.fate_count = nullptr;
        ftn_claim_info info{};
        info.struct_size = sizeof info;
        info.port = t.port;
        info.source = t.from->name_.c_str();
        info.source_type = t.from->type_.c_str();
        info.dt = scene.dt;
        info.time = time;
        size_t claimed = 0;
        char err[1024] = {0};
        if (t.to->desc_.claim(t.to->instance_, &info, &view, claims.data(), &claimed, err, sizeof err) != FTN_OK)
            module_failed(*t.to, "claim", err);
        if (claimed == 0) continue;
        removed.clear();
        for (size_t i = 0; i < src.size(); ++i)
            if (claims[i]) removed.push_back(i);
        if (t.to->has_particles()) {
            stage_from_store(t, src, removed, claims.data());
        } else {  // a field absorbed them inside claim()
            const double* m = src.mass();
            for (size_t i : removed) {
                t.stats.count += 1;
                t.stats.mass += m[i];
            }
        }
        src.remove(removed);
    }
}

void Simulation::Impl::emit_from_emitters() {
    for (Emitter& e : emitters) {
        e.emit(time, scene.dt, scene.seed, next_id, emitted_batch);
        size_t n = emitted_batch.size();
        if (!n) continue;
        std::vector<uint64_t> ids(n);
        for (size_t i = 0; i < n; ++i) ids[i] = next_id++;
        for (double m : emitted_batch.mass) emitted += m;
        Module* target = find(e.desc().module);
        // A nozzle's drops: into the target's channels of those names, where it has them.
        std::vector<std::pair<size_t, std::vector<std::byte>>> extras;
        const std::pair<const char*, const std::vector<double>*> drops[] = {
            {"diameter", &emitted_batch.diameter},
            {"drag_scale", &emitted_batch.drag_scale},
            {"breakup_age", &emitted_batch.breakup_age},
            {"white_water", &emitted_batch.white_water}};
        for (const auto& [name, values] : drops) {
            const size_t k = values->size() == n ? target->store_->find(name) : SIZE_MAX;
            if (k == SIZE_MAX || k < ParticleStore::StandardCount) continue;
            const ChannelBuffer& c = target->store_->channel(k);
            if (c.scalar != FTN_F64 || c.components != 1) continue;
            std::vector<std::byte> bytes(n * sizeof(double));
            std::memcpy(bytes.data(), values->data(), bytes.size());
            extras.emplace_back(k, std::move(bytes));
        }
        insert(*target, n, emitted_batch.position.data(), emitted_batch.velocity.data(), emitted_batch.mass.data(),
               nullptr, ids.data(), nullptr, FTN_INSERT_EMITTER, e.desc().name, extras.empty() ? nullptr : &extras);
    }
}

// ---------------------------------------------------------------------------
// Building a simulation from a scene

namespace {

std::vector<std::string> split_types(const char* s) {
    std::vector<std::string> out;
    if (!s) return out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

int find_port(const ftn_module_desc& d, const std::string& name, uint32_t kind) {
    for (uint32_t i = 0; i < d.port_count; ++i)
        if (d.ports[i].kind == kind && name == d.ports[i].name) return static_cast<int>(i);
    return -1;
}

}  // namespace

Simulation::Simulation() : impl_(std::make_unique<Impl>()) {}

Simulation::~Simulation() {
    if (!impl_) return;
    for (auto& m : impl_->modules)
        if (m->instance_) m->desc_.destroy(m->instance_);
}

std::unique_ptr<Simulation> Simulation::load(const std::string& scene_path, const Options& options) {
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

    // Transitions: as the scene lists them, or the module types' defaults.
    auto add_transition = [&](Module* from, Module* to, uint32_t port, bool entry, const YAML::Node& node) {
        auto t = std::make_unique<Transition>();
        t->from = from;
        t->to = to;
        t->port = port;
        t->entry = entry;
        t->name = from->name_ + "->" + to->name_;
        for (const auto& other : I.transitions)
            if (other->name == t->name) {
                t->name += ":" + std::string((entry ? to : from)->desc_.ports[port].name);
                break;
            }
        if (!entry) {
            if (!to->has_particles())
                fail_at(file, node, fmt::format("transition {}: '{}' is a field module and cannot receive particles "
                                                "through an exit port",
                                                t->name, to->name_));
            if (from->host_->exits[port])
                fail_at(file, node, fmt::format("transition {}: port '{}' of '{}' is already wired to '{}'", t->name,
                                                from->desc_.ports[port].name, from->name_,
                                                from->host_->exits[port]->to->name_));
            from->host_->exits[port] = t.get();
        } else {
            if (!from->has_particles())
                fail_at(file, node, fmt::format("transition {}: '{}' has no particles to offer to an entry port",
                                                t->name, from->name_));
            if (!to->desc_.claim)
                throw PluginError(fmt::format("module type '{}' declares entry port '{}' but no claim()", to->type_,
                                              to->desc_.ports[port].name));
        }
        // Shared extra channels are copied on hand-over; the rest get defaults.
        if (from->store_ && to->store_)
            for (size_t j = ParticleStore::StandardCount; j < to->store_->channel_count(); ++j) {
                const ChannelBuffer& tc = to->store_->channel(j);
                size_t k = from->store_->find(tc.name);
                if (k != SIZE_MAX && k >= ParticleStore::StandardCount &&
                    from->store_->channel(k).scalar == tc.scalar && from->store_->channel(k).components == tc.components)
                    t->shared_channels.push_back({j, k});
            }
        I.transitions.push_back(std::move(t));
    };

    if (S.transitions) {
        for (const TransitionDesc& td : *S.transitions) {
            Module* from = I.find(td.from);
            Module* to = I.find(td.to);
            if (!from) fail_at(file, td.node["from"], "transition: unknown module '" + td.from + "'");
            if (!to) fail_at(file, td.node["to"], "transition: unknown module '" + td.to + "'");
            if (from == to) fail_at(file, td.node, "transition: a module cannot hand water to itself");
            int exit_port = find_port(from->desc_, td.on, FTN_PORT_EXIT);
            int entry_port = find_port(to->desc_, td.on, FTN_PORT_ENTRY);
            if (exit_port >= 0) {
                add_transition(from, to, static_cast<uint32_t>(exit_port), false, td.node);
            } else if (entry_port >= 0) {
                add_transition(from, to, static_cast<uint32_t>(entry_port), true, td.node);
            } else {
                std::string ports;
                for (uint32_t i = 0; i < from->desc_.port_count; ++i)
                    if (from->desc_.ports[i].kind == FTN_PORT_EXIT)
                        ports += (ports.empty() ? "" : ", ") + std::string(from->desc_.ports[i].name);
                for (uint32_t i = 0; i < to->desc_.port_count; ++i)
                    if (to->desc_.ports[i].kind == FTN_PORT_ENTRY)
                        ports += (ports.empty() ? "" : ", ") + std::string(to->desc_.ports[i].name);
                fail_at(file, td.node["on"],
                        fmt::format("transition {}->{}: '{}' is neither an exit port of '{}' ({}) nor an entry port "
                                    "of '{}' ({}); ports that fit: {}",
                                    td.from, td.to, td.on, td.from, from->type_, td.to, to->type_,
                                    ports.empty() ? "none" : ports));
            }
        }
    } else {
        for (auto& mp : I.modules) {
            Module* m = mp.get();
            for (uint32_t p = 0; p < m->desc_.port_count; ++p) {
                const ftn_port_desc& port = m->desc_.ports[p];
                std::vector<std::string> peers = split_types(port.default_peers);
                for (auto& op : I.modules) {
                    Module* o = op.get();
                    if (o == m || std::find(peers.begin(), peers.end(), o->type_) == peers.end()) continue;
                    if (port.kind == FTN_PORT_EXIT && o->has_particles() && !m->host_->exits[p])
                        add_transition(m, o, p, false, m->host_->config);
                    else if (port.kind == FTN_PORT_ENTRY && o->has_particles())
                        add_transition(o, m, p, true, m->host_->config);
                }
            }
        }
        // Deterministic order: by source module, then target, in scene order.
        auto index_of = [&](const Module* m) {
            for (size_t i = 0; i < I.modules.size(); ++i)
                if (I.modules[i].get() == m) return i;
            return size_t(0);
        };
        std::stable_sort(I.transitions.begin(), I.transitions.end(), [&](const auto& a, const auto& b) {
            return std::pair(index_of(a->from), index_of(a->to)) < std::pair(index_of(b->from), index_of(b->to));
        });
    }

    // Create the instances.
    for (size_t mi = 0; mi < I.modules.size(); ++mi) {
        Module& m = *I.modules[mi];
        ftn_host& h = m.host_->host;
        h.struct_size = sizeof h;
        h.abi = {FTN_ABI_MAJOR, FTN_ABI_MINOR, FTN_ABI_PATCH};
        h.ctx = m.host_.get();
        h.log = host_log;
        h.config_type = host_config_type;
        h.config_number = host_config_number;
        h.config_bool = host_config_bool;
        h.config_string = host_config_string;
        h.config_length = host_config_length;
        h.config_location = host_config_location;
        h.geometry_count = host_geometry_count;
        h.geometry_at = host_geometry_at;
        h.geometry = host_geometry;
        h.spawn = host_spawn;
        h.port_connected = host_port_connected;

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
            YAML::Node node = m.host_->config;
            fail_at(file, node, fmt::format("modules.{} ({}): {}", m.name_, m.type_, *err ? err : "create failed"));
        }
        m.instance_ = instance;
    }
    I.field_held0.assign(I.modules.size(), 0.0);
    for (size_t i = 0; i < I.modules.size(); ++i)
        if (!I.modules[i]->has_particles()) I.field_held0[i] = I.modules[i]->mass();

    // Emitters feed particle modules.
    uint32_t ei = 0;
    for (const EmitterDesc& e : S.emitters) {
        Module* m = I.find(e.module);
        if (!m) fail_at(file, e.node["module"], fmt::format("emitters.{}: unknown module '{}'", e.name, e.module));
        if (!m->has_particles())
            fail_at(file, e.node["module"], fmt::format("emitters.{}: module '{}' ({}) holds no particles", e.name,
                                                        e.module, m->type_));
        I.emitters.emplace_back(e, ei++);
    }

    I.steps_per_frame = std::max(1, static_cast<int>(std::lround(1.0 / (S.frame_rate * S.dt))));
}

// ---------------------------------------------------------------------------
// Stepping

void Simulation::step() {
    Impl& I = *impl_;
    for (auto& e : script_emitters) e(*this, I.scene.dt);
    I.emit_from_emitters();

    ftn_step_info info = I.step_info();
    for (auto& mp : I.modules) {
        Module& m = *mp;
        char err[1024] = {0};
        ftn_status st;
        if (m.store_) {
            ParticleStore& s = *m.store_;
            s.reset_fate();
            if (!(m.desc_.flags & FTN_MODULE_WRITES_PREV) && s.size())
                std::memcpy(s.position_prev(), s.position(), 3 * s.size() * sizeof(double));
            ftn_particles view = s.view();
            st = m.desc_.step(m.instance_, &info, &view, err, sizeof err);
        } else {
            st = m.desc_.step(m.instance_, &info, nullptr, err, sizeof err);
        }
        if (st != FTN_OK) I.module_failed(m, "step", err);
    }
    for (auto& mp : I.modules)
        if (mp->store_) I.route_exits(*mp);
    I.run_claims();
    I.flush_staged();

    I.step_index += 1;
    I.time = static_cast<double>(I.step_index) * I.scene.dt;  // no accumulated rounding
    if (on_step) on_step(*this);
}

void Simulation::step_frame() {
    for (int i = 0; i < impl_->steps_per_frame; ++i) step();
    impl_->frame += 1;
}

double Simulation::time() const { return impl_->time; }
double Simulation::dt() const { return impl_->scene.dt; }
double Simulation::frame_rate() const { return impl_->scene.frame_rate; }
int Simulation::frame() const { return impl_->frame; }
int Simulation::frame_count() const {
    return static_cast<int>(std::lround(impl_->scene.duration * impl_->scene.frame_rate));
}
int Simulation::steps_per_frame() const { return impl_->steps_per_frame; }
uint64_t Simulation::seed() const { return impl_->scene.seed; }
const OutputSettings& Simulation::output() const { return impl_->scene.output; }
const std::string& Simulation::scene_path() const { return impl_->scene.file; }
const std::vector<std::unique_ptr<geometry::Mesh>>& Simulation::geometry() const { return impl_->meshes; }

std::vector<Module*> Simulation::modules() const {
    std::vector<Module*> out;
    for (const auto& m : impl_->modules) out.push_back(m.get());
    return out;
}

Module* Simulation::module(const std::string& name) const { return impl_->find(name); }

Ledger Simulation::ledger() const {
    const Impl& I = *impl_;
    Ledger l;
    l.emitted = I.emitted;
    l.drained = I.drained;
    l.culled = I.culled;
    for (size_t i = 0; i < I.modules.size(); ++i) {
        const Module& m = *I.modules[i];
        if (m.store_) {
            l.alive += m.store_->total_mass();
        } else if (m.desc_.field_mass) {
            ftn_field_mass fm{};
            fm.struct_size = sizeof fm;
            m.desc_.field_mass(m.instance_, &fm);
            l.held += fm.held - I.field_held0[i];
            l.drained += fm.drained;
        }
    }
    return l;
}

std::vector<TransitionStats> Simulation::transitions() const {
    std::vector<TransitionStats> out;
    for (const auto& t : impl_->transitions) {
        TransitionStats s = t->stats;
        s.name = t->name;
        out.push_back(s);
    }
    return out;
}

nlohmann::ordered_json Simulation::stats() const {
    const Impl& I = *impl_;
    nlohmann::ordered_json j;
    j["frame"] = I.frame;
    j["time"] = I.time;
    nlohmann::ordered_json mods = nlohmann::ordered_json::object();
    for (size_t i = 0; i < I.modules.size(); ++i) {
        const Module& m = *I.modules[i];
        nlohmann::ordered_json r;
        r["type"] = m.type_;
        r["particles"] = m.store_ ? m.store_->size() : 0;
        r["mass"] = m.store_ ? m.store_->total_mass() : m.mass() - I.field_held0[i];
        mods[m.name_] = r;
    }
    j["modules"] = mods;
    nlohmann::ordered_json tr = nlohmann::ordered_json::object();
    for (const auto& t : I.transitions) tr[t->name] = {{"count", t->stats.count}, {"mass", t->stats.mass}};
    j["transitions"] = tr;
    Ledger l = ledger();
    j["ledger"] = {{"emitted", l.emitted}, {"alive", l.alive},     {"held", l.held},
                   {"drained", l.drained}, {"culled", l.culled}, {"imbalance", l.imbalance()}};
    return j;
}

void Simulation::emit(const std::string& name, size_t n, const double* position, const double* velocity,
                      const double* mass) {
    Impl& I = *impl_;
    Module* m = I.find(name);
    if (!m) throw std::invalid_argument("emit: unknown module '" + name + "'");
    if (!m->store_) throw std::invalid_argument("emit: module '" + name + "' (" + m->type_ + ") holds no particles");
    for (size_t i = 0; i < n; ++i) {
        if (!(mass[i] > 0) || !std::isfinite(mass[i]))
            throw std::invalid_argument(fmt::format("emit: mass[{}] = {} must be positive and finite", i, mass[i]));
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(position[3 * i + k]) || !std::isfinite(velocity[3 * i + k]))
                throw std::invalid_argument(fmt::format("emit: particle {} has a non-finite position or velocity", i));
    }
    std::vector<uint64_t> ids(n);
    for (size_t i = 0; i < n; ++i) ids[i] = I.next_id++;
    I.insert(*m, n, position, velocity, mass, nullptr, ids.data(), nullptr, FTN_INSERT_SCRIPT, "script");
    for (size_t i = 0; i < n; ++i) I.emitted += mass[i];
}

// ---------------------------------------------------------------------------
// Plugin listing

std::vector<ModuleTypeInfo> list_module_types(const Options& options) {
    PluginRegistry& reg = PluginRegistry::global();
    for (const std::string& p : options.plugin_paths) reg.load_path(p);
    if (options.load_builtin_plugins) reg.load_defaults();
    std::vector<ModuleTypeInfo> out;
    for (const LoadedModuleType* t : reg.types())
        out.push_back({t->desc.type, t->desc.id, t->plugin_name, t->plugin_path, t->desc.version, &t->desc});
    return out;
}

nlohmann::json module_types_json(const Options& options) {
    nlohmann::json arr = nlohmann::json::array();
    for (const ModuleTypeInfo& t : list_module_types(options)) {
        const LoadedModuleType* lt = PluginRegistry::global().find_type(t.type);
        nlohmann::json params = nlohmann::json::array();
        for (const ftn_param_desc& p : lt->params) {
            nlohmann::json pj = {{"path", p.path},
                                 {"types", type_name(p.types)},
                                 {"unit", p.unit ? p.unit : ""},
                                 {"doc", p.doc ? p.doc : ""}};
            pj["default"] = p.default_yaml ? nlohmann::json(p.default_yaml) : nlohmann::json(nullptr);
            if (p.has_range) pj["range"] = {p.min, p.max};
            if (p.length) pj["length"] = p.length;
            if (!p.default_yaml && !p.optional) pj["required"] = true;
            params.push_back(pj);
        }
        nlohmann::json ports = nlohmann::json::array();
        for (const ftn_port_desc& p : lt->ports)
            ports.push_back({{"name", p.name},
                             {"kind", p.kind == FTN_PORT_EXIT ? "exit" : "entry"},
                             {"default_peers", p.default_peers ? p.default_peers : ""},
                             {"doc", p.doc ? p.doc : ""}});
        nlohmann::json channels = nlohmann::json::array();
        for (const ftn_channel_desc& c : lt->channels)
            channels.push_back({{"name", c.name}, {"components", c.components}, {"doc", c.doc ? c.doc : ""}});
        arr.push_back({{"type", t.type},
                       {"id", t.id},
                       {"version", version_string(t.version)},
                       {"plugin", t.plugin},
                       {"path", t.path},
                       {"kind", lt->desc.kind == FTN_MODULE_PARTICLES ? "particles" : "field"},
                       {"doc", lt->desc.doc ? lt->desc.doc : ""},
                       {"parameters", params},
                       {"ports", ports},
                       {"channels", channels}});
    }
    return arr;
}

void load_plugin_globally(const std::string& path) { PluginRegistry::global().load_path(path); }

// ---------------------------------------------------------------------------
// Restarts

namespace {

// What must match between the saving and the loading simulation: the scene
// as validated (defaults and --set applied) without its duration and output
// section, the seed, and the meshes' welded geometry.
uint64_t state_fingerprint(const Simulation::Impl& I) {
    uint64_t h = 1469598103934665603ull;  // FNV-1a
    auto mix = [&h](const void* data, size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    };
    YAML::Node root = YAML::Clone(I.scene.root);
    root.remove("output");
    if (root["simulation"].IsMap()) root["simulation"].remove("duration");
    YAML::Emitter e;
    e << root;
    mix(e.c_str(), e.size());
    mix(&I.scene.seed, sizeof I.scene.seed);
    for (const auto& m : I.meshes) {
        mix(m->name.data(), m->name.size());
        mix(m->vertices.data(), m->vertices.size() * sizeof(double));
        mix(m->triangles.data(), m->triangles.size() * sizeof(uint32_t));
    }
    return h;
}

}  // namespace

void Simulation::check_restartable() const {
    for (const auto& m : impl_->modules)
        if (!m->desc_.save_state || !m->desc_.load_state)
            throw PluginError(fmt::format("module '{}' ({}) cannot save its state for a restart: its plugin has no "
                                          "save_state/load_state (built against plugin ABI 1.0, or not written yet)",
                                          m->name_, m->type_));
}

void Simulation::save_state(const std::string& path) const {
    const Impl& I = *impl_;
    check_restartable();
    StateBytes b;
    b.raw(kStateMagic, sizeof kStateMagic);
    b.value(kStateVersion);
    b.value(state_fingerprint(I));
    b.value(I.step_index);
    b.value(static_cast<int64_t>(I.frame));
    b.value(I.emitted), b.value(I.drained), b.value(I.culled);
    b.value(I.next_id);
    b.value(static_cast<uint64_t>(I.modules.size()));
    for (size_t i = 0; i < I.modules.size(); ++i) {
        const Module& m = *I.modules[i];
        b.string(m.name_);
        b.value(I.field_held0[i]);
        const ParticleStore* st = m.store_.get();
        b.value(static_cast<uint64_t>(st ? st->size() : 0));
        b.value(static_cast<uint64_t>(st ? st->channel_count() : 0));
        for (size_t c = 0; st && c < st->channel_count(); ++c) {
            const ChannelBuffer& ch = st->channel(c);
            b.string(ch.name);
            b.value(ch.scalar), b.value(ch.components);
            b.blob(st->data(c), st->size() * ch.stride());
        }
        StateBytes own;
        ftn_state_writer w{sizeof w, &own,
                           [](void* ctx, const void* data, size_t n) { static_cast<StateBytes*>(ctx)->raw(data, n); }};
        char err[1024] = {0};
        if (m.desc_.save_state(m.instance_, &w, err, sizeof err) != FTN_OK) I.module_failed(m, "save_state", err);
        b.blob(own.bytes.data(), own.bytes.size());
    }
    b.value(static_cast<uint64_t>(I.emitters.size()));
    for (const Emitter& e : I.emitters) b.string(e.desc().name), b.value(e.due());
    b.value(static_cast<uint64_t>(I.transitions.size()));
    for (const auto& t : I.transitions) b.string(t->name), b.value(t->stats.count), b.value(t->stats.mass);
    write_state_file(path, b.bytes);
}

void Simulation::load_state(const std::string& path) {
    Impl& I = *impl_;
    if (I.step_index != 0) throw std::runtime_error(path + ": a state loads only into a simulation that has not stepped");
    StateCursor c(path, read_state_file(path));
    if (c.remaining() < sizeof kStateMagic ||
        std::memcmp(c.take(sizeof kStateMagic, "the header"), kStateMagic, sizeof kStateMagic) != 0)
        c.fail("it does not start like one");
    uint32_t version = c.value<uint32_t>("the header");
    if (version != kStateVersion)
        c.fail(fmt::format("format version {}, this build reads version {}", version, kStateVersion));
    if (c.value<uint64_t>("the header") != state_fingerprint(I))
        c.fail(fmt::format("it was saved from another scene than {} (or other geometry, seed or --set values; only "
                           "simulation.duration and output may differ)",
                           I.scene.file));
    check_restartable();
    // Read and check everything before changing anything, so a bad file
    // leaves the simulation as it was loaded. (Only a module refusing its
    // own part, which a state of the same scene never makes it do, can
    // leave it half loaded; the error says so.)
    uint64_t step_index = c.value<uint64_t>("the clock");
    int64_t frame = c.value<int64_t>("the clock");
    double emitted = c.value<double>("the ledger"), drained = c.value<double>("the ledger"),
           culled = c.value<double>("the ledger");
    uint64_t next_id = c.value<uint64_t>("the ids");
    if (c.value<uint64_t>("the modules") != I.modules.size()) c.fail("it holds another number of modules");
    struct Part {
        size_t size = 0;
        std::vector<std::pair<const unsigned char*, size_t>> channels;
        const unsigned char* own = nullptr;
        size_t own_size = 0;
        double held0 = 0;
    };
    std::vector<Part> parts(I.modules.size());
    for (size_t i = 0; i < I.modules.size(); ++i) {
        const Module& m = *I.modules[i];
        Part& p = parts[i];
        if (c.string("a module name") != m.name_) c.fail(fmt::format("module {} is not '{}'", i, m.name_));
        p.held0 = c.value<double>("a module");
        p.size = c.value<uint64_t>("a module");
        uint64_t nch = c.value<uint64_t>("a module");
        const ParticleStore* st = m.store_.get();
        if (nch != (st ? st->channel_count() : 0)) c.fail(fmt::format("module '{}' has other channels", m.name_));
        for (size_t k = 0; k < nch; ++k) {
            const ChannelBuffer& ch = st->channel(k);
            std::string name = c.string("a channel");
            uint32_t scalar = c.value<uint32_t>("a channel"), components = c.value<uint32_t>("a channel");
            if (name != ch.name || scalar != ch.scalar || components != ch.components)
                c.fail(fmt::format("module '{}': channel {} is '{}', expected '{}'", m.name_, k, name, ch.name));
            size_t n = 0;
            const unsigned char* data = c.blob("a channel", &n);
            if (n != p.size * ch.stride()) c.fail(fmt::format("module '{}': channel '{}' has the wrong size", m.name_, name));
            p.channels.emplace_back(data, n);
        }
        p.own = c.blob("a module's own state", &p.own_size);
    }
    if (c.value<uint64_t>("the emitters") != I.emitters.size()) c.fail("it holds another number of emitters");
    std::vector<double> due(I.emitters.size());
    for (size_t i = 0; i < I.emitters.size(); ++i) {
        if (c.string("an emitter") != I.emitters[i].desc().name) c.fail("its emitters differ");
        due[i] = c.value<double>("an emitter");
    }
    if (c.value<uint64_t>("the transitions") != I.transitions.size()) c.fail("its transitions differ");
    std::vector<TransitionStats> tstats(I.transitions.size());
    for (size_t i = 0; i < I.transitions.size(); ++i) {
        if (c.string("a transition") != I.transitions[i]->name) c.fail("its transitions differ");
        tstats[i].count = c.value<uint64_t>("a transition");
        tstats[i].mass = c.value<double>("a transition");
    }
    if (!c.at_end()) c.fail("bytes follow its end");

    for (size_t i = 0; i < I.modules.size(); ++i) {
        Module& m = *I.modules[i];
        const Part& p = parts[i];
        char err[1024] = {0};
        if (m.desc_.load_state(m.instance_, p.own, p.own_size, err, sizeof err) != FTN_OK)
            throw PluginError(fmt::format("{}: module '{}' ({}) cannot load its saved state: {} (the simulation is "
                                          "now partly loaded: load the scene again)",
                                          path, m.name_, m.type_, *err ? err : "no message"));
        if (ParticleStore* st = m.store_.get()) {
            st->clear();
            st->append(p.size);
            for (size_t k = 0; k < p.channels.size(); ++k)
                if (p.channels[k].second) std::memcpy(st->data(k), p.channels[k].first, p.channels[k].second);
        }
        I.field_held0[i] = p.held0;
    }
    for (size_t i = 0; i < I.emitters.size(); ++i) I.emitters[i].set_due(due[i]);
    for (size_t i = 0; i < I.transitions.size(); ++i) {
        I.transitions[i]->stats.count = tstats[i].count;
        I.transitions[i]->stats.mass = tstats[i].mass;
    }
    I.step_index = step_index;
    I.time = static_cast<double>(step_index) * I.scene.dt;  // as step() computes it
    I.frame = static_cast<int>(frame);
    I.emitted = emitted, I.drained = drained, I.culled = culled;
    I.next_id = next_id;
}

}  // namespace fountain
