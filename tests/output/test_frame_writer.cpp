#include "run/frame_writer.hpp"

#include "output/png_io.hpp"
#include "output/safe_file.hpp"
#include "output_test_util.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

using namespace fountain;
using namespace fountain::output;
using fountain::test::list_files;
using fountain::test::TempDir;

namespace {
// A small scene: a box with a wet map, a film and a spray set, a pool.
struct Scene {
    geometry::Mesh box = test::box_mesh({-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5});
    std::vector<float> texels = std::vector<float>(12 * 4 * 4, 0.5f);
    std::vector<double> pos = {0, 0, 0.6, 0.1, 0, 0.7}, vel = {0, 0, 1, 0, 0, 1}, mass = {1e-4, 1e-4};
    std::vector<uint64_t> id = {1, 2};
    std::vector<double> h = std::vector<double>(16, -0.4), g = std::vector<double>(16, -0.6);
    std::vector<uint8_t> mask = std::vector<uint8_t>(16, 1);
    Snapshot snapshot(int frame) const {
        Snapshot s;
        s.frame = frame;
        s.time = frame * 0.04;
        s.meshes.push_back(&box);
        for (const char* type : {"surface", "spray"}) {
            ParticleSet p;
            p.module = type == std::string("surface") ? "film" : "jet";
            p.type = type;
            // What the built-in modules answer: tools read these, not the type.
            p.capabilities = {type == std::string("surface") ? FTN_CAP_FILM : FTN_CAP_DROPS};
            p.count = 2;
            p.position = pos.data();
            p.velocity = vel.data();
            p.mass = mass.data();
            p.id = id.data();
            s.particles.push_back(p);
        }
        FieldView f;
        f.module = "pool";
        f.grid.struct_size = sizeof f.grid;
        f.grid.nx = f.grid.ny = 4;
        f.grid.origin[0] = f.grid.origin[1] = -1;
        f.grid.dx = f.grid.dy = 0.5;
        f.grid.height = h.data();
        f.grid.ground = g.data();
        f.grid.mask = mask.data();
        s.fields.push_back(f);
        WetmapView w;
        w.module = "film";
        w.mesh = &box;
        w.map.struct_size = sizeof w.map;
        w.map.triangle_count = 12;
        w.map.resolution = 4;
        w.map.texels = texels.data();
        s.wetmaps.push_back(w);
        return s;
    }
};

// The run the writers are told about, and the state it starts from.
RunInfo run_info() {
    RunInfo r;
    r.last_frame = 5;
    r.modules = {{"film", "surface", {"fountain.wetmap/1"}, "box", std::nullopt}};
    return r;
}
const Snapshot& start() {
    static const Scene scene;
    static const Snapshot snapshot = scene.snapshot(0);
    return snapshot;
}

OutputSettings nothing() {
    OutputSettings o;
    o.preview.enabled = false;
    return o;
}

// Sets an environment variable for one test.
struct ScopedEnv {
    std::string name, old;
    bool had;
    ScopedEnv(const char* n, const std::string& value) : name(n) {
        const char* v = std::getenv(n);
        had = v != nullptr;
        if (had) old = v;
        ::setenv(n, value.c_str(), 1);
    }
    ~ScopedEnv() {
        if (had)
            ::setenv(name.c_str(), old.c_str(), 1);
        else
            ::unsetenv(name.c_str());
    }
};
}  // namespace

TEST(FrameWriter, FrameNamesHaveFourDigits) {
    EXPECT_EQ(frame_name("frame_", 7), "frame_0007");
    EXPECT_EQ(frame_name("x_", 12345), "x_12345");
    EXPECT_THROW(frame_name("x_", -1), OutputError);
}

TEST(FrameWriter, EverythingOffWritesOnlyTheManifest) {
    TempDir dir;
    Scene scene;
    FrameWriter w(nothing(), dir.path() / "out", run_info(), start());
    for (int f = 0; f < 3; ++f) w.write(scene.snapshot(f));
    w.finish();
    EXPECT_EQ(list_files(dir.path() / "out"), std::vector<std::string>{"fountain.json"});
}

TEST(FrameWriter, OnlyWhatIsAskedEveryNthFrame) {
    TempDir dir;
    Scene scene;
    OutputSettings o = nothing();
    o.particles = true;
    o.every = 2;
    FrameWriter w(o, dir.path(), run_info(), start());
    for (int f = 0; f < 5; ++f) w.write(scene.snapshot(f));
    EXPECT_EQ(list_files(dir.path()),
              (std::vector<std::string>{"fountain.json", "particles/film_0000.ply", "particles/film_0002.ply", "particles/film_0004.ply",
                                        "particles/jet_0000.ply", "particles/jet_0002.ply", "particles/jet_0004.ply"}));
    const auto ply = test::read_ply(dir.path() / "particles/jet_0002.ply");
    EXPECT_EQ(ply.find("vertex")->count, 2u);
    EXPECT_FLOAT_EQ(ply.find("vertex")->rows[1][2], 0.7f);
}

