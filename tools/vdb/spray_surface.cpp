// The only translation unit that includes OpenVDB (it is slow to compile).
#include "vdb/spray_surface.hpp"

#include "output/output_error.hpp"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/ParticlesToLevelSet.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <cmath>
#include <mutex>
#include <numbers>

namespace fountain::vdb {
namespace {

using output::OutputError;

void init_openvdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

// The particle list interface ParticlesToLevelSet expects.
struct SphereList {
    using PosType = openvdb::Vec3R;
    std::vector<openvdb::Vec3R> pos;
    std::vector<openvdb::Real> rad;
    size_t size() const { return pos.size(); }
    void getPos(size_t n, openvdb::Vec3R& p) const { p = pos[n]; }
    void getPosRad(size_t n, openvdb::Vec3R& p, openvdb::Real& r) const {
        p = pos[n];
        r = rad[n];
    }
};

}  // namespace

struct SpraySurface::Impl {
    openvdb::FloatGrid::Ptr grid;
    size_t particles = 0;
};

SpraySurface::SpraySurface(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SpraySurface::SpraySurface(SpraySurface&&) noexcept = default;
SpraySurface& SpraySurface::operator=(SpraySurface&&) noexcept = default;
SpraySurface::~SpraySurface() = default;

SpraySurface SpraySurface::build(const std::vector<const output::ParticleSet*>& sets,
                                 const SprayVdbSettings& settings, int frame, double time) {
    if (!(settings.voxel > 0) || !std::isfinite(settings.voxel))
        throw OutputError("output.spray_vdb.voxel must be > 0 (got " + std::to_string(settings.voxel) + ")");
    if (!(settings.radius_scale > 0) || !std::isfinite(settings.radius_scale))
        throw OutputError("output.spray_vdb.radius_scale must be > 0 (got " + std::to_string(settings.radius_scale) +
                          ")");
    init_openvdb();
    const double voxel = settings.voxel;
    // A hair above the cut-off: ParticlesToLevelSet drops radii strictly below it.
    const double r_min = kMinRadiusVoxels * voxel * (1.0 + 1e-9);

    SphereList list;
    for (const output::ParticleSet* s : sets) {
        if (s->count > 0 && (!s->position || !s->mass))
            throw OutputError("spray surfacing: particle set '" + s->module + "' lacks position or mass");
        if (!(s->density > 0))
            throw OutputError("spray surfacing: particle set '" + s->module + "' has density <= 0");
        const double k = 3.0 / (4.0 * std::numbers::pi * s->density);
        for (size_t i = 0; i < s->count; ++i) {
            const double* p = s->position + 3 * i;
            const double m = s->mass[i];
            if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]) || !std::isfinite(m) || m < 0)
                throw OutputError("spray surfacing: particle " + std::to_string(i) + " of '" + s->module +
                                  "' has a non-finite position or a negative/non-finite mass");
            const double r = std::cbrt(k * m) * settings.radius_scale;
            list.pos.emplace_back(p[0], p[1], p[2]);
            list.rad.push_back(std::max(r, r_min));
        }
    }

    auto impl = std::make_unique<Impl>();
    impl->particles = list.size();
    impl->grid = openvdb::createLevelSet<openvdb::FloatGrid>(voxel, kHalfWidthVoxels);
    if (list.size() > 0) {
        openvdb::tools::ParticlesToLevelSet<openvdb::FloatGrid> raster(*impl->grid);
        raster.setRmin(kMinRadiusVoxels);
        raster.rasterizeSpheres(list);
        raster.finalize(/*prune=*/true);
        if (raster.getMinCount() > 0 || raster.getMaxCount() > 0)
            throw OutputError("spray surfacing: " + std::to_string(raster.getMinCount() + raster.getMaxCount()) +
                              " particles were outside the radius range ParticlesToLevelSet accepts");
    }
    impl->grid->setName("surface");
    impl->grid->setGridClass(openvdb::GRID_LEVEL_SET);
    impl->grid->insertMeta("frame", openvdb::Int32Metadata(frame));
    impl->grid->insertMeta("time", openvdb::DoubleMetadata(time));
    return SpraySurface(std::move(impl));
}

size_t SpraySurface::active_voxel_count() const { return size_t(impl_->grid->activeVoxelCount()); }
size_t SpraySurface::particle_count() const { return impl_->particles; }

void SpraySurface::write(const std::filesystem::path& path) const {
    openvdb::io::File file(path.string());
    openvdb::GridPtrVec grids{impl_->grid};
    file.write(grids);
    file.close();
}

TriangleMesh SpraySurface::mesh() const {
    TriangleMesh out;
    if (impl_->grid->activeVoxelCount() == 0) return out;
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> tris;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(*impl_->grid, points, tris, quads, /*isovalue=*/0.0, /*adaptivity=*/0.0);
    out.points.reserve(points.size() * 3);
    for (const auto& p : points) out.points.insert(out.points.end(), {p.x(), p.y(), p.z()});
    // OpenVDB orders polygons clockwise seen from outside (for the level set's
    // outward gradient); reverse them to the usual counter-clockwise.
    out.triangles.reserve(tris.size() * 3 + quads.size() * 6);
    for (const auto& t : tris) out.triangles.insert(out.triangles.end(), {t[0], t[2], t[1]});
    for (const auto& q : quads)
        out.triangles.insert(out.triangles.end(), {q[0], q[2], q[1], q[0], q[3], q[2]});
    return out;
}

LevelSetFile read_level_set(const std::filesystem::path& path, const std::vector<double>& query) {
    init_openvdb();
    LevelSetFile info;
    try {
        openvdb::io::File file(path.string());
        file.open();
        openvdb::GridBase::Ptr base = file.readGrid("surface");
        file.close();
        auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
        if (!grid) throw OutputError("grid 'surface' is not a float grid");
        info.grid_name = grid->getName();
        info.is_level_set = grid->getGridClass() == openvdb::GRID_LEVEL_SET;
        info.active_voxels = size_t(grid->activeVoxelCount());
        info.voxel_size = grid->voxelSize()[0];
        if (auto m = grid->getMetadata<openvdb::Int32Metadata>("frame")) info.frame = m->value();
        if (auto m = grid->getMetadata<openvdb::DoubleMetadata>("time")) info.time = m->value();
        auto acc = grid->getConstAccessor();
        for (size_t i = 0; i + 2 < query.size(); i += 3) {
            const openvdb::Vec3d ijk =
                grid->transform().worldToIndex(openvdb::Vec3d(query[i], query[i + 1], query[i + 2]));
            info.values.push_back(openvdb::tools::BoxSampler::sample(acc, ijk));
        }
    } catch (const OutputError& e) {
        throw OutputError(path.string() + ": " + e.what());
    } catch (const std::exception& e) {
        throw OutputError(path.string() + ": cannot read VDB: " + e.what());
    }
    return info;
}

}  // namespace fountain::vdb
