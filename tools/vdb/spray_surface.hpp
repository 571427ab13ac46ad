// Spray particles -> narrow-band level set (the union of the drops'
// spheres, rasterised into an OpenVDB grid: the grid of OpenVDB's
// ParticlesToLevelSet on one thread), written as .vdb, optionally meshed
// with volumeToMesh.
//
// Each particle is a sphere of the radius of a water drop of its mass,
// r = cbrt(3 m / (4 pi rho)) * radius_scale. Spheres under 1.5 voxels in
// radius (ParticlesToLevelSet's Nyquist limit, kept) would drop fine spray
// entirely; such particles are enlarged to kMinRadiusVoxels voxels
// instead, so every particle shows (at least 3 voxels across).
//
// With spray_vdb.anisotropic the drops are anisotropic kernels instead
// (drop_kernels.hpp): their sum is rasterised and its iso-surface rebuilt
// as the level set; drops are not enlarged (a drop under a voxel may not
// show), and the metadata "volume_factor" says how much water the surface
// holds per unit of the drops' own volume.
//
// Every file also holds a Vec3s grid "v": the kernel-weighted mean
// velocity of the drops (m/s) wherever a drop's kernel reaches.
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
    std::vector<float> velocity;      // 3 per vertex, m/s (the "v" grid there)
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
    // Water the surface encloses / the drops' own volume (anisotropic only; 0 otherwise).
    double volume_factor() const;
    // Writes the grid to exactly `path` (callers wanting a safe write go
    // through output::write_via_temp_path). Throws on I/O failure.
    void write(const std::filesystem::path& path,
               VdbCompression compression = VdbCompression::ActiveMask) const;
    // The zero isosurface (quads split into triangles).
    TriangleMesh mesh() const;
    // The spheres whose union the level set is (x y z radius, 4 per drop,
    // the radii as rasterised: at least kMinRadiusVoxels voxels), so a
    // renderer can draw that surface without meshing it. Empty for
    // anisotropic kernels (their surface is no union of spheres).
    const std::vector<float>& spheres() const;

private:
    struct Impl;
    explicit SpraySurface(std::unique_ptr<Impl>);
    static SpraySurface build_anisotropic(const std::vector<const output::ParticleSet*>& sets,
                                          const SprayVdbSettings& settings, int frame, double time);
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
    bool has_velocity = false;  // a Vec3s grid "v"
    std::vector<float> velocity;  // "v" at the query points, 3 per point
    double volume_factor = -1;    // the metadata, -1 if absent
};
// Reads the grid named "surface" (and "v") and samples them (trilinearly)
// at the points (3 per point). OutputError naming the file on failure.
LevelSetFile read_level_set(const std::filesystem::path& path, const std::vector<double>& query_points = {});

}  // namespace fountain::vdb
