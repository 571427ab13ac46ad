// The spray's .vdb writer (vdb/vdb_archive.hpp) classifies each leaf's
// inactive values itself and writes the leaves' bytes from its own buffer:
// its files must be the bytes of OpenVDB's own archive writer, the random
// UUID of the header apart, for every kind of leaf and grid.
#include "vdb/vdb_archive.hpp"

#include <gtest/gtest.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>

using namespace fountain;

namespace {

// OpenVDB's writer, as io::File::write calls it.
class OpenVdbArchive : public openvdb::io::Archive {
public:
    explicit OpenVdbArchive(uint32_t compression) { setCompression(compression); }
    void write_to(std::ostream& os, const openvdb::GridPtrVec& grids) const { write(os, grids, /*seekable=*/true); }
};

constexpr size_t kUuidAt = 21, kUuidSize = 36;  // after the magic, the versions and the offsets flag

// Both writers' bytes, the UUIDs blanked.
void expect_same_bytes(const openvdb::GridPtrVec& grids, uint32_t compression = openvdb::io::COMPRESS_ACTIVE_MASK) {
    std::ostringstream ours, theirs;
    vdb::VdbArchive(compression).write_to(ours, grids);
    OpenVdbArchive(compression).write_to(theirs, grids);
    std::string a = ours.str(), b = theirs.str();
    ASSERT_GT(a.size(), kUuidAt + kUuidSize);
    a.replace(kUuidAt, kUuidSize, kUuidSize, '-');
    b.replace(kUuidAt, kUuidSize, kUuidSize, '-');
    ASSERT_EQ(a.size(), b.size());
    size_t first = 0;
    while (first < a.size() && a[first] == b[first]) ++first;
    EXPECT_EQ(first, a.size()) << "the files differ from byte " << first;
}

openvdb::FloatGrid::Ptr level_set(double radius, float voxel, const char* name) {
    const openvdb::Vec3f centre(0.01f, -0.02f, 0.f);
    auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(float(radius), centre, voxel, 3.f);
    grid->setName(name);
    grid->insertMeta("frame", openvdb::Int32Metadata(7));
    return grid;
}

// Random active velocities; inactive voxels keep the background.
openvdb::Vec3SGrid::Ptr velocities(size_t voxels, uint32_t seed) {
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.f));
    grid->setName("v");
    grid->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> c(-40, 40);
    std::uniform_real_distribution<float> u(-3.f, 3.f);
    auto acc = grid->getAccessor();
    for (size_t n = 0; n < voxels; ++n) {
        const openvdb::Coord at(c(rng), c(rng), c(rng));
        acc.setValueOn(at, openvdb::Vec3s(u(rng), u(rng), u(rng)));
    }
    return grid;
}

}  // namespace

TEST(VdbArchive, LevelSetAndVelocityAsOpenVdbWritesThem) {
    openvdb::initialize();
    // A sphere far larger than the band: leaves all outside, all inside
    // (tiles) and with both (the selection mask).
    auto surface = level_set(0.2, 0.005f, "surface");
    size_t both = 0, minus = 0;
    for (auto it = surface->tree().cbeginLeaf(); it; ++it) {
        int8_t code;
        uint64_t select[8];
        ASSERT_TRUE(vdb::background_code(*it, surface->background(), code, select));
        both += code == openvdb::io::MASK_AND_NO_INACTIVE_VALS, minus += code == openvdb::io::NO_MASK_AND_MINUS_BG;
    }
    EXPECT_GT(both, 0u);
    expect_same_bytes({surface, velocities(20000, 1)});
    expect_same_bytes({velocities(3000, 2), level_set(0.03, 0.005f, "surface")});
}

TEST(VdbArchive, LeavesOfOtherInactiveValues) {
    openvdb::initialize();
    // One other inactive value, two others, more than two, -0 for +0, a
    // leaf all -background, a full leaf: OpenVDB's every leaf code.
    auto grid = openvdb::FloatGrid::create(0.25f);
    grid->setName("odd");
    auto acc = grid->getAccessor();
    for (int leaf = 0; leaf < 7; ++leaf)
        for (int k = 0; k < 40; ++k) acc.setValueOn(openvdb::Coord(8 * leaf + k % 8, k / 8, 0), float(k) * 0.01f);
    const float inactive[][3] = {{0.5f, 0.5f, 0.5f}, {0.5f, 0.7f, 0.5f}, {0.5f, 0.7f, 0.9f},
                                 {-0.f, 0.25f, -0.25f}, {-0.25f, -0.25f, -0.25f}};
    for (int leaf = 0; leaf < 5; ++leaf)
        for (int k = 0; k < 3; ++k) acc.setValueOff(openvdb::Coord(8 * leaf + k, 7, 3), inactive[leaf][k]);
    for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y)
            for (int z = 0; z < 8; ++z) acc.setValueOn(openvdb::Coord(48 + x, y, z), 1.f);
    auto v = velocities(500, 3);
    v->tree().setValueOff(openvdb::Coord(1000, 0, 0), openvdb::Vec3s(1.f, 0.f, 0.f));  // a leaf of its own, code 2
    v->tree().setValueOff(openvdb::Coord(1001, 0, 0), openvdb::Vec3s(-0.f, 0.f, -0.f));
    expect_same_bytes({grid, v});
}

TEST(VdbArchive, GridsItLeavesToOpenVdb) {
    openvdb::initialize();
    // Empty grids, Blosc and Zip, half floats, names repeated: OpenVDB's own path, the same bytes.
    auto empty = openvdb::FloatGrid::create(0.1f);
    empty->setName("empty");
    expect_same_bytes({empty, velocities(0, 4)});
    expect_same_bytes({level_set(0.03, 0.005f, "surface"), velocities(2000, 5)},
                      openvdb::io::COMPRESS_ACTIVE_MASK | openvdb::io::COMPRESS_ZIP);
    auto half = level_set(0.03, 0.005f, "half");
    half->setSaveFloatAsHalf(true);
    expect_same_bytes({half, level_set(0.03, 0.005f, "half")});
}

TEST(VdbArchive, EqualBitsAsOpenVdbCompares) {
    // Components from +0, -0, 1 and NaN: == as math::isExactlyEqual.
    const float pick[] = {0.f, -0.f, 1.f, std::nanf("")};
    std::mt19937 rng(6);
    std::uniform_int_distribution<int> k(0, 3);
    for (int round = 0; round < 50; ++round) {
        openvdb::Vec3s vec[64], bg(pick[k(rng) % 3], pick[k(rng) % 3], pick[k(rng) % 3]);
        float f[64];
        for (int i = 0; i < 64; ++i) {
            vec[i] = openvdb::Vec3s(pick[k(rng)], pick[k(rng)], pick[k(rng)]);
            f[i] = pick[k(rng)];
        }
        uint64_t want_vec = 0, want_f = 0;
        for (int i = 0; i < 64; ++i) {
            want_vec |= uint64_t(openvdb::math::isExactlyEqual(vec[i], bg)) << i;
            want_f |= uint64_t(openvdb::math::isExactlyEqual(f[i], bg[0])) << i;
        }
        EXPECT_EQ(vdb::equal_bits(vec, bg), want_vec);
        EXPECT_EQ(vdb::equal_bits(f, bg[0]), want_f);
    }
}
