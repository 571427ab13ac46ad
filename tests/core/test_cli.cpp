// fountain-engine end to end: exit codes, messages, stats.jsonl.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace {

struct Result {
    int code = -1;
    std::string output;
};

Result run(const std::string& args) {
    std::string cmd = std::string(FOUNTAIN_ENGINE) + " " + args + " 2>&1";
    Result r;
    FILE* p = popen(cmd.c_str(), "r");
    std::array<char, 4096> buf{};
    while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
    int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return r;
}

std::string plugins() {
    return "--plugins " + fountain::test::plugin("test_ballistic") + "," + fountain::test::plugin("test_pool");
}

fs::path temp_dir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("fountain_cli_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(d);
    return d;
}

std::vector<nlohmann::json> read_stats(const fs::path& dir) {
    std::ifstream in(dir / "stats.jsonl");
    std::vector<nlohmann::json> out;
    std::string line;
    while (std::getline(in, line)) out.push_back(nlohmann::json::parse(line));
    return out;
}

TEST(Cli, Version) {
    Result r = run("--version");
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.output.find("plugin ABI " + std::to_string(FTN_ABI_MAJOR) + "." + std::to_string(FTN_ABI_MINOR) + "." + std::to_string(FTN_ABI_PATCH)), std::string::npos);
}

TEST(Cli, RunsSceneAndWritesOneRecordPerFrame) {
    fs::path out = temp_dir("run");
    Result r = run(plugins() + " --quiet --out " + out.string() + " " + fountain::test::scene("good.yaml"));
    ASSERT_EQ(r.code, 0) << r.output;
    auto stats = read_stats(out);
    ASSERT_EQ(stats.size(), 25u);
    EXPECT_EQ(stats.back()["frame"], 25);
    EXPECT_NEAR(stats.back()["time"].get<double>(), 1.0, 1e-12);
    EXPECT_GT(stats.back()["modules"]["air"]["particles"].get<int>(), 0);
    EXPECT_EQ(stats.back()["modules"]["pool"]["type"], "test_pool");
    EXPECT_NEAR(stats.back()["ledger"]["emitted"].get<double>(), 0.2, 0.001 + 1e-12);
    for (const auto& s : stats) EXPECT_LT(std::abs(s["ledger"]["imbalance"].get<double>()), 1e-9);
    EXPECT_FALSE(fs::exists(out / "stats.jsonl.part"));
    fs::remove_all(out);
}

TEST(Cli, FramesSeedAndSetOverrides) {
    fs::path out = temp_dir("frames");
    Result r = run(plugins() + " --quiet --frames 3 --seed 5 --set emitters.jet.rate=0.4 --out " + out.string() + " " +
                   fountain::test::scene("good.yaml"));
    ASSERT_EQ(r.code, 0) << r.output;
    auto stats = read_stats(out);
    ASSERT_EQ(stats.size(), 3u);
    EXPECT_NEAR(stats.back()["ledger"]["emitted"].get<double>(), 0.4 * 0.12, 0.001 + 1e-12);
    fs::remove_all(out);
}

TEST(Cli, SameResultForAnyThreadCount) {
    fs::path a = temp_dir("t1"), b = temp_dir("t2");
    ASSERT_EQ(run(plugins() + " --quiet --threads 1 --out " + a.string() + " " + fountain::test::scene("good.yaml")).code, 0);
    ASSERT_EQ(run(plugins() + " --quiet --threads 2 --out " + b.string() + " " + fountain::test::scene("good.yaml")).code, 0);
    std::ifstream fa(a / "stats.jsonl"), fb(b / "stats.jsonl");
    std::string sa((std::istreambuf_iterator<char>(fa)), {}), sb((std::istreambuf_iterator<char>(fb)), {});
    EXPECT_FALSE(sa.empty());
    EXPECT_EQ(sa, sb);
    fs::remove_all(a);
    fs::remove_all(b);
}

TEST(Cli, CheckReportsLocatedErrorWithExitCode2) {
    std::string bad = fountain::test::scene("bad/10_unknown_module_key.yaml");
    Result r = run(plugins() + " --check " + bad);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(r.output.rfind(bad + ":6:5: error: ", 0), 0u) << r.output;
    Result ok = run(plugins() + " --check " + fountain::test::scene("good.yaml"));
    EXPECT_EQ(ok.code, 0) << ok.output;
}

TEST(Cli, PluginErrorsExitNonZero) {
    Result r = run("--plugins " + fountain::test::plugin("test_bad_abi") + " --check " + fountain::test::scene("good.yaml"));
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.output.find("ABI 2.0.0"), std::string::npos) << r.output;
    Result missing = run("--plugins /nonexistent.so --list-plugins");
    EXPECT_NE(missing.code, 0);
}

