// Hostile input: scenes and overrides built to crash, hang or quietly
// corrupt a run, and the CLI's exit codes and signals. Every case must end
// in a clear error naming the file and the place, fast, with nothing loaded
// or written. State files and stats.jsonl: test_hostile_state.cpp.
#include "hostile_support.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

using namespace fountain;
using namespace fountain::test::hostile;
namespace fs = std::filesystem;

namespace {

// Loading `text` must fail with a SceneError whose message holds `what`,
// at `line` (0: any), without hanging (a guard, not a speed test: the
// refusals take milliseconds, an expanded bomb would never end).
void expect_scene_error(const std::string& text, const std::string& what, int line = 0,
                        const Options& options = test::test_options()) {
    auto t0 = std::chrono::steady_clock::now();
    try {
        Simulation::from_yaml(text, "hostile.yaml", FOUNTAIN_TEST_SCENE_DIR, options);
        ADD_FAILURE() << "loaded: " << text.substr(0, 300);
    } catch (const SceneError& e) {
        EXPECT_NE(e.message.find(what), std::string::npos) << e.what() << "\n--- for:\n" << text.substr(0, 300);
        if (line) EXPECT_EQ(e.line, line) << e.what();
        EXPECT_EQ(e.file, "hostile.yaml");
    }
    EXPECT_LT(seconds_since(t0), 10.0) << text.substr(0, 200);
}

// --- YAML aliases, merge keys, documents ------------------------------------

TEST(HostileYaml, AliasCyclesAreRefusedAtTheAlias) {
    const std::vector<std::pair<std::string, int>> cycles = {
        {"x: &a [*a]\n", 3},
        {"x: &a {b: *a}\n", 3},
        {"x: &a [1, [2, [3, *a]]]\n", 3},
        {"x: &a\n  b:\n    c: [*a]\n", 5},
        {"x: &a {b: &b [*a, *b]}\n", 3},
    };
    for (const auto& [body, line] : cycles) {
        // Under a valid key, where a walk over the nodes would recurse forever.
        std::string indented = "  " + body;
        for (size_t i = 0; i + 1 < indented.size(); ++i)
            if (indented[i] == '\n') indented.insert(i + 1, "  ");
        expect_scene_error(std::string(kHead) + "geometry:\n" + indented + kModules, "cycle", line + 1);
        // Under an unknown top-level key: the key is refused first.
        expect_scene_error(std::string(kHead) + body + kModules, "unknown top-level key 'x'", 3);
    }
    // A module's own mapping that names itself.
    expect_scene_error(std::string(kHead) + "modules: &m\n  air: {type: test_ballistic, again: *m}\n", "cycle", 4);
}

TEST(HostileYaml, MergeKeysAreRefusedWithAClearMessage) {
    for (const std::string& body : {std::string("  air2: {<<: *air}\n"), std::string("  air2:\n    <<: [*air]\n"),
                                    std::string("  air2: &s {<<: *s}\n")}) {
        std::string text = std::string(kHead) + "modules:\n  air: &air {type: test_ballistic}\n" + body;
        expect_scene_error(text, "merge keys ('<<') are not supported");
    }
    // A quoted '<<' is an ordinary key (and unknown here).
    expect_scene_error(std::string(kHead) + "modules:\n  air: {type: test_ballistic, \"<<\": 1}\n", "unknown key '<<'");
}

std::string alias_bomb(int levels, int width, const std::string& top) {
    std::string s = std::string(kHead) + top + ":\n  l0: &l0 [lol]\n";
    for (int i = 1; i <= levels; ++i) {
        s += "  l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
        for (int k = 0; k < width; ++k) s += (k ? ", *l" : "*l") + std::to_string(i - 1);
        s += "]\n";
    }
    return s + kModules;
}

TEST(HostileYaml, AliasBombsAreRefusedInLinearTime) {
    for (int levels = 4; levels <= 14; levels += 2)
        for (int width : {3, 9}) {
            if (std::pow(width, levels) < 2e6) continue;  // small enough to expand
            expect_scene_error(alias_bomb(levels, width, "geometry"), "more than 1000000 nodes");
            // Under an unknown top-level key: refused for the key, before any expansion.
            expect_scene_error(alias_bomb(levels, width, "lolz"), "unknown top-level key 'lolz'", 3);
        }
}

TEST(HostileYaml, DeepNestingIsRefused) {
    // Literal nesting.
    std::string deep = std::string(kHead) + "geometry: " + std::string(300, '[') + std::string(300, ']') + "\n" + kModules;
    expect_scene_error(deep, "deeper than 256 levels");
    // Aliases that each add a level: a small text, a deep expansion.
    std::string s = std::string(kHead) + "geometry:\n  d0: &d0 " + std::string(100, '[') + std::string(100, ']') + "\n";
    for (int i = 1; i <= 5; ++i)
        s += "  d" + std::to_string(i) + ": &d" + std::to_string(i) + " " + std::string(60, '[') + "*d" +
             std::to_string(i - 1) + std::string(60, ']') + "\n";
    expect_scene_error(s + kModules, "nests the scene deeper than 256 levels");
}

TEST(HostileYaml, ASecondDocumentIsAnError) {
    expect_scene_error(scene_with("---\nfountain: 1\n"), "second YAML document", 9);
    expect_scene_error(std::string("---\n") + scene_with("...\n---\n"), "second YAML document");
    expect_scene_error(scene_with("--- {}\n"), "second YAML document", 9);
}

TEST(HostileYaml, SetValuesAreGuardedToo) {
    Options o = test::test_options();
    o.overrides = {"simulation.gravity=&a [*a, 1, 2]"};
    expect_scene_error(scene_with(""), "cycle", 0, o);
    o.overrides = {"modules.air.exit_height=[1, {<<: 1}]"};
    expect_scene_error(scene_with(""), "merge keys", 0, o);
    // An index too large for any integer type: a message, not "stol".
    for (const std::string& idx : {"99999999999999999999999", "4294967296", "-1", "1e3", "3"}) {
        o.overrides = {"simulation.gravity[" + idx + "]=1"};
        expect_scene_error(scene_with(""), "does not name an element of an existing list", 0, o);
    }
}

TEST(HostileYaml, PlainAliasesStillWork) {
    std::string text = std::string(kHead) + "modules:\n  air: {type: test_ballistic, exit_height: &h -0.5}\n"
                                            "  pool: {type: test_pool, level: *h}\noutput: {preview: false}\n";
    auto sim = Simulation::from_yaml(text, "ok.yaml", FOUNTAIN_TEST_SCENE_DIR, test::test_options());
    EXPECT_EQ(sim->modules().size(), 2u);
}

// --- values checked when the scene loads -------------------------------------

TEST(HostileValues, NonFiniteAndOverflowingValuesAreRefusedAtTheKey) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"simulation.bounds.min=[-.inf, -10, -10]", "bounds.min[0]: -.inf is not finite"},
        {"simulation.bounds.max=[10, 10, .inf]", "bounds.max[2]: .inf is not finite"},
        {"simulation.bounds.max=[10, 10, 1e400]", "bounds.max[2]: 1e400 is not finite"},
        {"simulation.gravity=[0, 0, 1e308]", "gravity[2]: 1e308 is too large"},
        {"emitters.jet.velocity=[1e308, 0, 0]", "velocity[0]: 1e308 is too large"},
        {"emitters.jet.position=[0, -1e31, 0]", "position[1]: -1e31 is too large"},
        {"modules.pool.level=1e308", "level: 1e308 is too large"},
        {"modules.pool.level=-.inf", "level: -.inf is not finite"},
        {"modules.air.exit_height=.nan", "NaN is not a valid value"},
        {"simulation.seed=9007199254740993", "simulation.seed: 9007199254740993 is out of range"},
        {"simulation.seed=18446744073709551617", "out of range"},
        {"simulation.seed=-1", "out of range"},
        {"output.spray_vdb={voxel: 1.2e-5}", "out of range [2e-05, 10]"},
        {"output.spray_vdb={compression: lz4}", "spray_vdb.compression must be 'mask', 'blosc' or 'zip' (got 'lz4')"},
        {"simulation.bounds={min: [-1e8, -1, -1], max: [1, 1, 1]}", ""},  // fine without spray_vdb
    };
    for (const auto& [set, what] : cases) {
        Options o = test::test_options();
        o.overrides = {set};
        if (what.empty())
            EXPECT_NO_THROW(Simulation::from_yaml(scene_with(""), "h.yaml", FOUNTAIN_TEST_SCENE_DIR, o)) << set;
        else
            expect_scene_error(scene_with(""), what, 0, o);
    }
    // Bounds whose voxel coordinates OpenVDB cannot hold.
    Options o2 = test::test_options();
    o2.overrides = {"simulation.bounds={min: [-1e8, -1, -1], max: [1, 1, 1]}", "output.spray_vdb={voxel: 0.01}"};
    expect_scene_error(scene_with(""), "OpenVDB's coordinates hold 2^30", 0, o2);
    // The same written in the file: the error is at the value's line.
    expect_scene_error(std::string(kHead) + "modules:\n  air: {type: test_ballistic}\n  pool: {type: test_pool,\n"
                                            "    level: 1e300}\n",
                       "level: 1e300 is too large", 6);
    // A denormal is a number (here: a tiny level), not "expected a number".
    std::string tiny = scene_with("");
    tiny.replace(tiny.find("level: -2"), 9, "level: 1e-320");
    EXPECT_NO_THROW(Simulation::from_yaml(tiny, "tiny.yaml", FOUNTAIN_TEST_SCENE_DIR, test::test_options()));
    // The largest seed of the documented range is accepted exactly.
    Options o = test::test_options();
    o.overrides = {"simulation.seed=9007199254740992"};
    EXPECT_NO_THROW(Simulation::from_yaml(scene_with(""), "s.yaml", FOUNTAIN_TEST_SCENE_DIR, o));
}

