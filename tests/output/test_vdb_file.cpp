// SpraySurface::write assembles the file in memory and writes it at once:
// the bytes must be the ones OpenVDB's io::File writes for the same grids
// (header, grid offsets, metadata and data), but for the random UUID in the
// header, for every compression setting.
#include "vdb/spray_surface.hpp"

#include "output/output_error.hpp"
#include "output_test_util.hpp"

#include <gtest/gtest.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <random>

using namespace fountain;

namespace {

std::string bytes_of(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// The header's UUID: 36 characters after the magic, the versions and the
// offsets flag (as tests/scripts/compare_outputs.sh skips it).
std::string without_uuid(const std::string& file) { return file.substr(0, 21) + file.substr(57); }

}  // namespace

TEST(VdbFile, SameBytesAsOpenVdbsFileWriter) {
    openvdb::initialize();
    test::TempDir dir;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-0.1, 0.1), speed(-2.0, 2.0);
    test::ParticleArrays d;
    for (int i = 0; i < 2000; ++i) {
        const double p[3] = {u(rng), u(rng), u(rng)}, v[3] = {speed(rng), speed(rng), speed(rng)};
        d.add(p, v, 1000.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.002, 3));
    }
    const auto set = d.set("spray", "spray");
    SprayVdbSettings s;
    s.enabled = true;
    s.voxel = 0.004;
    for (VdbCompression c : {VdbCompression::ActiveMask, VdbCompression::Zip, VdbCompression::Blosc}) {
        if (c == VdbCompression::Blosc && !openvdb::io::Archive::hasBloscCompression()) continue;
        SCOPED_TRACE(testing::Message() << "compression " << int(c));
        const auto ours = dir.path() / "ours.vdb", theirs = dir.path() / "theirs.vdb";
        vdb::SpraySurface::build({&set}, s, 4, 0.25).write(ours, c);
        // The same grids, read back and written by io::File with the same flags.
        openvdb::io::File in(ours.string());
        in.open();
        const openvdb::GridPtrVec grids = *in.getGrids();
        in.close();
        const uint32_t flags = openvdb::io::COMPRESS_ACTIVE_MASK |
                               (c == VdbCompression::Zip     ? openvdb::io::COMPRESS_ZIP
                                : c == VdbCompression::Blosc ? openvdb::io::COMPRESS_BLOSC
                                                             : 0u);
        ASSERT_EQ(grids.size(), 2u);
        openvdb::io::File out(theirs.string());
        out.setCompression(flags);
        out.write(grids);
        out.close();
        const std::string a = bytes_of(ours), b = bytes_of(theirs);
        ASSERT_GT(a.size(), 100000u);
        EXPECT_EQ(a.size(), b.size());
        EXPECT_TRUE(without_uuid(a) == without_uuid(b));
        EXPECT_NE(a.substr(21, 36), b.substr(21, 36)) << "a UUID per file";
    }
}

TEST(VdbFile, UnwritablePathIsAnError) {
    openvdb::initialize();
    test::TempDir dir;
    SprayVdbSettings s;
    s.enabled = true;
    s.voxel = 0.004;
    EXPECT_THROW(vdb::SpraySurface::build({}, s, 1, 0.0).write(dir.path() / "no" / "such" / "dir.vdb"),
                 output::OutputError);
}
