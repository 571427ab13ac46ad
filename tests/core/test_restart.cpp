// Restarts at the host level: save_state / load_state carry the clock, the
// particles with their ids and channels, the emitters' owed mass, the
// ledger and the transition counts; continuing gives the same bits. A
// module whose plugin cannot save its state, a state of another scene and
// a damaged file are refused with messages that say so.
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

using namespace fountain;
namespace fs = std::filesystem;

namespace {

std::string temp(const std::string& name) {
    return (fs::temp_directory_path() / ("fountain_restart_" + name + "_" + std::to_string(getpid()))).string();
}

std::string state_of(Simulation& sim) {
    std::string s = sim.stats().dump();
    for (Module* m : sim.modules())
        if (const ParticleStore* p = m->particles())
            for (size_t c = 0; c < p->channel_count(); ++c)
                s.append(static_cast<const char*>(p->data(c)), p->size() * p->channel(c).stride());
    return s;
}

TEST(Restart, ContinuesWithTheSameBits) {
    auto straight = Simulation::load(test::scene("restart.yaml"), test::test_options());
    for (int f = 0; f < 14; ++f) straight->step_frame();

    const std::string path = temp("cont");
    auto first = Simulation::load(test::scene("restart.yaml"), test::test_options());
    for (int f = 0; f < 7; ++f) first->step_frame();
    ASSERT_GT(first->module("lower")->particles()->size(), 0u);
    first->save_state(path);
    auto resumed = Simulation::load(test::scene("restart.yaml"), test::test_options());
    resumed->load_state(path);
    EXPECT_EQ(resumed->frame(), 7);
    EXPECT_EQ(state_of(*resumed), state_of(*first));
    for (int f = 0; f < 7; ++f) resumed->step_frame();
    EXPECT_EQ(state_of(*resumed), state_of(*straight));
    EXPECT_EQ(resumed->ledger().emitted, straight->ledger().emitted);
    fs::remove(path);
}

TEST(Restart, RefusesAModuleThatCannotSaveItsState) {
    auto sim = Simulation::load(test::scene("good.yaml"), test::test_options());  // test_pool has no save_state
    try {
        sim->save_state(temp("pool"));
        FAIL() << "saved a module without save_state";
    } catch (const PluginError& e) {
        EXPECT_NE(std::string(e.what()).find("module 'pool' (test_pool) cannot save its state"), std::string::npos)
            << e.what();
    }
    EXPECT_FALSE(fs::exists(temp("pool")));
}

TEST(Restart, RefusesDamagedFilesAndChangesNothing) {
    const std::string path = temp("damaged");
    auto sim = Simulation::load(test::scene("restart.yaml"), test::test_options());
    for (int f = 0; f < 3; ++f) sim->step_frame();
    sim->save_state(path);
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    auto expect_refused = [&](const std::string& content, const std::string& what) {
        {
            std::ofstream out(path, std::ios::binary | std::ios::trunc);
            out << content;
        }
        auto fresh = Simulation::load(test::scene("restart.yaml"), test::test_options());
        try {
            fresh->load_state(path);
            ADD_FAILURE() << "loaded a damaged state: " << what;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(path + ": "), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
        EXPECT_EQ(fresh->frame(), 0);
        EXPECT_EQ(fresh->module("upper")->particles()->size(), 0u);
    };
    expect_refused(bytes.substr(0, bytes.size() - 5), "truncated");
    expect_refused(bytes + "x", "extended");
    expect_refused("not a state", "does not start like one");
    std::string other = bytes;
    other[20] ^= 1;  // inside the fingerprint: the header's checksum no longer matches
    expect_refused(other, "the header is damaged");
    // A whole, sound state of another scene (another seed).
    Options seeded = test::test_options();
    seeded.seed = 12;
    Simulation::load(test::scene("restart.yaml"), seeded)->save_state(path);
    std::string foreign;
    {
        std::ifstream in(path, std::ios::binary);
        foreign.assign(std::istreambuf_iterator<char>(in), {});
    }
    expect_refused(foreign, "saved from another scene");
    fs::remove(path);
}

}  // namespace
