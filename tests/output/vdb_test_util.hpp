// Helpers for the tests that hold the spray's grids against a reference
// built another way: trees compared value for value and bit for bit.
#pragma once

#include "output_test_util.hpp"
#include "scene/output_settings.hpp"
#include "vdb/spray_surface.hpp"

#include <gtest/gtest.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <string>
#include <tuple>

namespace fountain::test {

inline auto value_bits(float x) { return std::bit_cast<uint32_t>(x); }
inline auto value_bits(const openvdb::Vec3s& x) {
    return std::tuple(std::bit_cast<uint32_t>(x[0]), std::bit_cast<uint32_t>(x[1]), std::bit_cast<uint32_t>(x[2]));
}

// Every value of the trees (voxels and tiles), in order, with its place,
// extent, state and bits.
template <typename TreeT>
void expect_same_tree(const TreeT& a, const TreeT& b) {
    EXPECT_EQ(a.leafCount(), b.leafCount());
    EXPECT_EQ(a.activeVoxelCount(), b.activeVoxelCount());
    EXPECT_TRUE(value_bits(a.background()) == value_bits(b.background()));
    auto i = a.cbeginValueAll(), j = b.cbeginValueAll();
    size_t differ = 0, values = 0;
    for (; i && j; ++i, ++j, ++values)
        differ += i.getCoord() != j.getCoord() || i.getVoxelCount() != j.getVoxelCount() ||
                  i.isValueOn() != j.isValueOn() || value_bits(*i) != value_bits(*j);
    EXPECT_FALSE(i || j) << "one tree has more values";
    EXPECT_EQ(differ, 0u) << "of " << values << " values";
}

inline SprayVdbSettings enabled_at(double voxel) {
    openvdb::initialize();
    SprayVdbSettings s;
    s.enabled = true;
    s.voxel = voxel;
    return s;
}

// The spray's grid `name` as SpraySurface writes it to `path` for the
// drops of d's set "spray".
template <typename GridT>
typename GridT::Ptr written_grid(const ParticleArrays& d, const SprayVdbSettings& s,
                                           const std::filesystem::path& path, const std::string& name) {
    const auto set = d.set("spray", "spray");
    vdb::SpraySurface::build({&set}, s, 1, 0.0).write(path);
    openvdb::io::File file(path.string());
    file.open();
    auto grid = openvdb::gridPtrCast<GridT>(file.readGrid(name));
    file.close();
    return grid;
}

}  // namespace fountain::test
