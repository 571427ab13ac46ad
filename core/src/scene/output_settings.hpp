// The scene's `output` section, parsed and validated by the host; the
// writers in tools/output consume it.
#pragma once

#include <string>

namespace fountain {

// Where the scene names a setting (line 0: not in the file: a default, or a
// --set value), for errors that come after parsing.
struct SceneLocation {
    std::string file;
    int line = 0, column = 0;  // 1-based
};

struct PreviewSettings {
    bool enabled = true;
    int width = 960, height = 540;
    bool has_camera = false;  // false: frame the whole scene
    double eye[3] = {0, 0, 0}, target[3] = {0, 0, 0}, up[3] = {0, 0, 1};
    double fov = 40;          // vertical, degrees
    bool video = false;       // OUT/preview.mp4 when ffmpeg is installed
    bool requested = false;   // the scene names `preview` itself (not just the default)
    bool water_points = false;  // preview.water: points (film and spray as points, not their surfaces)
    SceneLocation where;      // of the `preview` key
};

// How a .vdb file is compressed: active values only (the fastest to
// write), and optionally Blosc or zlib over them (smaller, slower).
enum class VdbCompression { ActiveMask, Blosc, Zip };

struct SprayVdbSettings {
    bool enabled = false;
    double voxel = 0.005;       // m
    double radius_scale = 1.0;  // times the radius of a water sphere of the particle's mass
    bool mesh = false;          // also OUT/spray/spray_NNNN.ply
    bool anisotropic = false;   // kernels stretched along each drop's neighbours (sheets, not beads)
    VdbCompression compression = VdbCompression::ActiveMask;
    SceneLocation where;        // of the `spray_vdb` key
};

struct FilmMeshSettings {
    bool enabled = false;       // OUT/film/MODULE_NNNN.ply
    double min_thickness = 0;   // m; thinner wet texels are drawn this thick (0: off)
};

struct OutputSettings {
    std::string dir = "out";  // the CLI's --out overrides it
    int every = 1;            // write every Nth frame
    PreviewSettings preview;
    SprayVdbSettings spray_vdb;
    bool particles = false;   // OUT/particles/MODULE_NNNN.ply
    bool pool_mesh = false;   // OUT/pool/MODULE_NNNN.ply
    bool wetmap = false;      // OUT/wetmap/MODULE_NNNN.png (+ MODULE_uv.obj)
    FilmMeshSettings film_mesh;  // OUT/film/MODULE_NNNN.ply
    bool geometry = false;    // OUT/geometry/NAME.obj, once
};

}  // namespace fountain
