// The "wave" module (org.fountain.wave): a Kass-Miller heightfield for a
// basin and its channel, coupled both ways. See docs/wave.md.
//
// Ports: 0 "impact" (entry: absorbs surface and spray particles that are
// below the water surface of their node), 1 "splash" (exit: drops where
// the surface rises fast), 2 "overflow" (exit: water above the rim next to
// a surface module's mesh, as film particles).
#pragma once

#include "solver.hpp"
#include "wave_config.hpp"

#include <fountain/module.hpp>

#include <memory>
#include <string>
#include <vector>

namespace fountain::wave {

class WaveModule {
public:
    static constexpr uint32_t kImpact = 0, kSplash = 1, kOverflow = 2;

    static sdk::ModuleInfo info();
    WaveModule(const sdk::Host& host, const ftn_create_info& info);

    void step(const ftn_step_info& info);
    size_t claim(const ftn_claim_info& info, sdk::Particles& candidates, uint32_t* claims);
    ftn_field_mass field_mass() const;
    const void* capability(const char* id);
    // Restarts: both time levels of the surface and the mass accounts.
    void save_state(sdk::StateWriter& w) const;
    void load_state(sdk::StateReader& r);

    // Set the surface at rest; throws on a wrong size, NaN or negative depth.
    void set_height(const double* h, size_t n);
    const Solver& solver() const { return *solver_; }
    const WaveConfig& config() const { return config_; }

    // Cumulative masses (kg) that left through each way out.
    double absorbed() const { return absorbed_; }
    double drained() const { return drained_; }
    double splashed() const { return splashed_; }
    double overflowed() const { return overflowed_; }

private:
    // A node at the mask's edge whose outside neighbour lies on a surface
    // module's mesh: water above that mesh's top (the rim) spills onto it.
    struct Spill {
        size_t node;
        double x, y, rim;
    };

    // A scene geometry named by config key `key`; the error names both.
    ftn_mesh mesh(const std::string& key, const std::string& geometry) const;
    void build_solver(const ftn_create_info& info);
    void find_spills(const ftn_create_info& info);
    void absorb(const double* position, double mass, const double* velocity);
    void drain(double dt);
    void splash(const ftn_step_info& info);
    void overflow();
    // Hands particles to `port`; true if the host took them.
    bool hand_over(uint32_t port, const std::vector<double>& pos, const std::vector<double>& vel,
                   const std::vector<double>& mass, const char* what);

    sdk::Host host_;
    std::string name_;
    WaveConfig config_;
    std::unique_ptr<Solver> solver_;
    std::vector<size_t> drain_nodes_;
    std::vector<Spill> spills_;
    double absorbed_ = 0, drained_ = 0, splashed_ = 0, overflowed_ = 0;
    uint64_t seed_ = 0;
    double gravity_ = 9.81;
    ftn_heightfield_api heightfield_api_{};
};

}  // namespace fountain::wave
