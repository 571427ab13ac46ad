// Restarts: running on from a saved state gives the same bits as never
// stopping: every particle channel of every module, the wave's surface, the
// wet maps and the stats records; also where the film keeps its particles
// in spatial order (the store's order is part of the bits).
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

using namespace fountain;

namespace {

struct State {
    std::string stats;                     // the records of the frames run
    std::vector<std::vector<std::byte>> channels;  // every channel of every store
    std::vector<double> heights;           // heightfields
    std::vector<float> wet;                // visible wet maps
};

Options options(int threads, const std::vector<std::string>& more = {}) {
    Options o;
    o.threads = threads;
    o.overrides = {"output.preview=false", "output.spray_vdb=false"};
    o.overrides.insert(o.overrides.end(), more.begin(), more.end());
    return o;
}

std::unique_ptr<Simulation> load(int threads, const std::vector<std::string>& more = {}) {
    return Simulation::load(std::string(FOUNTAIN_SCENE_DIR) + "/wedge_fountain_high.yaml", options(threads, more));
}

State capture(Simulation& sim, std::string stats) {
    State s;
    s.stats = std::move(stats);
    for (Module* m : sim.modules()) {
        if (const ParticleStore* p = m->particles())
            for (size_t c = 0; c < p->channel_count(); ++c) {
                const auto* d = static_cast<const std::byte*>(p->data(c));
                s.channels.emplace_back(d, d + p->size() * p->channel(c).stride());
            }
        if (auto* api = static_cast<const ftn_heightfield_api*>(m->capability(FTN_CAP_HEIGHTFIELD))) {
            ftn_heightfield hf{};
            hf.struct_size = sizeof hf;
            EXPECT_EQ(api->get(m->instance(), &hf), FTN_OK);
            s.heights.insert(s.heights.end(), hf.height, hf.height + size_t(hf.nx) * hf.ny);
        }
        if (auto* api = static_cast<const ftn_wetmap_api*>(m->capability(FTN_CAP_WETMAP))) {
            ftn_wetmap w{};
            w.struct_size = sizeof w;
            EXPECT_EQ(api->get(m->instance(), &w), FTN_OK);
            s.wet.insert(s.wet.end(), w.texels, w.texels + size_t(w.triangle_count) * w.resolution * w.resolution);
        }
    }
    return s;
}

std::string frames(Simulation& sim, int n) {
    std::string out;
    for (int f = 0; f < n; ++f) {
        sim.step_frame();
        out += sim.stats().dump() + "\n";
    }
    return out;
}

void expect_same(const State& a, const State& b) {
    EXPECT_EQ(a.stats, b.stats);
    ASSERT_EQ(a.channels.size(), b.channels.size());
    for (size_t i = 0; i < a.channels.size(); ++i) EXPECT_TRUE(a.channels[i] == b.channels[i]) << "channel " << i;
    ASSERT_EQ(a.heights.size(), b.heights.size());
    EXPECT_EQ(std::memcmp(a.heights.data(), b.heights.data(), a.heights.size() * sizeof(double)), 0);
    ASSERT_EQ(a.wet.size(), b.wet.size());
    EXPECT_GT(a.wet.size(), 0u);
    EXPECT_EQ(std::memcmp(a.wet.data(), b.wet.data(), a.wet.size() * sizeof(float)), 0);
}

// 1.5 s, then 1.5 s more: film, spray and pool all hold water by the cut.
void expect_restart_same(const std::vector<std::string>& more) {
    const std::string path =  // per process: other checkouts run these tests at the same time
        (std::filesystem::temp_directory_path() / ("fountain_restart_test_" + std::to_string(getpid()) + ".state")).string();
    auto straight = load(2, more);
    frames(*straight, 36);
    State whole = capture(*straight, frames(*straight, 36));

    auto first = load(2, more);
    frames(*first, 36);
    ASSERT_GT(first->module("spray")->particles()->size(), 0u);
    first->save_state(path);
    for (int threads : {2, 1}) {  // the thread count of the second part does not matter either
        auto resumed = load(threads, more);
        resumed->load_state(path);
        EXPECT_EQ(resumed->frame(), 36);
        EXPECT_EQ(resumed->time(), first->time());
        State part = capture(*resumed, frames(*resumed, 36));
        expect_same(whole, part);
    }
    std::filesystem::remove(path);
}

TEST(Restart, RunningOnFromASavedStateGivesTheSameBits) { expect_restart_same({}); }

// The sorting rule's count is in the state: the resumed run sorts at the
// same steps, so its film store has the same order.
TEST(Restart, RunningOnWithSpatialOrderGivesTheSameBits) { expect_restart_same({"modules.film.spatial_order=true"}); }

TEST(Restart, RefusesAStateOfAnotherSceneOrATruncatedOne) {
    const std::string path =  // per process: other checkouts run these tests at the same time
        (std::filesystem::temp_directory_path() / ("fountain_restart_other_" + std::to_string(getpid()) + ".state")).string();
    auto sim = load(2);
    frames(*sim, 2);
    sim->save_state(path);
    Options o = options(2);
    o.overrides.push_back("emitters.top.rate=0.5");  // changes the result: refused
    auto other = Simulation::load(std::string(FOUNTAIN_SCENE_DIR) + "/wedge_fountain_high.yaml", o);
    try {
        other->load_state(path);
        FAIL() << "a state of another scene was loaded";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("saved from another scene"), std::string::npos) << e.what();
    }
    o = options(2);
    o.overrides.push_back("simulation.duration=30");  // only runs longer: accepted
    EXPECT_NO_THROW(Simulation::load(std::string(FOUNTAIN_SCENE_DIR) + "/wedge_fountain_high.yaml", o)->load_state(path));

    std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
    auto fresh = load(2);
    try {
        fresh->load_state(path);
        FAIL() << "a truncated state was loaded";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
    EXPECT_EQ(fresh->frame(), 0);  // a bad file changes nothing
    std::filesystem::remove(path);
}

}  // namespace