TEST(HostileValues, NamesThatCannotBecomeFileNamesAreRefused) {
    const std::vector<std::pair<std::string, std::string>> names = {
        {"\"a/b\"", "holds a path separator"},
        {"\"a\\\\b\"", "holds a path separator"},
        {"\"a\\x01b\"", "holds a control character"},
        {"\"a\\tb\"", "holds a control character"},
        {"\"a\\0b\"", "holds a control character"},
        {"\"a\\x7fb\"", "holds a control character"},
        {std::string(101, 'n'), "is longer than 100 characters"},
        {"\"..\"", ""},
    };
    for (const auto& [name, what] : names) {
        std::string modules = std::string(kHead) + "modules:\n  " + name + ": {type: test_ballistic}\n";
        expect_scene_error(modules, what.empty() ? "module name" : what, 4);
        std::string geometry = std::string(kHead) + "geometry:\n  " + name + ": {mesh: ../data/tri.obj}\n" + kModules;
        expect_scene_error(geometry, what.empty() ? "is a folder name" : what, 4);
    }
}

TEST(HostileValues, ATransitionListedTwiceIsRefused) {
    std::string t = "transitions:\n  - {from: air, to: pool, on: impact}\n  - {from: air, to: pool, on: out}\n"
                    "  - {from: air, to: pool, on: impact}\n";
    expect_scene_error(scene_with(t), "listed twice (first as transitions[0], line 10)", 12);
}

