// Offscreen preview of one frame: scene meshes shaded (wet texels darker,
// from the wet maps), film particles and spray as round points, pools as a
// shaded translucent water surface from their heightfields. Water surfaces
// the writers built (film layers, the spray level set) are drawn as water
// too, in place of the points of the modules they stand for.
#pragma once

#include "output/image.hpp"
#include "output/snapshot.hpp"
#include "scene/output_settings.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace fountain::preview {

// The clear colour, exactly as it lands in the image (RGB).
inline constexpr uint8_t kBackground[3] = {46, 51, 61};
// A fully wet texel multiplies the stone colour by (1 - kWetDarkening).
inline constexpr float kWetDarkening = 0.55f;

// A surface of water and the particle modules it shows: a triangle mesh,
// or a union of spheres (the isotropic spray's level set), which is drawn
// exactly, per pixel (each sphere a point sprite that intersects its
// pixels' rays with the sphere), at a tiny part of its mesh's cost.
struct WaterSurface {
    std::vector<std::string> modules;  // their points are not drawn
    const std::vector<float>* points = nullptr;      // 3 per vertex
    const std::vector<uint32_t>* triangles = nullptr;
    const std::vector<float>* spheres = nullptr;     // x y z radius, 4 per sphere (no mesh)
};

class Renderer {
public:
    // One OSMesa context of this size. OutputError if it cannot be made.
    Renderer(int width, int height);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // Renders with the camera of `settings` (its width/height are ignored:
    // the renderer's own size is used). Returns RGB, top row first.
    // OutputError for an invalid camera, a bad wet map or a GL failure.
    // Mesh geometry is cached between frames by the Mesh's address and
    // arrays; wet maps, particles and pools are uploaded every frame.
    output::Image render(const output::Snapshot& snapshot, const PreviewSettings& settings,
                         const std::vector<WaterSurface>& water = {});

    int width() const;
    int height() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Renders one frame at settings.width x settings.height and writes it as
// PNG (safe write). A renderer is created for the call; keep a Renderer for
// a sequence of frames.
void render_to_png(const output::Snapshot& snapshot, const PreviewSettings& settings,
                   const std::filesystem::path& path);

}  // namespace fountain::preview
