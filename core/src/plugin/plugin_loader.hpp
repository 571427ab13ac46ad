// Loading plugins: dlopen(RTLD_NOW | RTLD_LOCAL), ABI version check, and a
// process-wide table of module types. Libraries are never unloaded: module
// descriptors and their strings must outlive every simulation.
#pragma once

#include <fountain/plugin.h>

#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace fountain {

struct LoadedModuleType {
    ftn_module_desc desc{};  // struct_size-aware copy
    std::vector<ftn_param_desc> params;
    std::vector<ftn_channel_desc> channels;
    std::vector<ftn_port_desc> ports;
    std::string plugin_name, plugin_path;
    ftn_version plugin_version{};
};

class PluginRegistry {
public:
    static PluginRegistry& global();

    // A plugin file, or every *.so in a folder. Throws PluginError. A folder
    // a user gave (`given`) that holds none is warned about: a typo'd or
    // empty plugin folder would otherwise pass unnoticed.
    void load_path(const std::string& path, bool given = true);
    void load_file(const std::string& path);
    // The built-in plugins (next to the executable or in the build tree),
    // then FOUNTAIN_PLUGIN_PATH. Idempotent.
    void load_defaults();

    // A module type from a descriptor in this process (tests), checked as a
    // plugin's are; the same descriptor again is a no-op.
    void add_in_process(const ftn_module_desc* desc);

    const LoadedModuleType* find_type(const std::string& type) const;
    std::vector<const LoadedModuleType*> types() const;

private:
    // Checks and takes the entry's module types (all or none).
    // `path` as the user gave it (for messages), `canon` as it is kept.
    void add_entry(const ftn_plugin_entry& entry, const std::string& name, const std::string& path,
                   const std::string& canon);

    mutable std::recursive_mutex mutex_;
    std::map<std::string, std::string> loaded_files_;  // canonical path -> plugin name
    std::vector<LoadedModuleType*> types_;             // owned, never freed
    bool defaults_loaded_ = false;
};

std::string version_string(const ftn_version& v);

}  // namespace fountain