TEST(FrameWriter, PoolAndWetmapFiles) {
    TempDir dir;
    Scene scene;
    OutputSettings o = nothing();
    o.pool_mesh = true;
    o.wetmap = true;
    FrameWriter w(o, dir.path(), run_info(), start());
    w.write(scene.snapshot(0));
    w.write(scene.snapshot(1));
    EXPECT_EQ(list_files(dir.path()),
              (std::vector<std::string>{"fountain.json", "pool/pool_0000.ply", "pool/pool_0001.ply", "wetmap/film_0000.png",
                                        "wetmap/film_0001.png", "wetmap/film_uv.obj"}));
    const auto pool = test::read_ply(dir.path() / "pool/pool_0001.ply");
    EXPECT_EQ(pool.find("vertex")->count, 16u);
    EXPECT_EQ(pool.find("face")->count, 18u);
}

TEST(FrameWriter, PreviewAndSprayWhenTheBuildHasThem) {
    TempDir dir;
    Scene scene;
    OutputSettings o = nothing();
    o.preview.enabled = true;
    o.preview.width = 64;
    o.preview.height = 48;
    o.spray_vdb.enabled = true;
    o.spray_vdb.voxel = 0.01;
    o.spray_vdb.mesh = true;
    if (!build_has_preview() || !build_has_openvdb()) {
        try {
            FrameWriter w(o, dir.path(), run_info(), start());
            FAIL() << "no error";
        } catch (const OutputError& e) {
            EXPECT_NE(std::string(e.what()).find("this build"), std::string::npos) << e.what();
        }
        return;
    }
    FrameWriter w(o, dir.path(), run_info(), start());
    w.write(scene.snapshot(3));
    EXPECT_EQ(list_files(dir.path()),
              (std::vector<std::string>{"fountain.json", "preview/frame_0003.png", "spray/spray_0003.ply", "spray/spray_0003.vdb"}));
}

// The preview shows the spray's level set as water: its spheres when the
// drops are spheres, its mesh for anisotropic kernels (no spray .ply
// asked for either way), and the same place either way.
TEST(FrameWriter, PreviewDrawsTheSpraySurfaceWithOrWithoutItsMesh) {
    if (!build_has_preview() || !build_has_openvdb()) GTEST_SKIP() << "no preview or OpenVDB in this build";
    Scene scene;
    scene.mass = {1e-2, 1e-2};  // 13 mm drops, 0.1 m apart: about 9 pixels across from 0.5 m
    auto preview = [&](bool anisotropic, bool points) {
        TempDir dir;
        OutputSettings o = nothing();
        o.preview.enabled = true;
        o.preview.width = 160;
        o.preview.height = 120;
        o.preview.has_camera = true;
        o.preview.eye[0] = 0.05, o.preview.eye[1] = -0.5, o.preview.eye[2] = 0.65;
        o.preview.target[0] = 0.05, o.preview.target[2] = 0.65;
        o.preview.water_points = points;
        o.spray_vdb.enabled = true;
        o.spray_vdb.voxel = 0.002;
        o.spray_vdb.anisotropic = anisotropic;
        FrameWriter w(o, dir.path(), run_info(), start());
        w.write(scene.snapshot(1));
        EXPECT_FALSE(std::filesystem::exists(dir.path() / "spray" / "spray_0001.ply"));
        return read_png(dir.path() / "preview" / "frame_0001.png");
    };
    const Image spheres = preview(false, false), mesh = preview(true, false), points = preview(false, true);
    auto water_pixels = [](const Image& img) {
        int n = 0;
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x) n += img.at(x, y)[2] > img.at(x, y)[0] + 40;
        return n;
    };
    EXPECT_NE(spheres.pixels, points.pixels);
    EXPECT_NE(mesh.pixels, points.pixels);
    // Two drops of 13 mm radius: about 2 x 80 pixels of water each way.
    EXPECT_GT(water_pixels(spheres), 100);
    EXPECT_NEAR(double(water_pixels(mesh)), double(water_pixels(spheres)), 0.25 * water_pixels(spheres));
}

TEST(FrameWriter, UnwritableFolderIsAnError) {
    TempDir dir;
    { std::ofstream(dir.path() / "file") << "x"; }
    OutputSettings o = nothing();
    EXPECT_THROW(FrameWriter(o, dir.path() / "file" / "out", run_info(), start()), OutputError);
}

TEST(FrameWriter, InjectedWriteFailureIsAnErrorAndLeavesNoFile) {
    TempDir dir;
    Scene scene;
    OutputSettings o = nothing();
    o.pool_mesh = true;
    FrameWriter w(o, dir.path(), run_info(), start());
    inject_write_failure_after(10);
    EXPECT_THROW(w.write(scene.snapshot(0)), OutputError);
    inject_write_failure_after(SIZE_MAX);
    EXPECT_EQ(list_files(dir.path()), std::vector<std::string>{"fountain.json"});
}

