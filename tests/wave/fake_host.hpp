// A small stand-in for the engine's host, for driving the wave module
// through its class and its C ABI: configuration from a map (with the
// module's schema defaults merged in, as the host does), hand-built meshes,
// and a record of every spawn.
#pragma once

#include <fountain/module.hpp>

#include <array>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace fountain::wave::testing {

struct Spawned {
    uint32_t port;
    std::vector<double> position, velocity, mass;
};

// A triangle mesh given by vertices and triangles (no adjacency needed).
struct OwnedMesh {
    std::string name;
    std::vector<double> vertices;
    std::vector<uint32_t> triangles;
    ftn_mesh view() const;
};

// An axis-aligned box [lo, hi] as 12 triangles (outward winding).
OwnedMesh box_mesh(const std::string& name, std::array<double, 3> lo, std::array<double, 3> hi);
// A horizontal rectangle at height z.
OwnedMesh quad_mesh(const std::string& name, double x0, double y0, double x1, double y1, double z);

// The step info the host passes: step k of dt, seed 7, gravity -9.81 z.
ftn_step_info step_info(double dt, uint64_t k);

class FakeHost {
public:
    FakeHost();

    void set(const std::string& path, double v);
    void set(const std::string& path, const std::string& s);
    void set(const std::string& path, const std::vector<double>& list);
    void set(const std::string& path, const std::vector<std::array<double, 2>>& points);
    void map(const std::string& path);    // an (empty) mapping, for keys under it
    void erase(const std::string& path);  // the key and everything under it
    void add_mesh(OwnedMesh m) { meshes_.push_back(std::move(m)); }
    void connect(uint32_t port) { connected_.insert(port); }

    // The config with the module's defaults merged, as the host hands it over.
    const ftn_host* host();
    ftn_create_info create_info(double dt, const std::vector<std::string>& handover = {});

    std::vector<Spawned> spawned;
    double spawned_mass(uint32_t port) const;
    std::vector<std::string> log;

private:
    struct Value {
        uint32_t type = 0;
        double number = 0;
        std::string text;
        size_t length = 0;
    };
    void merge_defaults();

    std::map<std::string, Value> cfg_;
    std::vector<OwnedMesh> meshes_;
    std::set<uint32_t> connected_;
    std::vector<const char*> handover_;
    std::vector<std::string> handover_names_;
    ftn_host host_{};
};

}  // namespace fountain::wave::testing
