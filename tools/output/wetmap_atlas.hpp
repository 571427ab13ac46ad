// Wet maps as texture atlases. The fountain.wetmap/1 capability gives one
// res x res texture per triangle, addressed by barycentrics (u, v) with
// p = p0 + u (p1 - p0) + v (p2 - p0). The atlas lays the tiles out in a
// grid of `cols` columns, triangle t at column t % cols and row t / cols,
// rows counted from the BOTTOM of the image (OBJ/OpenGL UV convention:
// v = 0 at the bottom). Texel (a, b) of a tile sits at x = col*res + a,
// y_from_bottom = row*res + b, so a triangle's corners get the UVs
//   p0 -> tile origin, p1 -> origin + (res, 0), p2 -> origin + (0, res)
// (in texels, divided by the atlas size), and the texel centre (a + 0.5,
// b + 0.5) maps to exactly the barycentrics the capability documents.
// Texels with u + v > 1 lie outside the triangle; they are filled from the
// nearest inside texel so that texture filtering does not bleed black.
#pragma once

#include "output/image.hpp"
#include "output/snapshot.hpp"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace fountain::output {

struct AtlasLayout {
    uint32_t resolution = 0, cols = 0, rows = 0;
    int width = 0, height = 0;  // in texels
};

// cols = ceil(sqrt(triangles)), rows = ceil(triangles / cols).
AtlasLayout atlas_layout(uint32_t triangles, uint32_t resolution);

// Checks a wet map against its mesh (same triangle count, texels present,
// resolution > 0, values finite); OutputError naming the module otherwise.
void check_wetmap(const WetmapView& view);

// The 8-bit grey atlas (0 dry, 255 wet), rows top first as PNG wants them.
Image wetmap_atlas(const WetmapView& view);

// Per-corner atlas UVs, 6 floats per triangle (u0 v0 u1 v1 u2 v2).
std::vector<float> atlas_uvs(const AtlasLayout& layout, uint32_t triangles);

// The mesh as OBJ: welded `v` positions (world space) and faces. With an
// atlas, one `vt` per triangle corner and faces `f v/vt`, so each triangle
// has its own atlas tile; without, faces `f v`.
void write_mesh_obj(const std::filesystem::path& path, const geometry::Mesh& mesh, const AtlasLayout* atlas);

}  // namespace fountain::output
