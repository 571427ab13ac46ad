#include "fake_host.hpp"

#include "wave_module.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>

namespace fountain::wave::testing {

ftn_mesh OwnedMesh::view() const {
    ftn_mesh m{};
    m.struct_size = sizeof m;
    m.name = name.c_str();
    m.vertex_count = static_cast<uint32_t>(vertices.size() / 3);
    m.vertices = vertices.data();
    m.triangle_count = static_cast<uint32_t>(triangles.size() / 3);
    m.triangles = triangles.data();
    for (int k = 0; k < 3; ++k) {
        m.bounds_min[k] = 1e300;
        m.bounds_max[k] = -1e300;
    }
    for (size_t v = 0; v < vertices.size(); v += 3)
        for (int k = 0; k < 3; ++k) {
            m.bounds_min[k] = std::min(m.bounds_min[k], vertices[v + k]);
            m.bounds_max[k] = std::max(m.bounds_max[k], vertices[v + k]);
        }
    return m;
}

OwnedMesh box_mesh(const std::string& name, std::array<double, 3> lo, std::array<double, 3> hi) {
    OwnedMesh m{name, {}, {}};
    for (int v = 0; v < 8; ++v)
        m.vertices.insert(m.vertices.end(), {v & 1 ? hi[0] : lo[0], v & 2 ? hi[1] : lo[1], v & 4 ? hi[2] : lo[2]});
    m.triangles = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                   2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
    return m;
}

OwnedMesh quad_mesh(const std::string& name, double x0, double y0, double x1, double y1, double z) {
    return {name, {x0, y0, z, x1, y0, z, x1, y1, z, x0, y1, z}, {0, 1, 2, 0, 2, 3}};
}

ftn_step_info step_info(double dt, uint64_t k) {
    ftn_step_info s{};
    s.struct_size = sizeof s;
    s.dt = dt;
    s.time = static_cast<double>(k) * dt;
    s.step = k;
    s.seed = 7;
    s.gravity[2] = -9.81;
    return s;
}

FakeHost::FakeHost() {
    host_.struct_size = sizeof host_;
    host_.abi = {FTN_ABI_MAJOR, FTN_ABI_MINOR, FTN_ABI_PATCH};
    host_.ctx = this;
    host_.log = [](void* ctx, uint32_t, const char* msg) { static_cast<FakeHost*>(ctx)->log.emplace_back(msg); };
    host_.config_type = [](void* ctx, const char* path) -> uint32_t {
        auto& c = static_cast<FakeHost*>(ctx)->cfg_;
        auto it = c.find(path);
        return it == c.end() ? 0u : it->second.type;
    };
    host_.config_number = [](void* ctx, const char* path, double* out) {
        auto& c = static_cast<FakeHost*>(ctx)->cfg_;
        auto it = c.find(path);
        if (it == c.end() || !(it->second.type & (FTN_TYPE_NUMBER | FTN_TYPE_INTEGER))) return FTN_NOT_FOUND;
        *out = it->second.number;
        return FTN_OK;
    };
    host_.config_bool = [](void*, const char*, int*) { return FTN_NOT_FOUND; };
    host_.config_string = [](void* ctx, const char* path, const char** out) {
        auto& c = static_cast<FakeHost*>(ctx)->cfg_;
        auto it = c.find(path);
        if (it == c.end() || it->second.type != FTN_TYPE_STRING) return FTN_NOT_FOUND;
        *out = it->second.text.c_str();
        return FTN_OK;
    };
    host_.config_length = [](void* ctx, const char* path, size_t* out) {
        auto& c = static_cast<FakeHost*>(ctx)->cfg_;
        auto it = c.find(path);
        if (it == c.end() || it->second.type != FTN_TYPE_LIST) return FTN_NOT_FOUND;
        *out = it->second.length;
        return FTN_OK;
    };
    host_.config_location = [](void*, const char*) -> const char* { return "test.yaml:1:1"; };
    host_.geometry_count = [](void* ctx) {
        return static_cast<uint32_t>(static_cast<FakeHost*>(ctx)->meshes_.size());
    };
    host_.geometry_at = [](void* ctx, uint32_t i, ftn_mesh* out) {
        auto& m = static_cast<FakeHost*>(ctx)->meshes_;
        if (i >= m.size()) return FTN_NOT_FOUND;
        *out = m[i].view();
        return FTN_OK;
    };
    host_.geometry = [](void* ctx, const char* name, ftn_mesh* out) {
        for (const OwnedMesh& m : static_cast<FakeHost*>(ctx)->meshes_)
            if (m.name == name) {
                *out = m.view();
                return FTN_OK;
            }
        return FTN_NOT_FOUND;
    };
    host_.spawn = [](void* ctx, uint32_t port, size_t n, const double* p, const double* v, const double* m) {
        auto* self = static_cast<FakeHost*>(ctx);
        if (!self->connected_.count(port)) return FTN_NOT_CONNECTED;
        self->spawned.push_back({port, {p, p + 3 * n}, {v, v + 3 * n}, {m, m + n}});
        return FTN_OK;
    };
    host_.port_connected = [](void* ctx, uint32_t port) {
        return static_cast<int>(static_cast<FakeHost*>(ctx)->connected_.count(port));
    };
}

void FakeHost::set(const std::string& path, double v) {
    erase(path);
    cfg_[path] = {FTN_TYPE_NUMBER, v, "", 0};
}
void FakeHost::set(const std::string& path, const std::string& s) {
    erase(path);
    cfg_[path] = {FTN_TYPE_STRING, 0, s, 0};
}
void FakeHost::set(const std::string& path, const std::vector<double>& list) {
    erase(path);
    cfg_[path] = {FTN_TYPE_LIST, 0, "", list.size()};
    for (size_t k = 0; k < list.size(); ++k) cfg_[path + "[" + std::to_string(k) + "]"] = {FTN_TYPE_NUMBER, list[k], "", 0};
}
void FakeHost::set(const std::string& path, const std::vector<std::array<double, 2>>& points) {
    erase(path);
    cfg_[path] = {FTN_TYPE_LIST, 0, "", points.size()};
    for (size_t k = 0; k < points.size(); ++k) set(path + "[" + std::to_string(k) + "]", std::vector<double>{points[k][0], points[k][1]});
}
void FakeHost::map(const std::string& path) {
    erase(path);
    cfg_[path] = {FTN_TYPE_MAP, 0, "", 0};
}
void FakeHost::erase(const std::string& path) {
    for (auto it = cfg_.begin(); it != cfg_.end();) {
        const std::string& k = it->first;
        bool under = k == path || (k.size() > path.size() && k.compare(0, path.size(), path) == 0 &&
                                   (k[path.size()] == '[' || k[path.size()] == '.'));
        it = under ? cfg_.erase(it) : std::next(it);
    }
}

// Defaults in the forms the wave schema uses: a number, "[a, b]" or "{}".
void FakeHost::merge_defaults() {
    for (const sdk::Param& p : WaveModule::info().params) {
        if (!p.has_default || p.path.find("[]") != std::string::npos || cfg_.count(p.path)) continue;
        const std::string& d = p.default_yaml;
        if (d == "{}") {
            cfg_[p.path] = {FTN_TYPE_MAP, 0, "", 0};
        } else if (!d.empty() && d[0] == '[') {
            std::vector<double> v;
            std::stringstream ss(d.substr(1, d.size() - 2));
            for (std::string item; std::getline(ss, item, ',');) v.push_back(std::strtod(item.c_str(), nullptr));
            set(p.path, v);
        } else {
            set(p.path, std::strtod(d.c_str(), nullptr));
        }
    }
}

const ftn_host* FakeHost::host() {
    merge_defaults();
    return &host_;
}

ftn_create_info FakeHost::create_info(double dt, const std::vector<std::string>& handover) {
    handover_names_ = handover;
    handover_.clear();
    for (const std::string& s : handover_names_) handover_.push_back(s.c_str());
    ftn_create_info ci{};
    ci.struct_size = sizeof ci;
    ci.instance_name = "basin";
    ci.dt = dt;
    ci.gravity[2] = -9.81;
    ci.seed = 7;
    ci.scene_dir = ".";
    ci.handover_geometries = handover_.data();
    ci.handover_geometry_count = static_cast<uint32_t>(handover_.size());
    return ci;
}

double FakeHost::spawned_mass(uint32_t port) const {
    double s = 0;
    for (const Spawned& sp : spawned)
        if (sp.port == port)
            for (double m : sp.mass) s += m;
    return s;
}

}  // namespace fountain::wave::testing
