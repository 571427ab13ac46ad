#include "plugin/plugin_loader.hpp"

#include "sim/errors.hpp"

#include <dlfcn.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <memory>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace fs = std::filesystem;

namespace fountain {

std::string version_string(const ftn_version& v) { return fmt::format("{}.{}.{}", v.major, v.minor, v.patch); }

namespace {

template <class T>
T copy_struct(const T* src) {
    T out{};
    if (src) std::memcpy(&out, src, std::min<size_t>(src->struct_size ? src->struct_size : sizeof(T), sizeof(T)));
    return out;
}

fs::path executable_dir() {
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : exe.parent_path();
}

// The folder of the library this code is linked into (the Python module
// is not next to bin/).
fs::path this_library_dir() {
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&executable_dir), &info) && info.dli_fname) {
        std::error_code ec;
        fs::path p = fs::canonical(info.dli_fname, ec);
        if (!ec) return p.parent_path();
    }
    return {};
}

}  // namespace

PluginRegistry& PluginRegistry::global() {
    static PluginRegistry* r = new PluginRegistry();  // never destroyed: plugins stay loaded
    return *r;
}

void PluginRegistry::load_path(const std::string& path, bool given) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        std::vector<fs::path> files;
        for (const auto& e : fs::directory_iterator(path, ec))
            if (e.is_regular_file() && e.path().extension() == ".so") files.push_back(e.path());
        std::sort(files.begin(), files.end());  // deterministic load order
        if (files.empty() && given) spdlog::warn("plugin folder {} holds no plugin file (*.so): nothing loaded", path);
        for (const fs::path& f : files) load_file(f.string());
        return;
    }
    if (!fs::exists(path, ec)) throw PluginError("plugin path not found: " + path);
    load_file(path);
}

void PluginRegistry::load_file(const std::string& path) {
    std::lock_guard lock(mutex_);
    std::error_code ec;
    fs::path canon = fs::canonical(path, ec);
    if (ec) throw PluginError("plugin not found: " + path);
    if (loaded_files_.count(canon.string())) return;

    void* handle = dlopen(canon.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* e = dlerror();
        throw PluginError(fmt::format("{}: cannot load plugin: {}", path, e ? e : "unknown error"));
    }
    auto* entry = static_cast<const ftn_plugin_entry*>(dlsym(handle, FTN_ENTRY_SYMBOL));
    if (!entry) {
        dlclose(handle);
        throw PluginError(fmt::format("{}: no symbol '{}': not a Fountain plugin", path, FTN_ENTRY_SYMBOL));
    }
    // The version is read before anything else of the entry.
    ftn_plugin_entry e = copy_struct(entry);
    ftn_version host{FTN_ABI_MAJOR, FTN_ABI_MINOR, FTN_ABI_PATCH};
    if (e.abi.major != host.major || e.abi.minor > host.minor) {
        dlclose(handle);
        throw PluginError(fmt::format("{}: plugin built for Fountain ABI {}, this engine provides ABI {}{}", path,
                                      version_string(e.abi), version_string(host),
                                      e.abi.major != host.major ? " (major versions differ)"
                                                                : " (the plugin needs a newer minor version)"));
    }
    add_entry(e, e.name ? e.name : canon.filename().string(), path, canon.string());
}

void PluginRegistry::add_in_process(const ftn_module_desc* desc) {
    std::lock_guard lock(mutex_);
    for (const auto* t : types_)
        if (t->plugin_path == "(in process)" && desc && desc->type && std::string(t->desc.type) == desc->type &&
            t->desc.create == desc->create)
            return;
    ftn_plugin_entry e{};
    e.struct_size = sizeof e;
    e.abi = {FTN_ABI_MAJOR, FTN_ABI_MINOR, FTN_ABI_PATCH};
    e.name = "in-process";
    e.module_count = 1;
    e.modules = &desc;
    add_entry(e, "in-process", "(in process)", "(in process)");
}

