// Parameter schemas (the core's own sections and every module's) and the
// validator that checks a scene mapping against one, merging defaults.
#pragma once

#include <fountain/plugin.h>

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fountain {

// The largest number a key without a declared range accepts: far beyond any
// fountain, and small enough that a product of a few stays finite.
inline constexpr double kLargestValue = 1e30;

struct SchemaEntry {
    std::string path;  // "roughness.amplitude", "colliders[].name"
    uint32_t types = 0;
    std::optional<std::string> default_yaml;
    std::string unit, doc;
    bool has_range = false;
    double min = 0, max = 0;
    uint32_t length = 0;
    bool optional = false;
};

class Schema {
public:
    Schema() = default;
    explicit Schema(std::vector<SchemaEntry> entries);
    // From a module descriptor's params (struct_size-aware copy).
    static Schema from_descs(const ftn_param_desc* params, uint32_t count);

    const std::vector<SchemaEntry>& entries() const { return entries_; }
    const SchemaEntry* find(const std::string& path) const;

    // Check `node` (a mapping) against the schema; merge defaults into it.
    // `prefix` names the node in messages ("modules.film"); `skip` lists
    // top-level keys that belong to someone else (e.g. "type").
    void validate(YAML::Node& node, const std::string& file, const std::string& prefix,
                  const std::vector<std::string>& skip = {}) const;

private:
    void walk(YAML::Node& node, const std::string& schema_path, const std::string& shown_path,
              const std::string& file, const std::vector<std::string>& skip) const;
    std::vector<const SchemaEntry*> children(const std::string& parent) const;
    std::vector<SchemaEntry> entries_;
};

// "did you mean" helper: the closest of `options` to `word`, or "".
std::string closest_match(const std::string& word, const std::vector<std::string>& options);

}  // namespace fountain