TEST(Cli, ListPluginsJson) {
    Result r = run(plugins() + " --list-plugins --json");
    ASSERT_EQ(r.code, 0) << r.output;
    auto j = nlohmann::json::parse(r.output.substr(r.output.find('[')));
    bool found = false;
    for (const auto& t : j) found |= t["type"] == "test_pool";
    EXPECT_TRUE(found);
}

TEST(Cli, UnwritableOutputFolderFails) {
    Result r = run(plugins() + " --quiet --out /proc/fountain_cannot_write " + fountain::test::scene("good.yaml"));
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.output.find("error"), std::string::npos);
}

TEST(Cli, MissingSceneAndUsage) {
    EXPECT_EQ(run(plugins() + " /nonexistent/scene.yaml").code, 2);
    Result folder = run(plugins() + " " + fs::temp_directory_path().string());
    EXPECT_EQ(folder.code, 2);
    EXPECT_NE(folder.output.find("is a folder, not a scene file"), std::string::npos) << folder.output;
    EXPECT_NE(run("--no-such-flag").code, 0);
}

// A plugin folder that holds no plugin file is warned about (a typo'd or
// empty folder would otherwise pass unnoticed); the scene still loads.
TEST(Cli, AnEmptyPluginFolderIsWarnedAbout) {
    fs::path empty = temp_dir("no_plugins");
    fs::create_directories(empty);
    Result r = run(plugins() + "," + empty.string() + " --check " + fountain::test::scene("good.yaml"));
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("plugin folder " + empty.string() + " holds no plugin file (*.so): nothing loaded"),
              std::string::npos)
        << r.output;
    fs::remove_all(empty);
}

// --save-state's file is checked before the run: a folder that does not
// exist fails at once, and no frame is stepped or written.
TEST(Cli, SaveStateIntoAMissingFolderFailsBeforeTheRun) {
    fs::path out = temp_dir("save_missing");
    Result r = run(plugins() + " --quiet --save-state /nonexistent/fountain.state --out " + out.string() + " " +
                   fountain::test::scene("restart.yaml"));
    EXPECT_EQ(r.code, 4) << r.output;
    EXPECT_NE(r.output.find("--save-state /nonexistent/fountain.state: its folder /nonexistent does not exist"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(out / "stats.jsonl"));
    r = run(plugins() + " --quiet --save-state " + fs::temp_directory_path().string() + " --out " + out.string() +
            " " + fountain::test::scene("restart.yaml"));
    EXPECT_EQ(r.code, 4) << r.output;
    EXPECT_NE(r.output.find("is a folder"), std::string::npos) << r.output;
    fs::remove_all(out);
}

}  // namespace

// --save-state at the end, --resume later with a longer duration into the
// same folder: stats.jsonl then holds every frame once, as a straight run's.
TEST(Cli, SaveStateAndResumeContinueTheRun) {
    const std::string scene = fountain::test::scene("restart.yaml");
    fs::path straight = temp_dir("straight"), parts = temp_dir("parts");
    fs::path state = fs::temp_directory_path() / ("fountain_cli_state_" + std::to_string(getpid()));
    ASSERT_EQ(run(plugins() + " --quiet --out " + straight.string() + " " + scene).code, 0);
    ASSERT_EQ(run(plugins() + " --quiet --set simulation.duration=1 --save-state " + state.string() + " --out " +
                  parts.string() + " " + scene)
                  .code,
              0);
    Result r = run(plugins() + " --resume " + state.string() + " --out " + parts.string() + " " + scene);
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("done: 10 frames"), std::string::npos) << r.output;
    std::vector<nlohmann::json> a = read_stats(straight), b = read_stats(parts);
    ASSERT_EQ(a.size(), 20u);
    EXPECT_EQ(a, b);

    r = run(plugins() + " --resume " + state.string() + " --out " + parts.string() + " " +
            fountain::test::scene("good.yaml"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.output.find("saved from another scene"), std::string::npos) << r.output;
    r = run(plugins() + " --save-state " + state.string() + " --out " + parts.string() + " " +
            fountain::test::scene("good.yaml"));
    EXPECT_EQ(r.code, 3) << r.output;  // a plugin error: test_pool cannot save its state
    EXPECT_NE(r.output.find("cannot save its state"), std::string::npos) << r.output;
    fs::remove_all(straight);
    fs::remove_all(parts);
    fs::remove(state);
}
