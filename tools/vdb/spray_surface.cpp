// The only translation unit that includes OpenVDB (it is slow to compile).
#include "vdb/spray_surface.hpp"

#include "output/output_error.hpp"
#include "vdb/drop_kernels.hpp"
#include "vdb/sphere_raster.hpp"
#include "vdb/vdb_archive.hpp"
#include "vdb/velocity_grid.hpp"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tree/LeafManager.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <ext/stdio_sync_filebuf.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <numbers>
#include <ostream>

namespace fountain::vdb {
namespace {

using output::OutputError;

void init_openvdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

// Spheres (world positions and radii, metres).
struct SphereList {
    std::vector<openvdb::Vec3R> pos;
    std::vector<openvdb::Real> rad;
    size_t size() const { return pos.size(); }
};

// The level set of the kernels' sum at kIsoLevel: each voxel's signed
// distance to the iso-surface to first order, (kIsoLevel - D) / |grad D|
// (one Newton step), within the narrow band; the zero crossing is exactly
// where the sum crosses kIsoLevel. (A full rebuild through a mesh costs
// more than the rest of the surfacing together.)
openvdb::FloatGrid::Ptr level_set_of_sum(const openvdb::FloatGrid& negative_sum, double voxel) {
    const float band = float(kHalfWidthVoxels * voxel);
    auto grid = openvdb::FloatGrid::create(band);
    grid->setTree(std::make_shared<openvdb::FloatTree>(negative_sum.tree(), band, openvdb::TopologyCopy()));
    grid->setTransform(negative_sum.transform().copy());
    openvdb::tree::LeafManager<openvdb::FloatTree> leaves(grid->tree());
    const float iso = float(kIsoLevel), inv2h = float(0.5 / voxel);
    leaves.foreach([&](openvdb::FloatTree::LeafNodeType& leaf, size_t) {
        auto S = negative_sum.getConstAccessor();  // -D; 0 where no kernel reaches
        for (auto it = leaf.beginValueOn(); it; ++it) {
            const openvdb::Coord c = it.getCoord();
            const openvdb::Vec3f g((S.getValue(c.offsetBy(1, 0, 0)) - S.getValue(c.offsetBy(-1, 0, 0))) * inv2h,
                                   (S.getValue(c.offsetBy(0, 1, 0)) - S.getValue(c.offsetBy(0, -1, 0))) * inv2h,
                                   (S.getValue(c.offsetBy(0, 0, 1)) - S.getValue(c.offsetBy(0, 0, -1))) * inv2h);
            const float above = iso + S.getValue(c);  // kIsoLevel - D: < 0 inside
            const float len = g.length();
            float phi = len > 0 ? above / len : (above < 0 ? -band : band);
            if (phi >= band || phi <= -band) {
                it.setValue(phi < 0 ? -band : band);
                it.setValueOff();
            } else {
                it.setValue(phi);
            }
        }
    });
    openvdb::tools::pruneLevelSet(grid->tree());
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    return grid;
}

// The volume a level set encloses: each voxel counts the fraction of it
// inside, clamp(1/2 - phi / voxel, 0, 1) (exact for a plane through it);
// tiles inside count whole.
double enclosed_volume(const openvdb::FloatGrid& grid, double voxel) {
    double cells = 0;
    for (auto it = grid.cbeginValueAll(); it; ++it) {
        const double inside = std::clamp(0.5 - double(*it) / voxel, 0.0, 1.0);
        cells += inside * double(it.getVoxelCount());
    }
    return cells * voxel * voxel * voxel;
}

}  // namespace

struct SpraySurface::Impl {
    openvdb::FloatGrid::Ptr grid;
    openvdb::Vec3SGrid::Ptr velocity;
    std::vector<float> spheres;  // isotropic only: x y z r
    size_t particles = 0;
    double volume_factor = 0;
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
    if (settings.anisotropic) return build_anisotropic(sets, settings, frame, time);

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
    impl->spheres.reserve(4 * list.size());
    for (size_t n = 0; n < list.size(); ++n)
        impl->spheres.insert(impl->spheres.end(),
                             {float(list.pos[n].x()), float(list.pos[n].y()), float(list.pos[n].z()), float(list.rad[n])});
    impl->grid = openvdb::createLevelSet<openvdb::FloatGrid>(voxel, kHalfWidthVoxels);
    LeafBins bins;  // the leaves each sphere reaches: its kernel's too (radius under the band's reach)
    if (list.size() > 0)
        if (const size_t skipped = rasterise_spheres(*impl->grid, list.pos, list.rad, bins))
            throw OutputError("spray surfacing: " + std::to_string(skipped) +
                              " particles were outside the radius range of 1.5 to 100 voxels");
    impl->grid->setName("surface");
    impl->grid->setGridClass(openvdb::GRID_LEVEL_SET);
    impl->grid->insertMeta("frame", openvdb::Int32Metadata(frame));
    impl->grid->insertMeta("time", openvdb::DoubleMetadata(time));
    // The velocities through the spheres rasterised above, and 3 voxels on.
    const std::vector<DropKernel> kernels = isotropic_kernels(sets, settings.radius_scale, r_min, 1.0);
    impl->velocity = velocity_grid(mean_velocity(kernels, bins, voxel), 3);
    return SpraySurface(std::move(impl));
}

SpraySurface SpraySurface::build_anisotropic(const std::vector<const output::ParticleSet*>& sets,
                                             const SprayVdbSettings& settings, int frame, double time) {
    const double voxel = settings.voxel;
    const std::vector<DropKernel> kernels = anisotropic_kernels(sets, settings.radius_scale);
    const Splat s = splat(kernels, voxel);
    auto impl = std::make_unique<Impl>();
    impl->particles = kernels.size();
    if (s.negative_sum->activeVoxelCount() > 0) {
        impl->grid = level_set_of_sum(*s.negative_sum, voxel);
    } else {
        impl->grid = openvdb::createLevelSet<openvdb::FloatGrid>(voxel, kHalfWidthVoxels);
    }
    double water = 0;
    for (const DropKernel& k : kernels) water += k.volume;
    if (water > 0 && impl->grid->activeVoxelCount() > 0)
        impl->volume_factor = enclosed_volume(*impl->grid, voxel) / water;
    impl->velocity = velocity_grid(mean_velocity(s), 2);
    impl->grid->setName("surface");
    impl->grid->setGridClass(openvdb::GRID_LEVEL_SET);
    impl->grid->insertMeta("frame", openvdb::Int32Metadata(frame));
    impl->grid->insertMeta("time", openvdb::DoubleMetadata(time));
    impl->grid->insertMeta("kernels", openvdb::StringMetadata("anisotropic"));
    impl->grid->insertMeta("volume_factor", openvdb::DoubleMetadata(impl->volume_factor));
    return SpraySurface(std::move(impl));
}

size_t SpraySurface::active_voxel_count() const { return size_t(impl_->grid->activeVoxelCount()); }
size_t SpraySurface::particle_count() const { return impl_->particles; }
double SpraySurface::volume_factor() const { return impl_->volume_factor; }
const std::vector<float>& SpraySurface::spheres() const { return impl_->spheres; }

void SpraySurface::write(const std::filesystem::path& path, VdbCompression compression) const {
    // Active values only by default, without Blosc (OpenVDB's default adds
    // it): the inactive values of both grids are their backgrounds, so this
    // keeps what a reader needs; Blosc took a third of the write for files
    // 30% smaller (the high wedge shot: 22 -> 14 ms a frame, 1.3 -> 1.8 MB).
    uint32_t flags = openvdb::io::COMPRESS_ACTIVE_MASK;
    if (compression == VdbCompression::Blosc) {
        if (!openvdb::io::Archive::hasBloscCompression())
            throw OutputError(path.string() + ": this OpenVDB was built without Blosc (spray_vdb.compression: blosc)");
        flags |= openvdb::io::COMPRESS_BLOSC;
    }
    if (compression == VdbCompression::Zip) flags |= openvdb::io::COMPRESS_ZIP;
    const openvdb::GridPtrVec grids{impl_->grid, impl_->velocity};
    // To a stdio stream with a buffer of 1 MiB (io::File's ofstream hands
    // every piece of 1 KiB or more to the kernel in a call of its own).
    std::FILE* file = std::fopen(path.c_str(), "wb");
    if (!file) throw OutputError(path.string() + ": cannot open for writing: " + std::strerror(errno));
    thread_local std::vector<char> buffer(size_t(1) << 20);  // one file at a time per thread
    std::setvbuf(file, buffer.data(), _IOFBF, buffer.size());
    bool ok = true;
    try {
        __gnu_cxx::stdio_sync_filebuf<char> sink(file);
        std::ostream os(&sink);
        VdbArchive(flags).write_to(os, grids);
        ok = bool(os) && std::fflush(file) == 0;
    } catch (...) {
        std::fclose(file);
        throw;
    }
    const int error = errno;
    if (std::fclose(file) != 0 || !ok)
        throw OutputError(path.string() + ": write failed: " + std::strerror(ok ? errno : error));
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
    out.velocity.reserve(out.points.size());
    auto acc = impl_->velocity->getConstAccessor();
    for (const auto& p : points) {
        const openvdb::Vec3s v =
            openvdb::tools::BoxSampler::sample(acc, impl_->velocity->transform().worldToIndex(openvdb::Vec3d(p)));
        out.velocity.insert(out.velocity.end(), {v.x(), v.y(), v.z()});
    }
    return out;
}

LevelSetFile read_level_set(const std::filesystem::path& path, const std::vector<double>& query) {
    init_openvdb();
    LevelSetFile info;
    try {
        openvdb::io::File file(path.string());
        file.open();
        openvdb::GridBase::Ptr base = file.readGrid("surface");
        openvdb::Vec3SGrid::Ptr v;
        if (file.hasGrid("v")) v = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("v"));
        file.close();
        info.has_velocity = v != nullptr;
        auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
        if (!grid) throw OutputError("grid 'surface' is not a float grid");
        info.grid_name = grid->getName();
        info.is_level_set = grid->getGridClass() == openvdb::GRID_LEVEL_SET;
        info.active_voxels = size_t(grid->activeVoxelCount());
        info.voxel_size = grid->voxelSize()[0];
        if (auto m = grid->getMetadata<openvdb::Int32Metadata>("frame")) info.frame = m->value();
        if (auto m = grid->getMetadata<openvdb::DoubleMetadata>("time")) info.time = m->value();
        if (auto m = grid->getMetadata<openvdb::DoubleMetadata>("volume_factor")) info.volume_factor = m->value();
        auto acc = grid->getConstAccessor();
        for (size_t i = 0; i + 2 < query.size(); i += 3) {
            const openvdb::Vec3d ijk =
                grid->transform().worldToIndex(openvdb::Vec3d(query[i], query[i + 1], query[i + 2]));
            info.values.push_back(openvdb::tools::BoxSampler::sample(acc, ijk));
            if (v) {
                const openvdb::Vec3s s = openvdb::tools::BoxSampler::sample(
                    v->getConstAccessor(), v->transform().worldToIndex(openvdb::Vec3d(query[i], query[i + 1], query[i + 2])));
                info.velocity.insert(info.velocity.end(), {s.x(), s.y(), s.z()});
            }
        }
    } catch (const OutputError& e) {
        throw OutputError(path.string() + ": " + e.what());
    } catch (const std::exception& e) {
        throw OutputError(path.string() + ": cannot read VDB: " + e.what());
    }
    return info;
}

}  // namespace fountain::vdb
