#include "module_host.hpp"

#include "sink_module.hpp"

#include <fmt/format.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>

namespace fountain::testing {

namespace {

constexpr const char* kFile = "test.yaml";

std::string sink_name(const SceneSettings& s, const std::string& port) { return s.name + "_" + port; }

YAML::Node vec3(const Eigen::Vector3d& v) {
    YAML::Node n(YAML::NodeType::Sequence);
    n.SetStyle(YAML::EmitterStyle::Flow);
    for (int k = 0; k < 3; ++k) n.push_back(fmt::format("{}", v[k]));
    return n;
}

Options options_for(const ftn_module_desc* type, std::vector<geometry::Mesh> meshes, const SceneSettings& scene) {
    Options o;
    o.load_builtin_plugins = false;
    o.threads = scene.threads;
    o.max_particles = scene.max_particles;
    o.meshes = std::move(meshes);
    o.module_types = {type, sink_module()};
    return o;
}

}  // namespace

// The module's log lines, caught from the host's logger while the host lives.
struct ModuleHost::LogCapture : spdlog::sinks::base_sink<std::mutex> {
    std::string prefix;
    std::vector<std::string> lines;
    void sink_it_(const spdlog::details::log_msg& msg) override {
        std::string text(msg.payload.data(), msg.payload.size());
        if (text.compare(0, prefix.size(), prefix) == 0) lines.push_back(text.substr(prefix.size()));
    }
    void flush_() override {}
};

std::string ModuleHost::scene_yaml(const ftn_module_desc* type, const ModuleConfig& config, const SceneSettings& s) {
    YAML::Node root(YAML::NodeType::Map);
    root["fountain"] = 1;
    YAML::Node sim = root["simulation"];
    sim["dt"] = fmt::format("{}", s.dt);
    sim["seed"] = std::to_string(s.seed);
    sim["gravity"] = vec3(s.gravity);
    sim["bounds"]["min"] = vec3(s.bounds_min);
    sim["bounds"]["max"] = vec3(s.bounds_max);
    if (!s.wind.empty()) sim["wind"] = YAML::Load(s.wind);
    YAML::Node m(YAML::NodeType::Map);
    m["type"] = type->type;
    YAML::Node own = YAML::Load(config.yaml());
    if (own.IsMap())
        for (auto it = own.begin(); it != own.end(); ++it) m[it->first.Scalar()] = it->second;
    root["modules"][s.name] = m;
    YAML::Node transitions(YAML::NodeType::Sequence);
    for (const auto& [port, geometry] : s.connect) {
        YAML::Node sink(YAML::NodeType::Map);
        sink["type"] = kSinkType;
        if (!geometry.empty()) sink["geometry"] = geometry;
        root["modules"][sink_name(s, port)] = sink;
        YAML::Node t(YAML::NodeType::Map);
        t.SetStyle(YAML::EmitterStyle::Flow);
        t["from"] = s.name;
        t["to"] = sink_name(s, port);
        t["on"] = port;
        transitions.push_back(t);
    }
    for (const std::string& geometry : s.handover) {
        const std::string name = s.name + "_feeds_" + geometry;
        YAML::Node sink(YAML::NodeType::Map);
        sink["type"] = kSinkType;
        sink["geometry"] = geometry;
        root["modules"][name] = sink;
        YAML::Node t(YAML::NodeType::Map);
        t.SetStyle(YAML::EmitterStyle::Flow);
        t["from"] = s.name;
        t["to"] = name;
        t["on"] = "catch";
        transitions.push_back(t);
    }
    root["transitions"] = transitions;  // only these: no default wiring
    YAML::Emitter e;
    e << root;
    return e.c_str();
}

ModuleHost::ModuleHost(const ftn_module_desc* type, const ModuleConfig& config, std::vector<geometry::Mesh> meshes,
                       const SceneSettings& scene)
    : logs_(std::make_shared<LogCapture>()), scene_(scene) {
    logs_->prefix = "[" + scene.name + "] ";
    spdlog::default_logger()->sinks().push_back(logs_);  // taken out again in the destructor
    try {
        sim_ = Simulation::from_yaml(scene_yaml(type, config, scene), kFile, ".",
                                     options_for(type, std::move(meshes), scene));
    } catch (...) {
        auto& sinks = spdlog::default_logger()->sinks();
        sinks.erase(std::remove_if(sinks.begin(), sinks.end(), [&](const auto& p) { return p == logs_; }),
                    sinks.end());
        throw;
    }
    module_ = sim_->module(scene.name);
    sim_->on_module_step = [this](Simulation&, Module& m) {
        if (&m != module_ || !m.particles()) return;
        const ParticleStore& s = *m.particles();
        const uint32_t* fate = const_cast<ParticleStore&>(s).fate();
        last_ = Fates{};
        last_.reported = s.fate_count();
        const double *x = s.position(), *v = s.velocity(), *mass = s.mass();
        for (size_t i = 0; i < s.size(); ++i) {
            if (fate[i] == FTN_FATE_STAY) continue;
            if (fate[i] == FTN_FATE_DRAINED) ++last_.drained;
            else if (fate[i] == FTN_FATE_CULLED) ++last_.culled;
            else ++last_.ports;
            left_.push_back({s.id()[i], fate[i], Eigen::Vector3d(x[3 * i], x[3 * i + 1], x[3 * i + 2]),
                             Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]), mass[i]});
        }
        total_.reported += last_.reported;
        total_.drained += last_.drained;
        total_.culled += last_.culled;
        total_.ports += last_.ports;
    };
}

