// OUT/fountain.json: the keys, the files switched on, time codes, resumes.
#include "output/manifest.hpp"

#include "output_test_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

using namespace fountain;
using namespace fountain::output;
using fountain::test::TempDir;

namespace {
Manifest wedge() {
    Manifest m;
    m.run.frame_rate = 24;
    m.run.dt = 1.0 / 240;
    m.run.first_frame = 0;
    m.run.last_frame = 240;
    m.run.modules = {{"film", "surface", {"fountain.wetmap/1", "fountain.film/1"}, "column", 1000.0},
                     {"spray", "spray", {}, "", std::nullopt},
                     {"pool", "wave", {"fountain.heightfield/1"}, "", std::nullopt}};
    m.frames = {1, 2, 3};
    m.camera = {{2, -3, 1.5}, {0, 0, 0.3}, {0, 0, 1}, 40, 960, 540};
    m.geometry = {{"column", "geometry/column.obj", "film"}, {"basin", "geometry/basin.obj", ""}};
    return m;
}
}  // namespace

TEST(Manifest, HasTheDocumentedKeysInOrder) {
    Manifest m = wedge();
    OutputSettings s;
    s.spray_vdb.enabled = true;
    s.wetmap = true;
    s.film_mesh.enabled = true;
    m.files = output_file_patterns(s);
    const auto j = nlohmann::ordered_json::parse(m.json());
    std::vector<std::string> keys;
    for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
    EXPECT_EQ(keys, (std::vector<std::string>{"format", "version", "frame_rate", "dt", "every", "frames", "time_codes",
                                              "modules", "geometry", "camera", "files"}));
    EXPECT_EQ(j["format"], "fountain-output");
    EXPECT_EQ(j["version"], 1);
    EXPECT_EQ(j["frames"], nlohmann::json({1, 2, 3}));
    EXPECT_EQ(j["time_codes"]["start"], 1);
    EXPECT_EQ(j["time_codes"]["end"], 240);
    EXPECT_EQ(j["modules"]["film"]["geometry"], "column");
    EXPECT_EQ(j["modules"]["film"]["density"], 1000.0);
    EXPECT_EQ(j["modules"]["film"]["capabilities"], nlohmann::json({"fountain.wetmap/1", "fountain.film/1"}));
    EXPECT_EQ(j["modules"]["spray"]["capabilities"], nlohmann::json::array());
    EXPECT_FALSE(j["modules"]["spray"].contains("density"));
    EXPECT_EQ(j["geometry"]["column"]["wetmap_module"], "film");
    EXPECT_FALSE(j["geometry"]["basin"].contains("wetmap_module"));
    EXPECT_EQ(j["camera"]["size"], nlohmann::json({960, 540}));
    EXPECT_EQ(j["camera"]["fov"], 40.0);
    // Only what is switched on (the preview is on by default).
    std::vector<std::string> files;
    for (auto it = j["files"].begin(); it != j["files"].end(); ++it) files.push_back(it.key());
    EXPECT_EQ(files, (std::vector<std::string>{"preview", "spray_vdb", "film_mesh", "wetmap", "wetmap_uv"}));
    EXPECT_EQ(j["files"]["film_mesh"], "film/{module}_{frame:04d}.ply");
}

TEST(Manifest, TimeCodesFollowEveryAndTheRunsEnd) {
    Manifest m = wedge();
    m.frames.clear();
    m.every = 5;
    m.run.last_frame = 23;
    EXPECT_EQ(m.time_codes(), std::make_pair(5, 20));
    m.run.first_frame = 20;  // resumed at 20: earlier frames come from the folder
    m.frames = {5, 10, 15, 20};
    m.run.last_frame = 40;
    EXPECT_EQ(m.time_codes(), std::make_pair(5, 40));
    m.frames.clear();
    m.run.last_frame = 20;  // nothing to run
    EXPECT_EQ(m.time_codes(), std::make_pair(20, 20));
}

TEST(Manifest, WrittenSafelyAndReadBackForAResume) {
    TempDir dir;
    Manifest m = wedge();
    m.write(dir.path());
    EXPECT_EQ(test::list_files(dir.path()), std::vector<std::string>{"fountain.json"});
    const auto& files = m.files;
    const auto& mods = m.run.modules;
    EXPECT_EQ(manifest_frames_before(dir.path(), 3, 1, files, mods), (std::vector<int>{1, 2}));
    EXPECT_TRUE(manifest_frames_before(dir.path() / "none", 3, 1, files, mods).empty());
    std::ofstream(dir.path() / "fountain.json") << "{not json";
    EXPECT_TRUE(manifest_frames_before(dir.path(), 3, 1, files, mods).empty());
}

TEST(Manifest, AResumeAfterAKillFindsTheFramesByTheirFiles) {
    // A killed run left its start manifest (no frames) and frame files.
    TempDir dir;
    Manifest m;
    m.files = {{"pool_mesh", "pool/{module}_{frame:04d}.ply"}, {"wetmap_uv", "wetmap/{module}_uv.obj"}};
    m.run.modules = {ModuleInfo{"spray", "spray", {}, "", {}}, ModuleInfo{"pool", "wave", {}, "", {}}};
    m.write(dir.path());
    std::filesystem::create_directories(dir.path() / "pool");
    for (int f : {2, 4, 6}) std::ofstream(dir.path() / "pool" / ("pool_000" + std::to_string(f) + ".ply")) << "x";
    EXPECT_EQ(manifest_frames_before(dir.path(), 5, 2, m.files, m.run.modules), (std::vector<int>{2, 4}));
    EXPECT_EQ(manifest_frames_before(dir.path(), 7, 2, m.files, m.run.modules), (std::vector<int>{2, 4, 6}));
}
