// OutputRun's writer beside the simulation (a bounded queue of frame
// copies): the same bytes as writing in line, checkpoints that claim only
// written frames, errors that reach the caller, hooks in their places.
#include "output/output_error.hpp"
#include "output_test_util.hpp"
#include "run/output_run.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using fountain::OutputRun;
using fountain::Simulation;
using fountain::test::TempDir;
namespace fs = std::filesystem;

namespace {

std::unique_ptr<Simulation> film_scene(int frames, std::vector<std::string> overrides = {}) {
    fountain::Options opt;
    std::stringstream plugins(FOUNTAIN_TEST_PLUGINS);
    for (std::string p; std::getline(plugins, p, ',');) opt.plugin_paths.push_back(p);
    opt.overrides = std::move(overrides);
    opt.overrides.push_back("simulation.duration=" + std::to_string(frames / 25.0));  // 25 frames/s
    return Simulation::load(FOUNTAIN_TEST_SCENES "/film_run.yaml", opt);
}

// Relative path -> bytes of every file under the folder.
std::map<std::string, std::string> files(const fs::path& dir) {
    std::map<std::string, std::string> found;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) {
            std::ifstream in(e.path(), std::ios::binary);
            found[fs::relative(e.path(), dir).string()] = std::string(std::istreambuf_iterator<char>(in), {});
        }
    return found;
}

std::map<std::string, std::string> run_into(const fs::path& out, int write_queue, int checkpoint_every = 0,
                                            std::vector<std::string> overrides = {}) {
    auto sim = film_scene(12, std::move(overrides));
    OutputRun run(*sim, {out, 12, checkpoint_every, write_queue});
    run.run();
    run.finish();
    EXPECT_EQ(run.timings().frames, 12);
    return files(out);
}

// Runs to frame 12 with the writer beside (a queue of 2) and returns the
// writer's error, or "" if there was none.
std::string failed_run(Simulation& sim, const fs::path& out) {
    OutputRun run(sim, {out, 12, 0, 2});
    try {
        run.run();
        run.finish();
    } catch (const fountain::output::OutputError& e) {
        return e.what();
    }
    return "";
}

// Runs with write queues q = 1.. against the files written in line (returned).
std::map<std::string, std::string> expect_same_files_queued(const fs::path& dir, int queues, int checkpoint_every,
                                                            const std::vector<std::string>& overrides = {}) {
    const auto in_line = run_into(dir / "q0", 0, checkpoint_every, overrides);
    for (int q = 1; q <= queues; ++q) {
        const auto queued = run_into(dir / ("q" + std::to_string(q)), q, checkpoint_every, overrides);
        EXPECT_EQ(queued.size(), in_line.size()) << "queue " << q;  // no pending checkpoint is left either
        for (const auto& [name, bytes] : in_line)
            EXPECT_TRUE(queued.count(name) && queued.at(name) == bytes) << name << ", queue " << q;
    }
    return in_line;
}

// Whenever the simulation is between frames, OUT/checkpoint.state (if
// any) is of a frame whose stats records and files (its preview too, with
// a preview) are on disk; the newest checkpoint seen.
int newest_checkpoint_behind_its_files(const fs::path& out, const std::vector<std::string>& overrides) {
    auto sim = film_scene(12, overrides);
    OutputRun run(*sim, {out, 12, 2, 3});
    int newest = 0;
    OutputRun::Hooks hooks;
    hooks.stepped = [&] {
        if (!fs::exists(out / "checkpoint.state")) return;
        auto resumed = film_scene(12, overrides);
        resumed->load_state((out / "checkpoint.state").string());
        const int frame = resumed->frame();
        EXPECT_LE(frame, sim->frame());
        newest = std::max(newest, frame);
        std::ifstream part(out / "stats.jsonl.part");
        int records = 0;
        for (std::string line; std::getline(part, line);) records += !line.empty() && line.back() == '}';
        EXPECT_GE(records, frame) << "checkpoint of frame " << frame << " ahead of its stats records";
        char name[32];
        std::snprintf(name, sizeof name, "film/film_%04d.ply", frame);
        EXPECT_TRUE(fs::exists(out / name)) << "checkpoint of frame " << frame << " ahead of its files";
        std::snprintf(name, sizeof name, "preview/frame_%04d.png", frame);
        EXPECT_EQ(fs::exists(out / name), fs::exists(out / "preview")) << "checkpoint of frame " << frame << " ahead of its preview";
    };
    run.run(hooks);
    run.finish();
    return newest;
}

}  // namespace

TEST(OutputPipeline, SameBytesAsWritingInLine) {
    TempDir dir;
    const auto in_line = expect_same_files_queued(dir.path(), 3, 5);
    EXPECT_TRUE(in_line.count("stats.jsonl"));
    EXPECT_TRUE(in_line.count("checkpoint.state"));
    EXPECT_TRUE(in_line.count("film/film_0012.ply"));
}

TEST(OutputPipeline, AStatsOnlyRunListsTheSameFrames) {
    // No frame file switched on: the queue carries no state, only the clock.
    TempDir dir;
    const std::vector<std::string> off = {"output.film_mesh=false", "output.particles=false", "output.geometry=false"};
    const auto in_line = run_into(dir.path() / "q0", 0, 0, off), queued = run_into(dir.path() / "q2", 2, 0, off);
    ASSERT_EQ(in_line.size(), 2u);  // fountain.json, stats.jsonl
    EXPECT_TRUE(in_line == queued);
}

