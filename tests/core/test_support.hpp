// Paths the core tests need, set by tests/core/CMakeLists.txt.
#pragma once

#include "sim/simulation.hpp"

#include <string>

namespace fountain::test {

inline std::string plugin(const std::string& name) { return std::string(FOUNTAIN_TEST_PLUGIN_DIR) + "/" + name + ".so"; }
inline std::string scene(const std::string& name) { return std::string(FOUNTAIN_TEST_SCENE_DIR) + "/" + name; }

// Options that load only the core's test plugins.
inline Options test_options() {
    Options o;
    o.load_builtin_plugins = false;
    o.plugin_paths = {plugin("test_ballistic"), plugin("test_pool")};
    return o;
}

}  // namespace fountain::test
