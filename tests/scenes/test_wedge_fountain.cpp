// The reference scene (docs/wedge-fountain.md): the wedge-cube fountain
// run for 10 simulated seconds in both regimes, judged from its stats. The
// pool runs at half resolution to keep the test short; the film and spray
// are exactly those of the shipped scenes.
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace fountain;

namespace {

struct SceneRun {
    nlohmann::ordered_json last;
    double worst_imbalance = 0;
    double held_peak = 0;
    size_t film_on_overhangs = 0;  // film particles on faces that look down
};

SceneRun run_scene(const std::string& file) {
    Options o;
    o.overrides = {"output.preview=false", "output.spray_vdb=false", "modules.pool.resolution=[140, 62]"};
    auto sim = Simulation::load(std::string(FOUNTAIN_SCENE_DIR) + "/" + file, o);
    SceneRun r;
    const int frames = sim->frame_count();
    EXPECT_EQ(frames, 240);  // 10 s at 24 fps
    for (int f = 0; f < frames; ++f) {
        sim->step_frame();
        Ledger l = sim->ledger();
        r.worst_imbalance = std::max(r.worst_imbalance, std::abs(l.imbalance()));
        r.held_peak = std::max(r.held_peak, l.held);
        if (f % 24 == 0) {
            // Water on the overhanging (inward-running) faces: the notches'
            // upper flanks, whose normals point down.
            const ParticleStore* film = sim->module("film")->particles();
            const auto* tri = static_cast<const uint32_t*>(film->data(film->find("triangle")));
            const geometry::Mesh* column = nullptr;
            for (const auto& g : sim->geometry())
                if (g->name == "column") column = g.get();
            for (size_t i = 0; i < film->size(); ++i)
                if (tri[i] < column->triangle_count() && column->normals[3 * tri[i] + 2] < -0.5) ++r.film_on_overhangs;
        }
    }
    r.last = sim->stats();
    return r;
}

double mass_of(const nlohmann::ordered_json& s, const std::string& transition) {
    return s["transitions"][transition]["mass"].get<double>();
}

TEST(WedgeFountain, LowIntensityGlidesDownTheColumnIntoTheBasin) {
    SceneRun r = run_scene("wedge_fountain_low.yaml");
    const auto& s = r.last;
    double emitted = s["ledger"]["emitted"].get<double>();
    EXPECT_NEAR(emitted, 0.05 * 10, 1e-3);
    // At most 20% of the water passes through spray.
    EXPECT_LE(mass_of(s, "film->spray") / emitted, 0.20);
    // It follows the overhanging faces and reaches the basin along the column.
    EXPECT_GT(r.film_on_overhangs, 100u);
    EXPECT_GT(mass_of(s, "film->pool") / emitted, 0.05);
    // The basin fills and drains through the channel.
    EXPECT_GT(s["ledger"]["held"].get<double>(), 0.05);
    EXPECT_GT(s["ledger"]["drained"].get<double>(), 0.0);
    EXPECT_LT(r.worst_imbalance, 1e-9);
}

TEST(WedgeFountain, HighIntensityShedsACurtain) {
    SceneRun r = run_scene("wedge_fountain_high.yaml");
    const auto& s = r.last;
    double emitted = s["ledger"]["emitted"].get<double>();
    EXPECT_NEAR(emitted, 0.4 * 10, 1e-3);
    // At least 50% of the water passes through spray (the curtain).
    EXPECT_GE(mass_of(s, "film->spray") / emitted, 0.50);
    // Every transition of the report's table is exercised.
    for (const char* t : {"film->spray", "spray->film", "film->pool", "spray->pool"})
        EXPECT_GT(mass_of(s, t), 0.0) << t;
    EXPECT_GT(s["ledger"]["held"].get<double>(), 1.0);
    EXPECT_GT(s["ledger"]["drained"].get<double>(), 0.0);
    EXPECT_LT(r.worst_imbalance, 1e-9);
}

}  // namespace
