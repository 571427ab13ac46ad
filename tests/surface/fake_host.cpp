#include "fake_host.hpp"

#include <cstdlib>

namespace fountain::surface::testing {

FakeHost::FakeHost() {
    // The pre-film tests pin the report's laws; film tests set "model" to "film".
    config_["model"] = {FTN_TYPE_STRING, 0, "report"};
    host_.struct_size = sizeof host_;
    host_.abi = {FTN_ABI_MAJOR, FTN_ABI_MINOR, FTN_ABI_PATCH};
    host_.ctx = this;
    host_.log = [](void* ctx, uint32_t, const char* msg) { self(ctx).logs_.push_back(msg); };
    host_.config_type = [](void* ctx, const char* path) -> uint32_t {
        auto it = self(ctx).config_.find(path);
        return it == self(ctx).config_.end() ? 0u : it->second.type;
    };
    host_.config_number = [](void* ctx, const char* path, double* out) {
        auto it = self(ctx).config_.find(path);
        if (it == self(ctx).config_.end() || !(it->second.type & (FTN_TYPE_NUMBER | FTN_TYPE_INTEGER)))
            return FTN_NOT_FOUND;
        *out = it->second.number;
        return FTN_OK;
    };
    host_.config_bool = [](void*, const char*, int*) { return FTN_NOT_FOUND; };
    host_.config_string = [](void* ctx, const char* path, const char** out) {
        auto it = self(ctx).config_.find(path);
        if (it == self(ctx).config_.end() || it->second.type != FTN_TYPE_STRING) return FTN_NOT_FOUND;
        *out = it->second.text.c_str();
        return FTN_OK;
    };
    host_.config_length = [](void*, const char*, size_t*) { return FTN_NOT_FOUND; };
    host_.config_location = [](void* ctx, const char* path) -> const char* {
        auto& loc = self(ctx).locations_[path];
        loc = std::string("test.yaml:") + path;
        return loc.c_str();
    };
    host_.geometry_count = [](void* ctx) { return uint32_t(self(ctx).meshes_.size()); };
    host_.geometry_at = [](void* ctx, uint32_t index, ftn_mesh* out) {
        auto it = self(ctx).meshes_.begin();
        if (index >= self(ctx).meshes_.size()) return FTN_NOT_FOUND;
        std::advance(it, index);
        *out = it->second.view();
        return FTN_OK;
    };
    host_.geometry = [](void* ctx, const char* name, ftn_mesh* out) {
        auto it = self(ctx).meshes_.find(name);
        if (it == self(ctx).meshes_.end()) return FTN_NOT_FOUND;
        *out = it->second.view();
        return FTN_OK;
    };
    host_.spawn = [](void*, uint32_t, size_t, const double*, const double*, const double*) {
        return FTN_NOT_CONNECTED;
    };
    host_.port_connected = [](void*, uint32_t) { return 1; };
}

void FakeHost::set(const std::string& path, double value) { config_[path] = {FTN_TYPE_NUMBER, value, ""}; }
void FakeHost::set(const std::string& path, const std::string& value) { config_[path] = {FTN_TYPE_STRING, 0, value}; }

void FakeHost::add_geometry(const std::string& name, geometry::Mesh mesh) {
    mesh.name = name;
    meshes_.insert_or_assign(name, std::move(mesh));
    set("geometry", name);
}

void FakeHost::merge_defaults(const ftn_module_desc& desc) {
    for (uint32_t i = 0; i < desc.param_count; ++i) {
        const ftn_param_desc& p = desc.params[i];
        if (!p.default_yaml || config_.count(p.path)) continue;
        std::string def = p.default_yaml;
        if (p.types & FTN_TYPE_MAP) config_[p.path] = {FTN_TYPE_MAP, 0, ""};
        else if (p.types & (FTN_TYPE_NUMBER | FTN_TYPE_INTEGER)) config_[p.path] = {p.types, std::strtod(def.c_str(), nullptr), ""};
        else config_[p.path] = {FTN_TYPE_STRING, 0, def};
    }
}

}  // namespace fountain::surface::testing