TEST(HostileValues, MeshPathsThatAreNoFilesAreNamed) {
    const fs::path dir = fs::temp_directory_path() / ("fountain_hostile_mesh_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "folder.obj");
    ASSERT_EQ(mkfifo((dir / "pipe.obj").c_str(), 0600), 0);
    {
        std::ofstream ply(dir / "huge.ply");
        ply << "ply\nformat ascii 1.0\nelement vertex 2147483648\nproperty float x\nproperty float y\n"
               "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n";
    }
    for (const auto& [file, what] : std::vector<std::pair<std::string, std::string>>{
             {"folder.obj", "is a folder, not a mesh file"},
             {"pipe.obj", "is a FIFO, not a mesh file"},
             {"huge.ply", "declares 2147483648 vertex elements"}}) {
        std::string text = std::string(kHead) + "geometry:\n  g: {mesh: " + (dir / file).string() + "}\n" + kModules;
        expect_scene_error(text, what, 4);
    }
    fs::remove_all(dir);
}

// --- the CLI: exit codes, nothing written, signals -------------------------

struct CliResult {
    int code = -1;
    std::string output;
};

CliResult run(const std::string& args) {
    CliResult r;
    FILE* p = popen((std::string(FOUNTAIN_ENGINE) + " " + args + " 2>&1").c_str(), "r");
    std::array<char, 4096> buf{};
    while (fgets(buf.data(), buf.size(), p)) r.output += buf.data();
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return r;
}

std::string plugins() {
    return "--plugins " + test::plugin("test_ballistic") + "," + test::plugin("test_pool");
}

TEST(HostileCli, SceneErrorsExitTwoAndWriteNothing) {
    const fs::path dir = temp("cli");
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::vector<std::pair<std::string, std::string>> scenes = {
        {"cycle.yaml", std::string(kHead) + "geometry: &a [*a]\n" + kModules},
        {"bomb.yaml", alias_bomb(12, 9, "geometry")},
        {"twodocs.yaml", scene_with("---\n{}\n")},
        {"inf.yaml", scene_with("").replace(scene_with("").find("level: -2"), 9, "level: -.inf")},
    };
    for (const auto& [name, text] : scenes) {
        std::ofstream(dir / name) << text;
        const fs::path out = dir / ("out_" + name);
        auto t0 = std::chrono::steady_clock::now();
        for (const std::string& mode : {std::string("--check "), std::string("--out ") + out.string() + " "}) {
            CliResult r = run(plugins() + " --quiet " + mode + (dir / name).string());
            EXPECT_EQ(r.code, 2) << name << ": " << r.output;
            EXPECT_NE(r.output.find((dir / name).string() + ":"), std::string::npos) << r.output;
        }
        // A hang guard, not a speed test: the alias bomb expanded would take
        // days, a refusal well under a second; the bound leaves room for a
        // loaded machine (two engine starts took 18 s under load 10).
        EXPECT_LT(seconds_since(t0), 60.0) << name;
        EXPECT_FALSE(fs::exists(out)) << name;
    }
    // --seed beyond the documented range: refused, never clamped.
    for (const std::string& seed : {"99999999999999999999", "9223372036854775808", "9007199254740993", "-1", "1.5"}) {
        CliResult r = run(plugins() + " --check --seed " + seed + " " + test::scene("good.yaml"));
        EXPECT_EQ(r.code, 2) << seed << ": " << r.output;
        EXPECT_NE(r.output.find("--seed " + seed + ": expected a whole number in [0, 2^53"), std::string::npos) << r.output;
    }
    // --set with an index no integer holds; a folder given to --resume.
    CliResult r = run(plugins() + " --check --set 'simulation.gravity[99999999999999999999]=1' " + test::scene("good.yaml"));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("does not name an element of an existing list"), std::string::npos) << r.output;
    r = run(plugins() + " --check --resume " + dir.string() + " " + test::scene("restart.yaml"));
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find(dir.string() + ": not a usable saved state: it is a folder"), std::string::npos) << r.output;
    fs::remove_all(dir);
}

