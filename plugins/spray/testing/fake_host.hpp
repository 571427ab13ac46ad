// A small ftn_host for driving the spray module through its ABI without the
// engine: configuration from a flat map of paths, geometry from Mesh objects,
// log lines kept for inspection.
#pragma once

#include "test_meshes.hpp"

#include <fountain/plugin.h>

#include <deque>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace fountain::spray::kit {

class FakeHost {
public:
    FakeHost();
    FakeHost(const FakeHost&) = delete;
    FakeHost& operator=(const FakeHost&) = delete;

    // Configuration values by full path ("colliders[1].name").
    void set_number(const std::string& path, double v);
    void set_bool(const std::string& path, bool v);
    void set_string(const std::string& path, const std::string& v);
    void set_list(const std::string& path, size_t length);
    void set_map(const std::string& path);
    // What the engine does before create(): fill keys that have a default.
    void apply_defaults(const ftn_module_desc& desc);

    void add_geometry(TestMesh mesh);

    const ftn_host* raw() const { return &host_; }
    const std::vector<std::pair<uint32_t, std::string>>& logs() const { return logs_; }

private:
    struct Value {
        uint32_t type = 0;
        double number = 0;
        bool flag = false;
        std::string text;
        size_t length = 0;
    };
    const Value* find(const char* path) const;

    static FakeHost& self(void* ctx) { return *static_cast<FakeHost*>(ctx); }

    ftn_host host_{};
    std::map<std::string, Value> config_;
    std::deque<TestMesh> meshes_;
    std::vector<std::pair<uint32_t, std::string>> logs_;
};

}  // namespace fountain::spray::kit