TEST(OutputPipeline, ACheckpointClaimsOnlyFramesWhoseFilesAreWritten) {
    TempDir dir;
    EXPECT_GE(newest_checkpoint_behind_its_files(dir.path() / "out", {}), 2);
}

TEST(OutputPipeline, AWriterErrorReachesTheCallerAndLeavesNoStatsFile) {
    TempDir dir;
    const fs::path out = dir.path() / "out";
    fs::create_directories(out / "particles" / "air_0005.ply");  // frame 5's particle file cannot be written
    auto sim = film_scene(12);
    const std::string error = failed_run(*sim, out);
    EXPECT_NE(error.find("air_0005.ply"), std::string::npos) << error;
    EXPECT_LE(sim->frame(), 5 + 1 + 2 + 1);  // the simulation stopped within the queue's reach
    EXPECT_FALSE(fs::exists(out / "stats.jsonl"));
    EXPECT_FALSE(fs::exists(out / "stats.jsonl.part"));
    EXPECT_TRUE(fs::exists(out / "particles" / "air_0004.ply"));
    EXPECT_FALSE(fs::exists(out / "particles" / "air_0006.ply"));  // nothing after the failed frame
}

TEST(OutputPipeline, HooksSeeTheirFrames) {
    TempDir dir;
    const fs::path out = dir.path() / "out";
    auto sim = film_scene(6);
    OutputRun run(*sim, {out, 6, 0, 2});
    int stepped = 0, after = 0;
    OutputRun::Hooks hooks;
    hooks.stepped = [&] { EXPECT_EQ(sim->frame(), ++stepped); };
    hooks.after_frame = [&] {  // once the frame's files are written
        ++after;
        EXPECT_TRUE(fs::exists(out / "film" / ("film_000" + std::to_string(after) + ".ply")));
    };
    run.run(hooks);
    run.finish();
    EXPECT_EQ(stepped, 6);
    EXPECT_EQ(after, 6);
}

TEST(OutputPipeline, AnAbandonedRunWritesTheFramesItStepped) {
    TempDir dir;
    const fs::path out = dir.path() / "out";
    auto sim = film_scene(12);
    {
        OutputRun run(*sim, {out, 12, 0, 3});
        OutputRun::Hooks hooks;
        hooks.stepped = [&] {
            if (sim->frame() == 4) throw std::runtime_error("stop here");
        };
        EXPECT_THROW(run.run(hooks), std::runtime_error);
    }
    for (int f = 1; f <= 4; ++f) EXPECT_TRUE(fs::exists(out / "film" / ("film_000" + std::to_string(f) + ".ply"))) << f;
    EXPECT_FALSE(fs::exists(out / "film" / "film_0005.ply"));
    EXPECT_FALSE(fs::exists(out / "stats.jsonl.part"));
}

// The previews go through a second queue (the renderer's thread, after the
// writer's): the same bytes, checkpoints behind them, their errors out.
namespace {
const std::vector<std::string> with_preview = {"output.preview={size: [64, 48]}"};
}

TEST(OutputPipeline, PreviewsBesideTheWriterAreTheSameBytes) {
    if (!FOUNTAIN_OUTPUT_HAS_PREVIEW) GTEST_SKIP() << "no preview in this build";
    TempDir dir;
    EXPECT_TRUE(expect_same_files_queued(dir.path(), 2, 5, with_preview).count("preview/frame_0012.png"));
}

TEST(OutputPipeline, ACheckpointClaimsOnlyFramesWhosePreviewsAreWritten) {
    if (!FOUNTAIN_OUTPUT_HAS_PREVIEW) GTEST_SKIP() << "no preview in this build";
    TempDir dir;
    EXPECT_GE(newest_checkpoint_behind_its_files(dir.path() / "out", with_preview), 2);
}

TEST(OutputPipeline, APreviewErrorReachesTheCaller) {
    if (!FOUNTAIN_OUTPUT_HAS_PREVIEW) GTEST_SKIP() << "no preview in this build";
    TempDir dir;
    const fs::path out = dir.path() / "out";
    fs::create_directories(out / "preview" / "frame_0005.png");  // frame 5's preview cannot be written
    auto sim = film_scene(12, with_preview);
    const std::string error = failed_run(*sim, out);
    EXPECT_NE(error.find("frame_0005.png"), std::string::npos) << error;
    EXPECT_LE(sim->frame(), 5 + 1 + 2 + 1 + 2 + 1);  // within the reach of both queues
    EXPECT_FALSE(fs::exists(out / "stats.jsonl"));
    EXPECT_TRUE(fs::exists(out / "preview" / "frame_0004.png"));
    EXPECT_FALSE(fs::exists(out / "preview" / "frame_0006.png"));  // no preview after the failed one
}

TEST(OutputPipeline, HooksAfterAFrameSeeItsPreview) {
    if (!FOUNTAIN_OUTPUT_HAS_PREVIEW) GTEST_SKIP() << "no preview in this build";
    TempDir dir;
    const fs::path out = dir.path() / "out";
    auto sim = film_scene(4, with_preview);
    OutputRun run(*sim, {out, 4, 0, 2});
    int after = 0;
    OutputRun::Hooks hooks;
    hooks.after_frame = [&] {
        ++after;
        EXPECT_TRUE(fs::exists(out / "preview" / ("frame_000" + std::to_string(after) + ".png")));
    };
    run.run(hooks);
    run.finish();
    EXPECT_EQ(after, 4);
    EXPECT_GT(run.timings().cpu_preview_thread, 0.0);  // the previews' own thread
}
