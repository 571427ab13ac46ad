// A pass over the YAML events of a scene before any node is built, so that
// hostile text cannot crash or hang what walks the nodes later: an alias
// inside the node it names (a cycle), aliases that expand to too many nodes
// or too deep, merge keys ('<<', which yaml-cpp does not expand), a second
// document, and unknown top-level keys. Linear in the size of the text.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace fountain {

struct YamlLimits {
    uint64_t max_alias_nodes = 1'000'000;  // nodes that aliases add, in all
    int max_depth = 256;                   // nesting, aliases expanded
};

// Throws SceneError at the offending place (YAML syntax errors as
// YAML::ParserException). `top_keys`: if not null, the only keys allowed
// in the root mapping, checked as they are read.
void check_yaml_events(const std::string& text, const std::string& file, const std::vector<std::string>* top_keys,
                       const YamlLimits& limits = {});

}  // namespace fountain