ModuleHost::~ModuleHost() {
    sim_.reset();
    auto& sinks = spdlog::default_logger()->sinks();
    sinks.erase(std::remove_if(sinks.begin(), sinks.end(), [&](const auto& p) { return p == logs_; }),
                sinks.end());
}

std::string ModuleHost::create_error(const ftn_module_desc* type, const ModuleConfig& config,
                                     std::vector<geometry::Mesh> meshes, const SceneSettings& scene) {
    try {
        ModuleHost h(type, config, std::move(meshes), scene);
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

void ModuleHost::emit(size_t n, const double* position, const double* velocity, const double* mass, uint32_t origin,
                      const uint32_t* tags) {
    EmitFrom from;
    from.origin = origin;
    from.source = "test";
    from.tags = tags;
    sim_->emit(module_->name(), n, position, velocity, mass, from);
}

uint64_t ModuleHost::emit(const Eigen::Vector3d& x, const Eigen::Vector3d& v, double mass, uint32_t origin,
                          uint32_t tag) {
    emit(1, x.data(), v.data(), &mass, origin, tag ? &tag : nullptr);
    return particles().id()[count() - 1];
}

void ModuleHost::emit(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& v,
                      const std::vector<double>& mass) {
    if (x.size() != v.size() || x.size() != mass.size()) throw std::invalid_argument("emit: sizes differ");
    std::vector<double> p, u;
    for (size_t i = 0; i < x.size(); ++i) {
        p.insert(p.end(), {x[i].x(), x[i].y(), x[i].z()});
        u.insert(u.end(), {v[i].x(), v[i].y(), v[i].z()});
    }
    emit(x.size(), p.data(), u.data(), mass.data());
}

void ModuleHost::step() {
    last_ = Fates{};
    sim_->step();
}

void ModuleHost::run(int steps) {
    for (int i = 0; i < steps; ++i) step();
}

std::vector<uint32_t> ModuleHost::claim(uint32_t port, std::vector<double>& prev, std::vector<double>& pos,
                                        std::vector<double>& vel, std::vector<double>& mass, const char* source_type) {
    const ftn_module_desc& d = module_->desc();
    if (!d.claim) throw std::logic_error("claim: the module has no claim()");
    ftn_particles p{};
    p.struct_size = sizeof p;
    p.count = mass.size();
    p.position = pos.data();
    p.velocity = vel.data();
    p.mass = mass.data();
    p.position_prev = prev.data();
    std::vector<uint32_t> claims(mass.size(), 0);
    ftn_claim_info info{};
    info.struct_size = sizeof info;
    info.port = port;
    info.source = source_type;
    info.source_type = source_type;
    info.dt = sim_->dt();
    info.time = sim_->time();
    size_t claimed = 0;
    char err[1024] = "";
    if (d.claim(module_->instance(), &info, &p, claims.data(), &claimed, err, sizeof err) != FTN_OK)
        throw PluginError(std::string("claim failed: ") + err);
    const size_t nonzero = mass.size() - static_cast<size_t>(std::count(claims.begin(), claims.end(), 0u));
    if (nonzero != claimed) throw PluginError("claim: the count does not match the claims");
    return claims;
}

ftn_status ModuleHost::insert_unchecked(size_t first, size_t count, std::string* error) {
    ftn_insert_info info{};
    info.struct_size = sizeof info;
    info.origin = FTN_INSERT_EMITTER;
    info.source = "test";
    info.time = sim_->time();
    ftn_particles view = particles().view();
    char err[1024] = "";
    const ftn_status st = desc().insert(module_->instance(), &info, &view, first, count, err, sizeof err);
    if (error) *error = err;
    return st;
}

ftn_status ModuleHost::step_unchecked(std::string* error, uint32_t flags) {
    ftn_step_info info{};
    info.struct_size = sizeof info;
    info.flags = flags;
    // Its own clock, going on from the host's (which it does not move).
    info.dt = scene_.dt;
    info.step = static_cast<uint64_t>(std::llround(sim_->time() / scene_.dt)) + unchecked_steps_;
    info.time = static_cast<double>(info.step) * scene_.dt;
    info.seed = scene_.seed;
    for (int k = 0; k < 3; ++k) {
        info.gravity[k] = scene_.gravity[k];
        info.bounds_min[k] = scene_.bounds_min[k];
        info.bounds_max[k] = scene_.bounds_max[k];
    }
    ParticleStore* s = module_->particles();
    if (s) s->reset_fate();
    ftn_particles view{};
    if (s) view = s->view();
    char err[1024] = "";
    const ftn_status st = desc().step(module_->instance(), &info, s ? &view : nullptr, err, sizeof err);
    if (st == FTN_OK) ++unchecked_steps_;
    if (error) *error = err;
    return st;
}

Eigen::Vector3d ModuleHost::position(size_t i) const {
    const double* p = module_->particles()->position() + 3 * i;
    return {p[0], p[1], p[2]};
}
Eigen::Vector3d ModuleHost::velocity(size_t i) const {
    const double* p = module_->particles()->velocity() + 3 * i;
    return {p[0], p[1], p[2]};
}
Eigen::Vector3d ModuleHost::position_prev(size_t i) const {
    const ParticleStore& s = *module_->particles();
    const double* p = static_cast<const double*>(s.data(ParticleStore::PositionPrev)) + 3 * i;
    return {p[0], p[1], p[2]};
}
void ModuleHost::set_velocity(size_t i, const Eigen::Vector3d& v) {
    double* p = particles().velocity() + 3 * i;
    for (int k = 0; k < 3; ++k) p[k] = v[k];
}

const ParticleStore* ModuleHost::spawned(const std::string& port) const {
    for (Module* m : sim_->modules())
        if (m->type() == kSinkType && m->name() == module_->name() + "_" + port) return m->particles();
    return nullptr;
}

double ModuleHost::spawned_mass(const std::string& port) const {
    const ParticleStore* s = spawned(port);
    return s ? s->total_mass() : 0.0;
}

const std::vector<std::string>& ModuleHost::logs() const { return logs_->lines; }

}  // namespace fountain::testing