std::vector<std::string> lines_of(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::string> out;
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

// SIGTERM/SIGINT mid-run: the current frame finishes, stats.jsonl is whole
// and final, the state (if asked for) is saved, exit 128 + signal.
void stop_mid_run(int sig) {
    const fs::path out = temp("sig" + std::to_string(sig));
    fs::remove_all(out);
    const std::string state = out.string() + ".state";
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        const std::string p = test::plugin("test_ballistic") + "," + test::plugin("test_pool");
        const std::string scene = test::scene("restart.yaml");
        freopen("/dev/null", "w", stderr);
        execl(FOUNTAIN_ENGINE, FOUNTAIN_ENGINE, "--plugins", p.c_str(), "--quiet", "--frames", "100000000", "--out",
              out.c_str(), "--save-state", state.c_str(), scene.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    // Wait until a few frames are in the temporary stats file.
    auto t0 = std::chrono::steady_clock::now();
    while (lines_of(out / "stats.jsonl.part").size() < 3 && seconds_since(t0) < 20) usleep(10000);
    ASSERT_GE(lines_of(out / "stats.jsonl.part").size(), 3u);
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
    const std::vector<std::string> lines = lines_of(out / "stats.jsonl");
    ASSERT_GE(lines.size(), 3u);
    for (size_t i = 0; i < lines.size(); ++i)  // every record whole, the frames in order
        EXPECT_EQ(lines[i].rfind("{\"frame\":" + std::to_string(i + 1) + ",", 0), 0u) << lines[i];
    EXPECT_EQ(lines.back().back(), '}');
    for (const auto& e : fs::recursive_directory_iterator(out))
        EXPECT_NE(e.path().extension(), ".part") << e.path();
    EXPECT_FALSE(fs::exists(state + ".part"));
    // The state resumes at the frame the stats end with.
    auto sim = restart_scene();
    sim->load_state(state);
    EXPECT_EQ(sim->frame(), static_cast<int>(lines.size()));
    fs::remove_all(out);
    fs::remove(state);
}

TEST(HostileCli, SigtermFinishesTheFrameAndWritesWholeFiles) { stop_mid_run(SIGTERM); }
TEST(HostileCli, SigintFinishesTheFrameAndWritesWholeFiles) { stop_mid_run(SIGINT); }

}  // namespace
