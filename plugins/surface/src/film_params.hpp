// The film module's parameters (contract): schema with units and ranges,
// and the values read back from the host's merged configuration.
#pragma once

#include <fountain/module.hpp>

#include <string>
#include <vector>

namespace fountain::surface {

// The motion laws: the report's per-particle ones, or a film's (Nusselt
// drag, film pressure, adhesion per unit area; docs/physics.md).
enum class FilmModel { Film, Report };

struct FilmParams {
    std::string geometry;
    FilmModel model = FilmModel::Film;
    double viscosity = 1.0e-6;     // nu, m^2/s (film model)
    double kernel_radius = 0.05;   // m: the thickness field's spreading kernel
    double friction = 1e-4;        // k_r, kg/s
    double adhesion = 50.0;        // k_a, N/m^2
    double surface_tension = 0.0;  // sigma, N/m (film model: the hold at convex edges; 0: none)
    bool capillary_pressure = false;  // film model: also the pressure -sigma lap h (needs sigma > 0)
    bool velocity_sharing = false;    // film model: relax towards the texel's mean velocity (velocity_sharing.hpp)
    bool film_separation = false;     // film model: the edge test on the film's velocity (film_velocity.hpp)
    double density = 1000.0;       // rho, kg/m^3
    double roughness_amplitude = 0.0;
    double roughness_scale = 0.05; // m
    uint32_t wet_resolution = 8;
    double drying_rate = 0.05;     // 1/s
    double wet_friction_factor = 0.5;
    double saturation_flow = 0.0;  // kg/(m s); 0: any passing particle wets a texel fully
    double impact_normal_loss = 1.0;
    uint32_t max_crossings = 64;
    double sharp_edge_angle_deg = 30.0;
    double edge_radius = 0.0;      // m: the stone's rounding of its convex edges (film model)
    bool spatial_order = false;    // keep the particles sorted by texel (spatial_order.hpp)
};

// The schema the module declares (ModuleInfo::params).
std::vector<sdk::Param> schema();

// Throws sdk::Error naming the key (with file:line:col) for a bad value.
FilmParams read(const sdk::Host& host);

}  // namespace fountain::surface
