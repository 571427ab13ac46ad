// The pool module (org.fountain.wave, scene type "wave"): a Kass-Miller
// heightfield for a basin and its channel, coupled both ways. See docs/wave.md.
//
// Ports: 0 "impact" (entry: absorbs surface and spray particles that enter
// the water through its surface from above), 1 "splash" (exit: drops where
// the surface rises fast), 2 "overflow" (exit: water over the rim of a
// film module's mesh next to the mask, as a weir's sheet of film
// particles).
#pragma once

#include "solver.hpp"
#include "pool_params.hpp"

#include <fountain/module.hpp>
#include <fountain/running_sum.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fountain::wave {

class PoolModule {
public:
    static constexpr uint32_t kImpact = 0, kSplash = 1, kOverflow = 2;

    static sdk::ModuleInfo info();
    PoolModule(const sdk::Host& host, const ftn_create_info& info);

    void step(const ftn_step_info& info);
    size_t claim(const ftn_claim_info& info, sdk::Particles& candidates, uint32_t* claims);
    ftn_field_mass field_mass() const;
    const void* capability(const char* id);
    // Restarts: both time levels of the surface and the mass accounts.
    void save_state(sdk::StateWriter& w) const;
    void load_state(sdk::StateReader& r);

    // Set the surface at rest; throws on a wrong size, NaN or negative depth.
    void set_height(const double* h, size_t n);
    // Recirculation: lowers the water by up to mass / density (docs/wave.md,
    // "recirculation"); returns the mass the volume count lost (kg).
    double withdraw(double mass);
    const Solver& solver() const { return *solver_; }
    const PoolParams& params() const { return params_; }

    // Cumulative masses (kg) that left through each way out.
    double absorbed() const { return absorbed_; }
    double drained() const { return drained_.value(); }
    double splashed() const { return splashed_; }
    double overflowed() const { return overflowed_; }

private:
    // A face between a node at the mask's edge and the outside, behind which
    // a film module's mesh stands higher than the node's ground: its rim.
    // Water above the rim leaves over it as a weir (docs/wave.md, "overflow").
    struct Spill {
        size_t node;
        double x, y;    // middle of the line the sheet leaves along, at z = rim
        double ax, ay;  // half that line: from the middle to one end
        double nx, ny;  // outward unit normal of the mask's boundary there
        double rim;     // the mesh's top (z)
        double length;  // rim length the face stands for (m)
    };
    // A scene geometry named by config key `key`; the error names both.
    ftn_mesh mesh(const std::string& key, const std::string& geometry) const;
    void build_solver(const ftn_create_info& info);
    void find_low_ground();
    void find_spills(const ftn_create_info& info);
    void absorb(const double* position, double mass, const double* velocity);
    void drain(double dt);
    void splash(const ftn_step_info& info);
    void overflow(const ftn_step_info& info);
    std::optional<size_t> water_node(double x, double y) const;
    // Whether z lies below the surface at some node water_node(x, y)
    // can give (its own node if wet, else a wet one of the 3 x 3 around it):
    // a claim's first test, cheaper than water_node where the mask is a
    // polygon (each of its edges) and the nearest wet node is searched.
    bool below_some_surface(double x, double y, double z) const;
    // The highest surface over the wet nodes, above the datum (-inf: none).
    double highest_surface() const;
    // f(c) for the nodes of the 3 x 3 around `node` inside the grid, row by row.
    template <class F>
    void around(size_t node, F&& f) const;
    // Hands particles to `port`; true if the host took them.
    bool hand_over(uint32_t port, const std::vector<double>& pos, const std::vector<double>& vel,
                   const std::vector<double>& mass, const char* what);

    sdk::Host host_;
    std::string name_;
    PoolParams params_;
    std::unique_ptr<Solver> solver_;
    std::vector<size_t> drain_nodes_;
    std::vector<double> low_ground_;  // per node: lowest ground of it and its wet neighbours, above the datum
    // The surface (filled at each get) and ground as z's for the heightfield
    // capability, where the solver's datum is not 0 (else its own arrays are
    // handed out).
    mutable std::vector<double> shown_height_;
    std::vector<double> shown_ground_;
    std::vector<Spill> spills_;
    std::vector<double> owed_;  // per spill: mass (kg) past the rim not yet a whole particle
    std::vector<double> sent_;  // per spill: particles sent so far (places the next ones)
    double absorbed_ = 0, splashed_ = 0, overflowed_ = 0;
    RunningSum drained_;  // in the ledger: a drain adds to it every step of a long run
    uint64_t seed_ = 0;
    double gravity_ = 9.81;
    ftn_heightfield_api heightfield_api_{};
};

}  // namespace fountain::wave
