// Every malformed scene in scenes/bad/ names its expected error in a first
// line "# expect: LINE:COL: message"; loading it must fail with exactly
// that location and a message containing that text. Never a crash.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

namespace fs = std::filesystem;
using namespace fountain;

namespace {

struct Expectation {
    int line = 0, column = 0;
    std::string message;
};

Expectation read_expectation(const fs::path& p) {
    std::ifstream in(p);
    std::string first;
    std::getline(in, first);
    std::smatch m;
    static const std::regex re(R"(# expect: (\d+):(\d+): (.*))");
    if (!std::regex_match(first, m, re)) throw std::runtime_error(p.string() + " has no '# expect:' line");
    return {std::stoi(m[1]), std::stoi(m[2]), m[3]};
}

std::vector<fs::path> bad_scenes() {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(test::scene("bad"))) out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}

class BadScene : public ::testing::TestWithParam<fs::path> {};

TEST_P(BadScene, FailsWithLocatedMessage) {
    const fs::path& path = GetParam();
    Expectation want = read_expectation(path);
    try {
        auto sim = Simulation::load(path.string(), test::test_options());
        FAIL() << path << " loaded without error";
    } catch (const SceneError& e) {
        EXPECT_EQ(e.file, path.string());
        EXPECT_EQ(e.line, want.line) << e.what();
        EXPECT_EQ(e.column, want.column) << e.what();
        EXPECT_NE(e.message.find(want.message), std::string::npos) << "got: " << e.what();
        // The printed form is what the CLI shows.
        std::string prefix = path.string() + ":" + std::to_string(want.line) + ":" + std::to_string(want.column) +
                             ": error: ";
        EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
    }
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadScene, ::testing::ValuesIn(bad_scenes()),
                         [](const ::testing::TestParamInfo<fs::path>& info) {
                             std::string n = info.param.stem().string();
                             for (char& c : n)
                                 if (!isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });

TEST(SceneValidation, CorpusIsLargeEnough) { EXPECT_GE(bad_scenes().size(), 25u); }

TEST(SceneValidation, GoodSceneLoadsWithDefaultsMerged) {
    auto sim = Simulation::load(test::scene("good.yaml"), test::test_options());
    EXPECT_DOUBLE_EQ(sim->dt(), 0.01);
    EXPECT_EQ(sim->steps_per_frame(), 4);
    EXPECT_EQ(sim->frame_count(), 25);
    EXPECT_EQ(sim->seed(), 7u);
    ASSERT_EQ(sim->modules().size(), 2u);
    EXPECT_EQ(sim->modules()[0]->type(), "test_ballistic");
    EXPECT_FALSE(sim->output().preview.enabled);
    ASSERT_EQ(sim->geometry().size(), 1u);
    EXPECT_EQ(sim->geometry()[0]->triangle_count(), 2u);
    EXPECT_DOUBLE_EQ(sim->geometry()[0]->bounds_min.z(), -1.0);
}

TEST(SceneValidation, OverridesApplyBeforeValidation) {
    Options o = test::test_options();
    o.overrides = {"simulation.dt=0.02", "emitters.jet.rate=0.5"};
    auto sim = Simulation::load(test::scene("good.yaml"), o);
    EXPECT_DOUBLE_EQ(sim->dt(), 0.02);
    o.overrides = {"modules.air.exit_height=abc"};
    EXPECT_THROW(Simulation::load(test::scene("good.yaml"), o), SceneError);
    o.overrides = {"no_equals_sign"};
    EXPECT_THROW(Simulation::load(test::scene("good.yaml"), o), SceneError);
}

TEST(SceneValidation, SeedOptionOverridesScene) {
    Options o = test::test_options();
    o.seed = 99;
    EXPECT_EQ(Simulation::load(test::scene("good.yaml"), o)->seed(), 99u);
}

TEST(SceneValidation, MissingSceneFile) {
    EXPECT_THROW(Simulation::load(test::scene("nope.yaml"), test::test_options()), SceneError);
}

}  // namespace

namespace {

TEST(SceneValidation, OverrideCanIndexAList) {
    Options o = test::test_options();
    o.overrides = {"simulation.gravity=[0, 0, -9.81]", "simulation.gravity[2]=-1.62"};
    auto sim = Simulation::load(test::scene("good.yaml"), o);
    double pos[3] = {0, 0, 0}, vel[3] = {0, 0, 0}, mass[1] = {0.001};
    sim->emit("air", 1, pos, vel, mass);  // at rest: one step gives g dt
    sim->step();
    EXPECT_NEAR(sim->module("air")->particles()->velocity()[2], -1.62 * 0.01, 1e-12);
    o.overrides = {"simulation.gravity[7]=1"};
    EXPECT_THROW(Simulation::load(test::scene("good.yaml"), o), SceneError);
}

TEST(SceneValidation, OverriddenValueErrorSaysSo) {
    Options o = test::test_options();
    o.overrides = {"modules.air.extra.gain=99"};
    try {
        Simulation::load(test::scene("good.yaml"), o);
        FAIL();
    } catch (const SceneError& e) {
        EXPECT_EQ(e.line, 0);
        EXPECT_NE(e.message.find("modules.air.extra.gain"), std::string::npos) << e.what();
        EXPECT_NE(e.message.find("--set"), std::string::npos) << e.what();
    }
}

TEST(SceneValidation, OutputDirIsRelativeToTheSceneFile) {
    auto sim = Simulation::load(test::scene("good.yaml"), test::test_options());
    EXPECT_EQ(sim->output().dir, (std::filesystem::path(FOUNTAIN_TEST_SCENE_DIR) / "out").lexically_normal().string());
}

}  // namespace

namespace {

// Whether the scene itself names `preview` (a build without the renderer
// drops only the default one).
TEST(SceneValidation, PreviewRequestedOnlyWhenNamed) {
    auto named = Simulation::load(test::scene("good.yaml"), test::test_options());  // output: {preview: false}
    EXPECT_TRUE(named->output().preview.requested);
    EXPECT_FALSE(named->output().preview.enabled);
    Options o = test::test_options();
    auto plain = Simulation::from_yaml("fountain: 1\nmodules:\n  air: {type: test_ballistic}\n", "plain.yaml",
                                       FOUNTAIN_TEST_SCENE_DIR, o);
    EXPECT_FALSE(plain->output().preview.requested);
    EXPECT_TRUE(plain->output().preview.enabled);  // the default: previews on
}

}  // namespace
