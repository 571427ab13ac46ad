// Bad input never crashes: a few hundred deterministic mutations of a good
// scene (bytes dropped, swapped, duplicated, lines shuffled) each either load
// or fail with a SceneError / PluginError, and the ones that load still step.
#include "test_support.hpp"

#include <fountain/random.h>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace fountain;

namespace {

std::string read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string mutate(std::string s, uint64_t k) {
    auto u = [&](uint64_t j) { return ftn_random_u64(17, 0, k, 0, j); };
    const int edits = 1 + int(u(0) % 4);
    static const char alphabet[] = " :-[]{},.0123456789e#\n\tabcxyz\"'!&*|>";
    for (int e = 0; e < edits && !s.empty(); ++e) {
        size_t at = u(10 + e) % s.size();
        switch (u(20 + e) % 4) {
            case 0: s.erase(at, 1 + u(30 + e) % 8); break;
            case 1: s.insert(at, 1, alphabet[u(40 + e) % (sizeof alphabet - 1)]); break;
            case 2: s[at] = alphabet[u(50 + e) % (sizeof alphabet - 1)]; break;
            default: s.insert(at, s.substr(u(60 + e) % s.size(), 1 + u(70 + e) % 20)); break;
        }
    }
    return s;
}

TEST(SceneFuzz, MutatedScenesLoadOrFailCleanly) {
    const std::string good = read(test::scene("good.yaml"));
    int loaded = 0, refused = 0;
    for (uint64_t k = 0; k < 600; ++k) {
        std::string text = mutate(good, k);
        try {
            auto sim = Simulation::from_yaml(text, "fuzz.yaml", FOUNTAIN_TEST_SCENE_DIR, test::test_options());
            for (int i = 0; i < 3; ++i) sim->step();
            EXPECT_LT(std::abs(sim->ledger().imbalance()), 1e-9);
            ++loaded;
        } catch (const SceneError& e) {
            EXPECT_EQ(std::string(e.what()).rfind("fuzz.yaml", 0), 0u) << e.what();
            ++refused;
        } catch (const PluginError&) {
            ++refused;
        }
    }
    // Most mutations break the strict schema; a few stay valid and run.
    EXPECT_GT(refused, 100);
    EXPECT_GT(loaded, 0);
}

}  // namespace
