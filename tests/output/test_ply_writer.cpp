#include "output/ply_writer.hpp"

#include "output/safe_file.hpp"
#include "output_test_util.hpp"

#include <gtest/gtest.h>

using namespace fountain::output;
using fountain::test::list_files;
using fountain::test::read_ply;
using fountain::test::TempDir;

namespace {
struct Particles : fountain::test::ParticleArrays {
    ParticleSet set(const std::string& module = "film") const { return ParticleArrays::set(module, "surface"); }
};
Particles make(size_t n, uint64_t id_base = 0) {
    Particles p;
    for (size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) p.pos.push_back(0.001 * i + k), p.vel.push_back(-0.5 * k + i);
        p.mass.push_back(1e-6 * (i + 1));
        p.id.push_back(id_base + 3 * i);
    }
    return p;
}
}  // namespace

TEST(PlyWriter, ParticlesReadBackWithCountsAndValues) {
    TempDir dir;
    const Particles p = make(1000);
    write_particles_ply(dir.path() / "film_0003.ply", p.set());
    const auto ply = read_ply(dir.path() / "film_0003.ply");
    const auto* v = ply.find("vertex");
    ASSERT_NE(v, nullptr);
    ASSERT_EQ(v->count, 1000u);
    EXPECT_EQ(v->props, (std::vector<std::string>{"x", "y", "z", "vx", "vy", "vz", "mass", "id"}));
    EXPECT_EQ(v->types.back(), "uint");
    for (size_t i = 0; i < 1000; ++i) {
        for (int k = 0; k < 3; ++k) {
            EXPECT_FLOAT_EQ(v->rows[i][k], float(p.pos[3 * i + k]));
            EXPECT_FLOAT_EQ(v->rows[i][3 + k], float(p.vel[3 * i + k]));
        }
        EXPECT_FLOAT_EQ(v->rows[i][6], float(p.mass[i]));
        EXPECT_EQ(v->rows[i][7], double(p.id[i]));
    }
}

TEST(PlyWriter, WideIdsAreWrittenExactlyAsDouble) {
    TempDir dir;
    const Particles p = make(3, (uint64_t(1) << 40) + 1);
    write_particles_ply(dir.path() / "a.ply", p.set());
    const auto ply = read_ply(dir.path() / "a.ply");
    EXPECT_EQ(ply.find("vertex")->types.back(), "double");
    EXPECT_EQ(ply.find("vertex")->rows[2][7], double((uint64_t(1) << 40) + 7));
}

TEST(PlyWriter, EmptySetIsAValidFile) {
    TempDir dir;
    const Particles p;
    write_particles_ply(dir.path() / "a.ply", p.set());
    EXPECT_EQ(read_ply(dir.path() / "a.ply").find("vertex")->count, 0u);
}

TEST(PlyWriter, MeshReadsBack) {
    TempDir dir;
    const std::vector<float> pts = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0.5f};
    const std::vector<uint32_t> tris = {0, 1, 2, 0, 2, 3};
    const std::vector<float> nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    write_mesh_ply(dir.path() / "m.ply", pts, tris, nrm);
    const auto ply = read_ply(dir.path() / "m.ply");
    ASSERT_EQ(ply.find("vertex")->count, 4u);
    ASSERT_EQ(ply.find("face")->count, 2u);
    EXPECT_EQ(ply.find("vertex")->props.size(), 6u);
    EXPECT_FLOAT_EQ(ply.find("vertex")->rows[3][2], 0.5f);
    EXPECT_EQ(ply.find("face")->rows[1], (std::vector<double>{0, 2, 3}));
}

TEST(PlyWriter, BadIndicesAndInjectedFailureAreErrors) {
    TempDir dir;
    EXPECT_THROW(write_mesh_ply(dir.path() / "m.ply", {0, 0, 0}, {0, 0, 1}), OutputError);
    const Particles p = make(10000);
    inject_write_failure_after(5000);
    try {
        write_particles_ply(dir.path() / "film_0000.ply", p.set());
        FAIL() << "no error";
    } catch (const OutputError& e) {
        EXPECT_NE(std::string(e.what()).find("film_0000.ply"), std::string::npos) << e.what();
    }
    inject_write_failure_after(SIZE_MAX);
    EXPECT_TRUE(list_files(dir.path()).empty());
}
