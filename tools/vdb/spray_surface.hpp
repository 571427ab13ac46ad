// Spray particles -> narrow-band level set (OpenVDB ParticlesToLevelSet),
// written as .vdb, optionally meshed with volumeToMesh.
//
// Each particle is a sphere of the radius of a water drop of its mass,
// r = cbrt(3 m / (4 pi rho)) * radius_scale. ParticlesToLevelSet ignores
// spheres under 1.5 voxels in radius (its Nyquist limit), which would drop
// fine spray entirely; such particles are enlarged to kMinRadiusVoxels
// voxels instead, so every particle shows (at least 3 voxels across).
#pragma once

#include "output/snapshot.hpp"
#include "scene/output_settings.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace fountain::vdb {

inline constexpr double kMinRadiusVoxels = 1.5;
inline constexpr double kHalfWidthVoxels = 3.0;  // narrow band, each side

struct TriangleMesh {
    std::vector<float> points;        // 3 per vertex
    std::vector<uint32_t> triangles;  // 3 per triangle, counter-clockwise seen from outside
};

class SpraySurface {
public:
    // Rasterises all the given sets into one FloatGrid "surface" (class level
    // set, metadata "frame" and "time"). Zero particles give an empty grid.
    // OutputError for a voxel size <= 0, a radius scale <= 0, or a particle
    // with a non-finite position or a negative or non-finite mass.
    static SpraySurface build(const std::vector<const output::ParticleSet*>& sets,
                              const SprayVdbSettings& settings, int frame, double time);
    SpraySurface(SpraySurface&&) noexcept;
    SpraySurface& operator=(SpraySurface&&) noexcept;
    ~SpraySurface();

    size_t active_voxel_count() const;
    size_t particle_count() const;
    // Writes the grid to exactly `path` (callers wanting a safe write go
    // through output::write_via_temp_path). Throws on I/O failure.
    void write(const std::filesystem::path& path) const;
    // The zero isosurface (quads split into triangles).
    TriangleMesh mesh() const;

private:
    struct Impl;
    explicit SpraySurface(std::unique_ptr<Impl>);
    std::unique_ptr<Impl> impl_;
};

// What a .vdb file holds, read back with OpenVDB (for tests and tools).
struct LevelSetFile {
    std::string grid_name;
    bool is_level_set = false;
    size_t active_voxels = 0;
    double voxel_size = 0;
    int frame = -1;
    double time = 0;
    std::vector<float> values;  // the grid sampled at the query points
};
// Reads the grid named "surface" and samples it (trilinearly) at the
// points (3 per point). OutputError naming the file on failure.
LevelSetFile read_level_set(const std::filesystem::path& path, const std::vector<double>& query_points = {});

}  // namespace fountain::vdb