TEST(FrameWriter, BadSettingsAndNamesAreErrors) {
    TempDir dir;
    OutputSettings o = nothing();
    o.every = 0;
    EXPECT_THROW(FrameWriter(o, dir.path(), run_info(), start()), OutputError);
    if (build_has_preview()) {
        OutputSettings cam;
        cam.preview.has_camera = true;  // eye == target == origin
        EXPECT_THROW(FrameWriter(cam, dir.path(), run_info(), start()), OutputError);
    }
    Scene scene;
    OutputSettings p = nothing();
    p.particles = true;
    FrameWriter w(p, dir.path(), run_info(), start());
    Snapshot s = scene.snapshot(0);
    s.particles[0].module = "../escape";
    EXPECT_THROW(w.write(s), OutputError);
}

TEST(FrameWriter, VideoWithoutFfmpegIsOnlyAWarning) {
    if (!build_has_preview()) GTEST_SKIP() << "no preview in this build";
    TempDir dir;
    Scene scene;
    OutputSettings o = nothing();
    o.preview.enabled = true;
    o.preview.width = 32;
    o.preview.height = 24;
    o.preview.video = true;
    ScopedEnv path("PATH", (dir.path() / "empty").string());
    FrameWriter w(o, dir.path() / "out", run_info(), start());
    w.write(scene.snapshot(0));
    EXPECT_NO_THROW(w.finish());
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "preview.mp4"));
}

TEST(FrameWriter, VideoIsEncodedByFfmpegOnPath) {
    if (!build_has_preview()) GTEST_SKIP() << "no preview in this build";
    TempDir dir;
    // A stand-in ffmpeg that records its arguments and writes its last one.
    const auto bin = dir.path() / "bin";
    std::filesystem::create_directories(bin);
    {
        std::ofstream f(bin / "ffmpeg");
        f << "#!/bin/sh\necho \"$@\" > \"" << (dir.path() / "args").string()
          << "\"\nfor last; do :; done\necho video > \"$last\"\n";
    }
    std::filesystem::permissions(bin / "ffmpeg", std::filesystem::perms::owner_all);
    Scene scene;
    OutputSettings o = nothing();
    o.preview.enabled = true;
    o.preview.width = 32;
    o.preview.height = 24;
    o.preview.video = true;
    ScopedEnv path("PATH", bin.string() + ":/usr/bin:/bin");
    FrameWriter w(o, dir.path() / "out", run_info(), start());
    for (int f = 0; f < 3; ++f) w.write(scene.snapshot(f));
    w.finish();
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / "preview.mp4"));
    std::ifstream args(dir.path() / "args");
    std::string line;
    std::getline(args, line);
    EXPECT_NE(line.find("-framerate 25"), std::string::npos) << line;  // 3 frames 0.04 s apart
    EXPECT_NE(line.find("frame_*.png"), std::string::npos) << line;
}

// What is surfaced into spray/ is read from the capability, not the type: a
// set of another type answering fountain.drops/1 is in the level set, a set
// typed "spray" answering nothing is not.
TEST(FrameWriter, SprayHoldsTheSetsOfDropsWhateverTheirType) {
    if (!build_has_openvdb()) GTEST_SKIP() << "no OpenVDB in this build";
    OutputSettings o = nothing();
    o.spray_vdb.enabled = true;
    o.spray_vdb.voxel = 0.01;
    o.spray_vdb.mesh = true;
    std::vector<double> pos = {0, 0, 0.6, 0.01, 0, 0.6}, vel(6, 0.0), mass = {1e-4, 1e-4};
    std::vector<uint64_t> id = {1, 2};
    auto vertices = [&](const std::string& type, std::vector<std::string> capabilities) {
        TempDir dir;
        ParticleSet p;
        p.module = "mist";
        p.type = type;
        p.capabilities = std::move(capabilities);
        p.count = 2;
        p.position = pos.data();
        p.velocity = vel.data();
        p.mass = mass.data();
        p.id = id.data();
        Snapshot s;
        s.frame = 1;
        s.particles.push_back(p);
        FrameWriter w(o, dir.path(), run_info(), start());
        w.write(s);
        const auto ply = fountain::test::read_ply(dir.path() / "spray/spray_0001.ply");
        return ply.find("vertex") ? ply.find("vertex")->rows.size() : size_t(0);
    };
    EXPECT_GT(vertices("drip", {FTN_CAP_DROPS}), 0u);
    EXPECT_EQ(vertices("spray", {}), 0u);
    EXPECT_EQ(vertices("spray", {FTN_CAP_DROPS}), vertices("drip", {FTN_CAP_DROPS}));
}
