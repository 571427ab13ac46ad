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

std::vector<int> manifest_frames_before(const std::filesystem::path& out_dir, int before) {
    std::vector<int> out;
    std::ifstream in(out_dir / "fountain.json");
    if (!in) return out;
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("frames") || !j["frames"].is_array()) return out;
    for (const auto& f : j["frames"])
        if (f.is_number_integer() && f.get<int>() < before) out.push_back(f.get<int>());
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

}  // namespace fountain::output
