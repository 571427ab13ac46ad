#include "fake_host.hpp"

#include <cstdlib>
#include <stdexcept>

namespace fountain::spray::kit {

FakeHost::FakeHost() {
    host_.struct_size = sizeof host_;
    host_.abi = {FTN_ABI_MAJOR, FTN_ABI_MINOR, FTN_ABI_PATCH};
    host_.ctx = this;
    host_.log = [](void* ctx, uint32_t level, const char* msg) { self(ctx).logs_.emplace_back(level, msg); };
    host_.config_type = [](void* ctx, const char* path) -> uint32_t {
        const Value* v = self(ctx).find(path);
        return v ? v->type : 0;
    };
    host_.config_number = [](void* ctx, const char* path, double* out) {
        const Value* v = self(ctx).find(path);
        if (!v || !(v->type & (FTN_TYPE_NUMBER | FTN_TYPE_INTEGER))) return FTN_NOT_FOUND;
        *out = v->number;
        return FTN_OK;
    };
    host_.config_bool = [](void* ctx, const char* path, int* out) {
        const Value* v = self(ctx).find(path);
        if (!v || v->type != FTN_TYPE_BOOL) return FTN_NOT_FOUND;
        *out = v->flag;
        return FTN_OK;
    };
    host_.config_string = [](void* ctx, const char* path, const char** out) {
        const Value* v = self(ctx).find(path);
        if (!v || v->type != FTN_TYPE_STRING) return FTN_NOT_FOUND;
        *out = v->text.c_str();
        return FTN_OK;
    };
    host_.config_length = [](void* ctx, const char* path, size_t* out) {
        const Value* v = self(ctx).find(path);
        if (!v || v->type != FTN_TYPE_LIST) return FTN_NOT_FOUND;
        *out = v->length;
        return FTN_OK;
    };
    host_.config_location = [](void*, const char* path) -> const char* { return path ? "test.yaml:1:1" : ""; };
    host_.geometry_count = [](void* ctx) { return uint32_t(self(ctx).meshes_.size()); };
    host_.geometry_at = [](void* ctx, uint32_t i, ftn_mesh* out) {
        FakeHost& h = self(ctx);
        if (i >= h.meshes_.size()) return FTN_NOT_FOUND;
        *out = h.meshes_[i].view();
        return FTN_OK;
    };
    host_.geometry = [](void* ctx, const char* name, ftn_mesh* out) {
        for (const TestMesh& m : self(ctx).meshes_)
            if (m.name == name) {
                *out = m.view();
                return FTN_OK;
            }
        return FTN_NOT_FOUND;
    };
    host_.spawn = [](void*, uint32_t, size_t, const double*, const double*, const double*) {
        return FTN_NOT_CONNECTED;
    };
    host_.port_connected = [](void*, uint32_t) { return 0; };
}

const FakeHost::Value* FakeHost::find(const char* path) const {
    auto it = config_.find(path);
    return it == config_.end() ? nullptr : &it->second;
}

void FakeHost::set_number(const std::string& path, double v) { config_[path] = Value{FTN_TYPE_NUMBER, v}; }
void FakeHost::set_bool(const std::string& path, bool v) { config_[path] = Value{FTN_TYPE_BOOL, 0, v}; }
void FakeHost::set_string(const std::string& path, const std::string& v) {
    config_[path] = Value{FTN_TYPE_STRING, 0, false, v};
}
void FakeHost::set_list(const std::string& path, size_t n) { config_[path] = Value{FTN_TYPE_LIST, 0, false, "", n}; }
void FakeHost::set_map(const std::string& path) { config_[path] = Value{FTN_TYPE_MAP}; }

// Understands the defaults the spray schema uses: "{}", true/false, numbers.
void FakeHost::apply_defaults(const ftn_module_desc& desc) {
    for (uint32_t i = 0; i < desc.param_count; ++i) {
        const ftn_param_desc& p = desc.params[i];
        const std::string path = p.path;
        if (!p.default_yaml || path.find("[]") != std::string::npos || config_.count(path)) continue;
        const std::string def = p.default_yaml;
        if (def == "{}") {
            set_map(path);
        } else if (def == "true" || def == "false") {
            set_bool(path, def == "true");
        } else {
            char* end = nullptr;
            const double v = std::strtod(def.c_str(), &end);
            if (end == def.c_str() || *end != '\0')
                throw std::runtime_error("FakeHost: cannot read default '" + def + "' of '" + path + "'");
            set_number(path, v);
        }
    }
}

void FakeHost::add_geometry(TestMesh mesh) { meshes_.push_back(std::move(mesh)); }

}  // namespace fountain::spray::kit
