#include "output/manifest.hpp"

#include "output/safe_file.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>

namespace fountain::output {

std::pair<int, int> Manifest::time_codes() const {
    // The run writes frames first_frame + 1 .. last_frame (after each step).
    int start = -1, end = -1;
    for (int f = run.first_frame + 1; f <= run.last_frame; ++f)
        if (f % every == 0) {
            if (start < 0) start = f;
            end = f;
        }
    if (!frames.empty()) {
        start = start < 0 ? frames.front() : std::min(start, frames.front());
        end = std::max(end, frames.back());
    }
    if (start < 0) start = end = run.first_frame;
    return {start, end};
}

std::string Manifest::json() const {
    using nlohmann::ordered_json;
    ordered_json j;
    j["format"] = "fountain-output";
    j["version"] = 1;
    j["frame_rate"] = run.frame_rate;
    j["dt"] = run.dt;
    j["every"] = every;
    j["frames"] = frames;
    const auto [start, end] = time_codes();
    j["time_codes"] = {{"start", start}, {"end", end}};
    ordered_json modules = ordered_json::object();
    for (const ModuleInfo& m : run.modules) {
        ordered_json e;
        e["type"] = m.type;
        if (!m.geometry.empty()) e["geometry"] = m.geometry;
        e["capabilities"] = m.capabilities;
        if (m.density) e["density"] = *m.density;
        modules[m.name] = e;
    }
    j["modules"] = modules;
    ordered_json geometry = ordered_json::object();
    for (const ManifestGeometry& g : this->geometry) {
        ordered_json e = {{"file", g.file}};
        if (!g.wetmap_module.empty()) e["wetmap_module"] = g.wetmap_module;
        geometry[g.name] = e;
    }
    j["geometry"] = geometry;
    const CameraInfo& c = camera;
    j["camera"] = {{"eye", {c.eye[0], c.eye[1], c.eye[2]}},
                   {"target", {c.target[0], c.target[1], c.target[2]}},
                   {"up", {c.up[0], c.up[1], c.up[2]}},
                   {"fov", c.fov},
                   {"size", {c.width, c.height}}};
    ordered_json files = ordered_json::object();
    for (const auto& [key, pattern] : this->files) files[key] = pattern;
    j["files"] = files;
    if (film_min_thickness) j["film_mesh"] = {{"min_thickness", *film_min_thickness}};
    return j.dump(1) + "\n";
}

void Manifest::write(const std::filesystem::path& out_dir) const {
    SafeFile file(out_dir / "fountain.json");
    file.write(json());
    file.commit();
}

std::vector<std::pair<std::string, std::string>> output_file_patterns(const OutputSettings& s) {
    std::vector<std::pair<std::string, std::string>> f;
    if (s.preview.enabled) f.emplace_back("preview", "preview/frame_{frame:04d}.png");
    if (s.spray_vdb.enabled) f.emplace_back("spray_vdb", "spray/spray_{frame:04d}.vdb");
    if (s.spray_vdb.enabled && s.spray_vdb.mesh) f.emplace_back("spray_mesh", "spray/spray_{frame:04d}.ply");
    if (s.particles) f.emplace_back("particles", "particles/{module}_{frame:04d}.ply");
    if (s.film_mesh.enabled) f.emplace_back("film_mesh", "film/{module}_{frame:04d}.ply");
    if (s.pool_mesh) f.emplace_back("pool_mesh", "pool/{module}_{frame:04d}.ply");
    if (s.wetmap) {
        f.emplace_back("wetmap", "wetmap/{module}_{frame:04d}.png");
        f.emplace_back("wetmap_uv", "wetmap/{module}_uv.obj");
    }
    return f;
}

namespace {

// "{frame:04d}" in a pattern: the frame number, at least four digits.
std::string expand_frame(std::string pattern, int frame) {
    const std::string key = "{frame:04d}";
    size_t at = pattern.find(key);
    if (at == std::string::npos) return pattern;
    char digits[32];
    std::snprintf(digits, sizeof digits, "%04d", frame);
    return pattern.replace(at, key.size(), digits);
}

}  // namespace

std::vector<int> manifest_frames_before(const std::filesystem::path& out_dir, int before, int every,
                                        const std::vector<std::pair<std::string, std::string>>& files,
                                        const std::vector<ModuleInfo>& modules) {
    std::vector<int> out;
    if (std::ifstream in{out_dir / "fountain.json"}) {
        const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
        if (j.is_object() && j.contains("frames") && j["frames"].is_array())
            for (const auto& f : j["frames"])
                if (f.is_number_integer() && f.get<int>() < before) out.push_back(f.get<int>());
    }
    // Per-frame patterns, with {module} filled in for every module.
    std::vector<std::string> patterns;
    for (const auto& [key, pattern] : files) {
        if (pattern.find("{frame:04d}") == std::string::npos) continue;
        const std::string mkey = "{module}";
        size_t at = pattern.find(mkey);
        if (at == std::string::npos) {
            patterns.push_back(pattern);
            continue;
        }
        for (const ModuleInfo& m : modules) patterns.push_back(std::string(pattern).replace(at, mkey.size(), m.name));
    }
    if (every < 1) every = 1;
    std::error_code ec;
    for (int f = 0; f < before; f += every)
        for (const std::string& p : patterns)
            if (std::filesystem::is_regular_file(out_dir / expand_frame(p, f), ec)) {
                out.push_back(f);
                break;
            }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

std::optional<CameraInfo> manifest_camera(const std::filesystem::path& out_dir) {
    std::ifstream in(out_dir / "fountain.json");
    if (!in) return std::nullopt;
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("camera") || !j["camera"].is_object()) return std::nullopt;
    const nlohmann::json& c = j["camera"];
    auto vec3 = [&](const char* key, double* out) {
        if (!c.contains(key) || !c[key].is_array() || c[key].size() != 3) return false;
        for (int k = 0; k < 3; ++k) {
            if (!c[key][k].is_number()) return false;
            out[k] = c[key][k].get<double>();
        }
        return true;
    };
    CameraInfo cam;
    if (!vec3("eye", cam.eye) || !vec3("target", cam.target) || !vec3("up", cam.up)) return std::nullopt;
    if (!c.contains("fov") || !c["fov"].is_number()) return std::nullopt;
    cam.fov = c["fov"].get<double>();
    return cam;
}

}  // namespace fountain::output
