// Reading YAML scene values by dotted path ("roughness.amplitude",
// "colliders[1].name"), classifying scalars, and locating nodes for
// error messages.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>

namespace fountain {

struct SceneError;

// The ftn_value_type of a node (INTEGER values also carry NUMBER); 0 when
// the node is absent or null.
uint32_t value_type(const YAML::Node& node);
const char* type_name(uint32_t types);  // "a number", "a string or a list", ...

// The node at `path` below `root`, or an invalid node. Never inserts.
YAML::Node find_path(const YAML::Node& root, const std::string& path);

// Throws SceneError at the node's mark (or the fallback mark when the
// node has none, e.g. a merged default).
[[noreturn]] void fail_at(const std::string& file, const YAML::Node& node, const std::string& message,
                          const YAML::Mark& fallback = YAML::Mark::null_mark());
std::string location_string(const std::string& file, const YAML::Mark& mark);
// Whether a mark points into the scene file (not a default or a --set value).
bool has_location(const YAML::Mark& mark);

// Typed reads that fail with a located SceneError.
double as_number(const std::string& file, const YAML::Node& node, const std::string& what);
std::string as_string(const std::string& file, const YAML::Node& node, const std::string& what);

// Apply "a.b.c=value" (value in YAML syntax) to the tree, creating maps on
// the way. Throws std::invalid_argument for a malformed override.
void apply_override(YAML::Node& root, const std::string& assignment);

// Deep copy (yaml-cpp nodes share storage on assignment).
YAML::Node deep_copy(const YAML::Node& node);

}  // namespace fountain