void PluginRegistry::add_entry(const ftn_plugin_entry& e, const std::string& name, const std::string& path,
                               const std::string& canon) {
    std::vector<std::unique_ptr<LoadedModuleType>> fresh;  // owned until all are accepted
    for (uint32_t i = 0; i < e.module_count; ++i) {
        const ftn_module_desc* src = e.modules ? e.modules[i] : nullptr;
        if (!src) throw PluginError(fmt::format("{}: module {} has no descriptor", path, i));
        auto t = std::make_unique<LoadedModuleType>();
        t->desc = copy_struct(src);
        const ftn_module_desc& d = t->desc;
        if (!d.id || !*d.id || !d.type || !*d.type || !d.create || !d.destroy || !d.step)
            throw PluginError(fmt::format("{}: module {} lacks an id, a type, create, destroy or step", path, i));
        if (d.kind != FTN_MODULE_PARTICLES && d.kind != FTN_MODULE_FIELD)
            throw PluginError(fmt::format("{}: module '{}' has an unknown kind {}", path, d.id, d.kind));
        for (uint32_t k = 0; k < d.param_count; ++k) t->params.push_back(copy_struct(&d.params[k]));
        for (uint32_t k = 0; k < d.channel_count; ++k) t->channels.push_back(copy_struct(&d.channels[k]));
        for (uint32_t k = 0; k < d.port_count; ++k) t->ports.push_back(copy_struct(&d.ports[k]));
        for (const auto* other : types_)
            if (std::string(other->desc.id) == d.id || std::string(other->desc.type) == d.type)
                throw PluginError(fmt::format("{}: module id '{}' / type '{}' is already provided by {}", path, d.id,
                                              d.type, other->plugin_path));
        for (const auto& other : fresh)
            if (std::string(other->desc.id) == d.id || std::string(other->desc.type) == d.type)
                throw PluginError(fmt::format("{}: module id '{}' declared twice", path, d.id));
        t->plugin_name = name;
        t->plugin_path = canon;
        t->plugin_version = e.version;
        fresh.push_back(std::move(t));
    }
    for (auto& t : fresh) types_.push_back(t.release());
    loaded_files_[canon] = name;
}

void PluginRegistry::load_defaults() {
    std::lock_guard lock(mutex_);
    if (defaults_loaded_) return;
    defaults_loaded_ = true;
    // Built-ins: the first folder that exists, so an installed tree and the
    // build tree never both load (their ids would clash).
    std::vector<fs::path> candidates;
    if (!executable_dir().empty()) candidates.push_back(executable_dir() / ".." / "lib" / "fountain" / "plugins");
    if (!this_library_dir().empty()) candidates.push_back(this_library_dir() / "fountain" / "plugins");
#ifdef FOUNTAIN_BUILD_PLUGIN_DIR
    candidates.push_back(FOUNTAIN_BUILD_PLUGIN_DIR);
#endif
#ifdef FOUNTAIN_INSTALL_PLUGIN_DIR
    candidates.push_back(FOUNTAIN_INSTALL_PLUGIN_DIR);
#endif
    for (const fs::path& c : candidates) {
        std::error_code ec;
        if (fs::is_directory(c, ec)) {
            load_path(c.string(), false);
            break;
        }
    }
    if (const char* env = std::getenv("FOUNTAIN_PLUGIN_PATH")) {
        std::string s = env;
        size_t start = 0;
        while (start <= s.size()) {
            size_t colon = s.find(':', start);
            std::string part = s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
            if (!part.empty()) load_path(part);
            if (colon == std::string::npos) break;
            start = colon + 1;
        }
    }
}

const LoadedModuleType* PluginRegistry::find_type(const std::string& type) const {
    std::lock_guard lock(mutex_);
    for (const auto* t : types_)
        if (type == t->desc.type) return t;
    return nullptr;
}

std::vector<const LoadedModuleType*> PluginRegistry::types() const {
    std::lock_guard lock(mutex_);
    return {types_.begin(), types_.end()};
}

}  // namespace fountain
