// The same scene and seed give the same result whatever the thread count:
// byte-identical stats and identical particle state with 1 and 2 threads.
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

using namespace fountain;

namespace {

struct State {
    std::string stats;
    std::vector<double> positions;
    std::vector<uint64_t> ids;
};

State run(int threads, const std::string& scene, int frames) {
    Options o;
    o.threads = threads;
    o.overrides = {"output.preview=false", "output.spray_vdb=false", "emitters.top.rate=0.3"};
    auto sim = Simulation::load(std::string(FOUNTAIN_SCENE_DIR) + "/" + scene, o);
    State s;
    for (int f = 0; f < frames; ++f) {
        sim->step_frame();
        s.stats += sim->stats().dump() + "\n";
    }
    for (Module* m : sim->modules())
        if (const ParticleStore* p = m->particles()) {
            s.positions.insert(s.positions.end(), p->position(), p->position() + 3 * p->size());
            s.ids.insert(s.ids.end(), p->id(), p->id() + p->size());
        }
    return s;
}

TEST(SceneDeterminism, WedgeFountainIsIndependentOfThreadCount) {
    State one = run(1, "wedge_fountain.yaml", 72);
    State two = run(2, "wedge_fountain.yaml", 72);
    EXPECT_FALSE(one.positions.empty());
    EXPECT_EQ(one.stats, two.stats);
    EXPECT_EQ(one.ids, two.ids);
    ASSERT_EQ(one.positions.size(), two.positions.size());
    EXPECT_EQ(std::memcmp(one.positions.data(), two.positions.data(), one.positions.size() * sizeof(double)), 0);
}

TEST(SceneDeterminism, SeedChangesTheResult) {
    Options a, b;
    a.overrides = b.overrides = {"output.preview=false", "output.spray_vdb=false"};
    a.seed = 1;
    b.seed = 2;
    auto sa = Simulation::load(std::string(FOUNTAIN_SCENE_DIR) + "/wedge_fountain.yaml", a);
    auto sb = Simulation::load(std::string(FOUNTAIN_SCENE_DIR) + "/wedge_fountain.yaml", b);
    for (int f = 0; f < 12; ++f) {
        sa->step_frame();
        sb->step_frame();
    }
    const ParticleStore* pa = sa->module("film")->particles();
    const ParticleStore* pb = sb->module("film")->particles();
    ASSERT_GT(pa->size(), 0u);
    ASSERT_EQ(pa->size(), pb->size());
    EXPECT_NE(std::memcmp(pa->position(), pb->position(), 3 * pa->size() * sizeof(double)), 0);
}

}  // namespace
