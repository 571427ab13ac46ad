// A spray state saved by another version of the plugin, with another number
// of particle channels (the spray gained its `contact` channel), is refused
// with both counts named and nothing changed: the state file is rewritten
// here with the spray's last channel left out (sections and checksums
// rebuilt, so only the channel count differs).
#include "sim/simulation.hpp"
#include "sim/state_file.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

using namespace fountain;

namespace {

std::unique_ptr<Simulation> load() {
    const std::string text =
        "fountain: 1\nsimulation: {dt: 0.004166666666666667, duration: 1, seed: 3}\n"
        "modules:\n  drops: {type: spray}\n"
        "emitters:\n  e: {module: drops, position: [0, 0, 1], velocity: [0.5, 0, 2], rate: 0.2, "
        "particle_mass: 1e-3}\noutput: {preview: false}\n";
    Options o;
    o.threads = 1;
    return Simulation::from_yaml(text, "spray_restart.yaml", ".", o);
}

std::string temp_path(const std::string& what) {  // per process: other checkouts run these tests at the same time
    return (std::filesystem::temp_directory_path() /
            ("fountain_spray_restart_" + what + "_" + std::to_string(getpid()) + ".state"))
        .string();
}

}  // namespace

TEST(SprayRestart, AStateWithOneChannelFewerIsRefusedNamingBothCounts) {
    const std::string saved = temp_path("saved"), older = temp_path("older");
    auto sim = load();
    for (int s = 0; s < 24; ++s) sim->step();
    const ParticleStore* store = sim->module("drops")->particles();
    ASSERT_GT(store->size(), 0u);
    const size_t channels = store->channel_count();
    ASSERT_EQ(store->channel(channels - 1).name, "contact");
    sim->save_state(saved);

    // The same file with the spray's last channel left out.
    StateReader r(saved);
    StateWriter w;
    auto copy = [&](const std::string& name) {
        StateCursor c = r.section(name);
        const size_t n = c.remaining();
        w.section(name).raw(c.take(n, "the section"), n);
    };
    copy("clock");
    for (Module* m : sim->modules()) {
        const std::string name = "module " + m->name();
        StateCursor c = r.section(name);
        StateBytes& b = w.section(name);
        if (m->name() != "drops") {
            const size_t n = c.remaining();
            b.raw(c.take(n, "the section"), n);
        } else {
            b.value(c.value<double>("the held mass"));
            b.value(c.value<uint64_t>("the particle count"));
            const uint64_t nch = c.value<uint64_t>("the channel count");
            ASSERT_EQ(nch, channels);
            b.value(nch - 1);
            for (uint64_t k = 0; k + 1 < nch; ++k) {
                b.string(c.string("a channel"));
                b.value(c.value<uint32_t>("a channel"));
                b.value(c.value<uint32_t>("a channel"));
                size_t n = 0;
                const unsigned char* data = c.blob("a channel", &n);
                b.blob(data, n);
            }
        }
        copy(name + " (its plugin's part)");
    }
    copy("emitters");
    copy("transitions");
    write_state_file(older, w.finish(r.fingerprint()));

    auto fresh = load();
    try {
        fresh->load_state(older);
        FAIL() << "a state with another channel count was loaded";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(older), std::string::npos) << what;
        EXPECT_NE(what.find("module 'drops' has other channels (" + std::to_string(channels - 1) + " saved, " +
                            std::to_string(channels) + " now)"),
                  std::string::npos)
            << what;
    }
    EXPECT_EQ(fresh->frame(), 0);  // a bad file changes nothing
    // The untouched file loads.
    EXPECT_NO_THROW(load()->load_state(saved));
    std::filesystem::remove(saved);
    std::filesystem::remove(older);
}
