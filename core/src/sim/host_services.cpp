#include "sim/host_services.hpp"

#include "scene/config_tree.hpp"
#include "sim/simulation_impl.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fountain {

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
    // A flood (a level typed ten times too high, say) stops here with the
    // module's error, before the stores outgrow the machine's memory.
    if (!c->sim->particles_fit(n)) return FTN_OUT_OF_MEMORY;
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

void fill_host_services(Module::HostContext& c) {
    ftn_host& h = c.host;
    h.struct_size = sizeof h;
    h.abi = {FTN_ABI_MAJOR, FTN_ABI_MINOR, FTN_ABI_PATCH};
    h.ctx = &c;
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
}

}  // namespace fountain
