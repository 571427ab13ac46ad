// OUT/fountain.json: what an output folder holds, for the tools that read
// it (the USD stage, the Blender render). Written when the run starts (no
// frames yet) and again when it ends, each time safely (temp + rename).
// The format is documented in docs/outputs.md ("The manifest").
#pragma once

#include "scene/output_settings.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fountain::output {

// What the run knows of one module instance.
struct ModuleInfo {
    std::string name, type;
    std::vector<std::string> capabilities;  // the SDK capability ids it answers
    std::string geometry;                   // the mesh it lies on (wet map / film), or empty
    std::optional<double> density;          // kg/m^3, where a capability gives it
};

// The run as a whole: its clock and modules.
struct RunInfo {
    double frame_rate = 24;
    double dt = 1.0 / 240;
    int first_frame = 0;  // the frame the state is at when the run starts
    int last_frame = 0;   // the frame the run ends at
    std::vector<ModuleInfo> modules;
};

// The resolved preview camera, as the manifest gives it.
struct CameraInfo {
    double eye[3], target[3], up[3];
    double fov = 40;  // vertical, degrees
    int width = 960, height = 540;
};

struct ManifestGeometry {
    std::string name, file;     // file relative to OUT
    std::string wetmap_module;  // the module whose wet-map atlas its UVs address, or empty
};

struct Manifest {
    RunInfo run;
    int every = 1;
    std::vector<int> frames;  // written so far
    CameraInfo camera;
    std::vector<ManifestGeometry> geometry;
    std::vector<std::pair<std::string, std::string>> files;  // key -> pattern, switched-on outputs only
    std::optional<double> film_min_thickness;                // m, with output.film_mesh

    // The first and last frame of the shot: the frames already in the
    // folder and those a run from run.first_frame to run.last_frame writes
    // (after each step, frame % every == 0); the start frame if none.
    std::pair<int, int> time_codes() const;
    std::string json() const;
    void write(const std::filesystem::path& out_dir) const;
};

// The `files` entries for these settings (those switched on).
std::vector<std::pair<std::string, std::string>> output_file_patterns(const OutputSettings& settings);

// The frames below `before` that a resumed run keeps: those the folder's
// fountain.json lists, and those (frame % every == 0) of which a per-frame
// file of `files` is in the folder. A run killed before it rewrote its
// manifest still has its frames' files, so both are asked.
std::vector<int> manifest_frames_before(const std::filesystem::path& out_dir, int before, int every,
                                        const std::vector<std::pair<std::string, std::string>>& files,
                                        const std::vector<ModuleInfo>& modules);

// The camera an existing OUT/fountain.json gives (eye, target, up, fov), if
// it is readable: a resumed run frames its previews as the run it continues.
std::optional<CameraInfo> manifest_camera(const std::filesystem::path& out_dir);

}  // namespace fountain::output
