// The CLI's output run with a film module (test plugin with a synthetic
// fountain.film/1 field): the manifest, the film layer, the geometry.
#include "output_test_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

using fountain::test::TempDir;

namespace {

int run(const std::string& args) {
    const std::string cmd = std::string(FOUNTAIN_ENGINE) + " --quiet --plugins " + FOUNTAIN_TEST_PLUGINS + " " + args;
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json read_json(const std::filesystem::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

}  // namespace

TEST(OutputRun, ManifestFilmLayerAndGeometry) {
    TempDir dir;
    const auto out = dir.path() / "out";
    ASSERT_EQ(run("--out " + out.string() + " " + FOUNTAIN_TEST_SCENES "/film_run.yaml"), 0);
    const auto j = read_json(out / "fountain.json");
    EXPECT_EQ(j["format"], "fountain-output");
    EXPECT_EQ(j["version"], 1);
    EXPECT_EQ(j["frame_rate"], 25.0);
    EXPECT_EQ(j["dt"], 0.01);
    EXPECT_EQ(j["frames"], nlohmann::json({1, 2, 3}));
    EXPECT_EQ(j["time_codes"], nlohmann::json({{"start", 1}, {"end", 3}}));
    EXPECT_EQ(j["modules"]["film"]["type"], "test_film");
    EXPECT_EQ(j["modules"]["film"]["geometry"], "cube");
    EXPECT_EQ(j["modules"]["film"]["capabilities"], nlohmann::json({"fountain.wetmap/1", "fountain.film/1"}));
    EXPECT_EQ(j["modules"]["film"]["density"], 1000.0);
    EXPECT_EQ(j["modules"]["air"]["capabilities"], nlohmann::json::array());
    EXPECT_EQ(j["geometry"]["cube"], nlohmann::json({{"file", "geometry/cube.obj"}, {"wetmap_module", "film"}}));
    EXPECT_EQ(j["geometry"]["floor"], nlohmann::json({{"file", "geometry/floor.obj"}}));
    EXPECT_EQ(j["files"], nlohmann::json({{"particles", "particles/{module}_{frame:04d}.ply"},
                                          {"film_mesh", "film/{module}_{frame:04d}.ply"}}));
    EXPECT_EQ(j["film_mesh"]["min_thickness"], 0.0);
    // The automatic camera (no preview camera in the scene) is written out.
    EXPECT_EQ(j["camera"]["size"], nlohmann::json({960, 540}));
    EXPECT_EQ(j["camera"]["fov"], 40.0);
    EXPECT_EQ(j["camera"]["up"], nlohmann::json({0.0, 0.0, 1.0}));

    for (int f = 1; f <= 3; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "film/film_%04d.ply", f);
        ASSERT_TRUE(std::filesystem::exists(out / name)) << name;
    }
    // The upper half of a unit cube wet at 1 mm: about 1 + 4 * 0.5 m^2 of
    // 1 mm (the texel centres above z = 0.5), as a closed layer.
    const auto ply = fountain::test::read_ply(out / "film/film_0002.ply");
    double volume = 0;
    for (const auto& c : ply.comments)
        if (c.rfind("water_volume ", 0) == 0) volume = std::stod(c.substr(13));
    EXPECT_NEAR(volume, 3e-3, 0.5e-3);
    const auto* faces = ply.find("face");
    ASSERT_NE(faces, nullptr);
    std::map<std::pair<int, int>, int> edges;
    for (const auto& f : faces->rows)
        for (int k = 0; k < 3; ++k) {
            const int a = int(f[k]), b = int(f[(k + 1) % 3]);
            ++edges[{std::min(a, b), std::max(a, b)}];
        }
    for (const auto& [e, n] : edges) ASSERT_EQ(n, 2) << e.first << "-" << e.second;
    const int vz = ply.column("vertex", "vz");
    ASSERT_GE(vz, 0);
    EXPECT_FLOAT_EQ(float(ply.find("vertex")->rows[0][vz]), -0.5f);

    // Geometry once, world space; the film's mesh with the wet-map UVs.
    std::ifstream cube(out / "geometry/cube.obj"), floor(out / "geometry/floor.obj");
    std::string line, all;
    int vt = 0;
    while (std::getline(cube, line)) vt += line.rfind("vt ", 0) == 0;
    EXPECT_EQ(vt, 36);
    float zmin = 1e9f;
    while (std::getline(floor, line))
        if (line.rfind("v ", 0) == 0) zmin = std::min(zmin, std::stof(line.substr(line.rfind(' '))));
    EXPECT_FLOAT_EQ(zmin, -2.f);
}

TEST(OutputRun, ResumedRunKeepsTheEarlierFramesInTheManifest) {
    TempDir dir;
    const auto out = dir.path() / "out";
    const auto state = dir.path() / "state.bin";
    const std::string scene = FOUNTAIN_TEST_SCENES "/film_run.yaml";
    ASSERT_EQ(run("--frames 2 --save-state " + state.string() + " --out " + out.string() + " " + scene), 0);
    EXPECT_EQ(read_json(out / "fountain.json")["frames"], nlohmann::json({1, 2}));
    ASSERT_EQ(run("--resume " + state.string() + " --out " + out.string() + " " + scene), 0);
    const auto j = read_json(out / "fountain.json");
    EXPECT_EQ(j["frames"], nlohmann::json({1, 2, 3}));
    EXPECT_EQ(j["time_codes"], nlohmann::json({{"start", 1}, {"end", 3}}));
}

TEST(OutputRun, PreviewDrawsTheFilmLayerOrThePoints) {
    if (!FOUNTAIN_OUTPUT_HAS_PREVIEW) GTEST_SKIP() << "no preview in this build";
    TempDir dir;
    const std::string scene = FOUNTAIN_TEST_SCENES "/film_run.yaml";
    for (const char* water : {"surface", "points"}) {
        const auto out = dir.path() / water;
        ASSERT_EQ(run("--frames 1 --set 'output.preview={size: [64, 48], water: " + std::string(water) + "}' --out " +
                      out.string() + " " + scene),
                  0);
        EXPECT_TRUE(std::filesystem::exists(out / "preview/frame_0001.png"));
        EXPECT_EQ(read_json(out / "fountain.json")["files"]["preview"], "preview/frame_{frame:04d}.png");
    }
    // The layer shows in the surface preview only (the film module has no points).
    auto bytes = [&](const char* water) {
        std::ifstream in(dir.path() / water / "preview/frame_0001.png", std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    EXPECT_NE(bytes("surface"), bytes("points"));
    // A wrong value is a scene error (exit code 2).
    EXPECT_EQ(run("--check --set 'output.preview={water: drops}' " + scene + " 2>/dev/null"), 2);
}

namespace {

std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

const std::string kSixFrames = " --set simulation.duration=0.24 ";  // 6 frames at 25 frames/s

}  // namespace

// A resumed run into the same folder keeps the records of the frames before
// the restart: the folder's stats.jsonl is the one of an uninterrupted run.
TEST(OutputRun, ResumedRunKeepsTheEarlierStatsRecords) {
    TempDir dir;
    const std::string scene = FOUNTAIN_TEST_SCENES "/film_run.yaml";
    const auto one = dir.path() / "one", two = dir.path() / "two", state = dir.path() / "state.bin";
    ASSERT_EQ(run(kSixFrames + "--out " + one.string() + " " + scene), 0);
    ASSERT_EQ(run(kSixFrames + "--frames 4 --save-state " + state.string() + " --out " + two.string() + " " + scene), 0);
    ASSERT_EQ(run(kSixFrames + "--resume " + state.string() + " --out " + two.string() + " " + scene), 0);
    const std::string stats = read_text(one / "stats.jsonl");
    EXPECT_EQ(std::count(stats.begin(), stats.end(), '\n'), 6);
    EXPECT_EQ(read_text(two / "stats.jsonl"), stats);
}

// A run with checkpoints that fails (here: a frame file that cannot be
// written) leaves stats.jsonl.part, as a killed run does, so a resume from
// the last checkpoint keeps the records up to it. Without checkpoints a
// failure leaves no temporary file.
TEST(OutputRun, CheckpointResumeAfterAnErrorKeepsTheEarlierStatsRecords) {
    TempDir dir;
    const std::string scene = FOUNTAIN_TEST_SCENES "/film_run.yaml";
    const auto one = dir.path() / "one", out = dir.path() / "out", plain = dir.path() / "plain";
    ASSERT_EQ(run(kSixFrames + "--out " + one.string() + " " + scene), 0);
    // A folder where frame 5's particle file goes: writing it fails (exit 4).
    for (const auto& d : {out, plain}) std::filesystem::create_directories(d / "particles" / "air_0005.ply");
    ASSERT_EQ(run(kSixFrames + "--checkpoint-every 2 --out " + out.string() + " " + scene + " 2>/dev/null"), 4);
    ASSERT_EQ(run(kSixFrames + "--out " + plain.string() + " " + scene + " 2>/dev/null"), 4);
    EXPECT_FALSE(std::filesystem::exists(plain / "stats.jsonl.part"));
    EXPECT_FALSE(std::filesystem::exists(plain / "stats.jsonl"));
    ASSERT_TRUE(std::filesystem::exists(out / "stats.jsonl.part"));
    ASSERT_TRUE(std::filesystem::exists(out / "checkpoint.state"));
    std::filesystem::remove(out / "particles" / "air_0005.ply");
    ASSERT_EQ(run(kSixFrames + "--checkpoint-every 2 --resume " + (out / "checkpoint.state").string() + " --out " +
                  out.string() + " " + scene),
              0);
    EXPECT_FALSE(std::filesystem::exists(out / "stats.jsonl.part"));
    EXPECT_EQ(read_text(out / "stats.jsonl"), read_text(one / "stats.jsonl"));
}

// A third-party module that is not typed "spray" but answers
// fountain.drops/1 (the example plugin's drip) is surfaced into spray/.
TEST(OutputRun, DropsOfAModuleNotTypedSprayAreSurfaced) {
    if (!FOUNTAIN_OUTPUT_HAS_OPENVDB) GTEST_SKIP() << "no OpenVDB in this build";
    TempDir dir;
    const auto out = dir.path() / "out";
    const std::string cmd = std::string(FOUNTAIN_ENGINE) + " --quiet --plugins " + FOUNTAIN_DRIP_PLUGIN + " --out " +
                            out.string() + " " + FOUNTAIN_TEST_SCENES "/drops_run.yaml";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const auto ply = fountain::test::read_ply(out / "spray/spray_0003.ply");
    ASSERT_NE(ply.find("vertex"), nullptr);
    EXPECT_GT(ply.find("vertex")->rows.size(), 100u);
    EXPECT_EQ(read_json(out / "fountain.json")["modules"]["mist"]["type"], "drip");
}

// --write-queue: how many frames may wait for the writer; every value
// writes the same bytes, and the end-of-run summary says where the time went.
TEST(OutputRun, WriteQueueOptionWritesTheSameFilesAndTheSummaryShowsTheTimes) {
    TempDir dir;
    const std::string scene = FOUNTAIN_TEST_SCENES "/film_run.yaml";
    auto all_files = [](const std::filesystem::path& d) {
        std::map<std::string, std::string> found;
        for (const auto& e : std::filesystem::recursive_directory_iterator(d))
            if (e.is_regular_file()) found[std::filesystem::relative(e.path(), d).string()] = read_text(e.path());
        return found;
    };
    const auto in_line = dir.path() / "q0", queued = dir.path() / "q3", log = dir.path() / "log.txt";
    ASSERT_EQ(run(kSixFrames + "--write-queue 0 --out " + in_line.string() + " " + scene), 0);
    // Without --quiet: the summary on stderr.
    const std::string cmd = std::string(FOUNTAIN_ENGINE) + " --plugins " + FOUNTAIN_TEST_PLUGINS + kSixFrames +
                            "--write-queue 3 --out " + queued.string() + " " + scene + " 2> " + log.string();
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    EXPECT_EQ(all_files(in_line), all_files(queued));
    const std::string summary = read_text(log);
    EXPECT_NE(summary.find("time: wall"), std::string::npos) << summary;
    EXPECT_NE(summary.find("film "), std::string::npos) << summary;  // per module
    EXPECT_NE(summary.find("writer beside the simulation (up to 3 frames queued)"), std::string::npos) << summary;
    EXPECT_NE(summary.find("time: CPU"), std::string::npos) << summary;
    EXPECT_EQ(run("--write-queue -1 --check " + scene + " 2>/dev/null"), 64);  // a usage error
}
