// A tiny ftn_host for driving the surface module through its C descriptor in
// tests: configuration from a map (with the schema's defaults merged in, as
// the real host does) and geometry from fountain_geometry meshes.
#pragma once

#include "geometry/mesh.hpp"

#include <fountain/plugin.h>

#include <map>
#include <string>
#include <vector>

namespace fountain::surface::testing {

class FakeHost {
public:
    FakeHost();
    FakeHost(const FakeHost&) = delete;
    FakeHost& operator=(const FakeHost&) = delete;

    void set(const std::string& path, double value);
    void set(const std::string& path, const std::string& value);
    // The mesh is moved in and kept, visible as `name`; also sets the
    // module's `geometry` key to it.
    void add_geometry(const std::string& name, geometry::Mesh mesh);
    // Adds every default of the descriptor's schema not set yet (numbers and maps).
    void merge_defaults(const ftn_module_desc& desc);

    const ftn_host* raw() const { return &host_; }
    const geometry::Mesh& mesh(const std::string& name) const { return meshes_.at(name); }
    const std::vector<std::string>& logs() const { return logs_; }

private:
    struct Value {
        uint32_t type = 0;
        double number = 0;
        std::string text;
    };
    static FakeHost& self(void* ctx) { return *static_cast<FakeHost*>(ctx); }

    ftn_host host_{};
    std::map<std::string, Value> config_;
    std::map<std::string, geometry::Mesh> meshes_;
    std::vector<std::string> logs_;
    std::map<std::string, std::string> locations_;
};

}  // namespace fountain::surface::testing
