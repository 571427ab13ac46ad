#include "film_params.hpp"

#include <cmath>
#include <limits>

namespace fountain::surface {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

std::vector<sdk::Param> schema() {
    using sdk::Param;
    return {
        Param::string("geometry", "Name of the scene geometry the film flows on (welded, world space).").required(),
        Param::string("model", "Motion laws: 'film' (a film's: Nusselt drag from the thickness field, film pressure, "
                               "adhesion per unit area) or 'report' (the report's per-particle friction and adhesion).")
            .defaults("film"),
        Param::number("viscosity", "1.0e-6", "m^2/s",
                      "Kinematic viscosity nu of the film (model film): Nusselt mean speed g sin(theta) h^2 / (3 nu).")
            .range(1e-12, kInf),
        Param::number("kernel_radius", "0.05", "m",
                      "Radius of the kernel that spreads each particle's water volume into the thickness field "
                      "(across triangle edges); a few particle spacings of the thinnest film wanted.")
            .range(0, kInf),
        Param::number("friction", "1e-4", "kg/s", "Friction coefficient k_r: force -k_r v on a particle (model report).")
            .range(0, kInf),
        Param::number("adhesion", "50", "N/m^2",
                      "Adhesion k_a: a particle of radius r is held by k_a pi r^2 against pull-off and "
                      "centripetal needs.")
            .range(0, kInf),
        Param::number("surface_tension", "0", "N/m",
                      "Surface tension sigma (model film; water 0.072): the capillary hold at convex edges, the film "
                      "peeling off when (6/5 rho v^2 h - sigma)(1 - cos bend) > 2 sigma, and with capillary_pressure "
                      "the pressure -sigma lap h on the film. 0: neither.")
            .range(0, kInf),
        Param::boolean("capillary_pressure", "false",
                       "Model film: the capillary pressure -sigma lap h (needs surface_tension > 0). Off by default: on "
                       "the wedge fountain it made the run about ten times slower, and it is not stable on deep films "
                       "with open rims (docs/physics.md)."),
        Param::boolean("velocity_sharing", "false",
                       "Model film: each particle's velocity relaxes towards its texel's mean at sqrt(g_n h)/"
                       "kernel_radius. Needed for deep water (bowls, ponds); off by default: it moves the high wedge's "
                       "film->pool convergence past its 10% bound (docs/physics.md)."),
        Param::boolean("film_separation", "false",
                       "Model film: at a convex edge the fly-off test takes the film's velocity across the edge (the "
                       "mass-weighted mean of the particles within kernel_radius) instead of the particle's own, so "
                       "a particle leaves where the film there cannot turn (docs/physics.md, \"Film-level separation\")."),
        Param::number("density", "1000", "kg/m^3", "Water density, gives the particle radius r = cbrt(3m/(4 pi rho)).")
            .range(1e-6, kInf),
        Param::map("roughness", "Normal perturbation by 3D gradient noise (bump mapping of the flow)."),
        Param::number("roughness.amplitude", "0", "",
                      "Length of the noise vector added to the unit normal (0 = smooth surface).")
            .range(0, 10),
        Param::number("roughness.scale", "0.05", "m", "Spatial scale of the noise (feature size).").range(1e-9, kInf),
        Param::map("wetmap", "Wet/dry texture per triangle."),
        Param::integer("wetmap.resolution", "8", "Texels per triangle side (res x res per triangle).").range(1, 64),
        Param::number("wetmap.drying_rate", "0.05", "1/s",
                      "The visible wet layer (and the report model's trail) decays as exp(-rate t) where no particle "
                      "feeds it; 0.05: stone stays visibly wet for tens of seconds.")
            .range(0, kInf),
        Param::number("wetmap.wet_friction_factor", "0.5", "",
                      "Model report: friction on a fully wet texel is friction times this factor (linear in wetness).")
            .range(0, 1),
        Param::number("wetmap.saturation_flow", "0", "kg/(m s)",
                      "Model report: flow per unit width at which a texel's trail is fully wet (friction at wet_friction_factor); "
                      "less flow wets it in proportion. 0: any passing particle wets it fully.")
            .range(0, kInf),
        Param::map("impact", "Entry of spray particles that hit the mesh."),
        Param::number("impact.normal_loss", "1", "",
                      "Fraction of the normal speed lost on impact; the rest is turned into tangential speed.")
            .range(0, 1),
        Param::integer("max_crossings", "64", "Most edges a particle crosses in one step; it stops there if reached.")
            .range(1, 100000),
        Param::number("sharp_edge_angle", "30", "deg",
                      "Bends at or above this are sharp edges (rounded with the particle radius for the fly-off "
                      "test); smaller bends are tessellated curvature.")
            .range(0, 180),
        Param::number("edge_radius", "0", "m",
                      "Model film: radius to which the stone's convex edges are rounded (its arrises). A film crossing "
                      "a sharp edge follows edge_radius plus its own thickness and stays while v^2 <= R (k_a / (rho h) "
                      "- g.n). 0: sharp, the film's own thickness.")
            .range(0, kInf),
        // No default: absent, it stays out of the merged configuration and so
        // out of the restart fingerprint of the scenes that do not set it.
        Param::boolean("spatial_order", "",
                       "Keep the particles in the order of their triangle and texel, sorted again when the order has "
                       "decayed (faster on large films). Every particle's motion is the same; the order is not, and "
                       "float sums in that order change in their last bits: film_separation's film velocity, a flow "
                       "trail (saturation_flow), and downstream the host's mass sums, the spray's order of arrival and "
                       "a pool's claims (docs/surface.md, \"Speed\"). Absent: false.")
            .required()
            .may_be_absent(),
    };
}

namespace {

double finite(const sdk::Host& host, const std::string& key) {
    double x = host.number(key);
    if (!std::isfinite(x)) {
        std::string loc = host.where(key);
        throw sdk::Error((loc.empty() ? "" : loc + ": ") + "surface: '" + key + "' must be a finite number");
    }
    return x;
}

uint32_t whole(const sdk::Host& host, const std::string& key, double lo, double hi) {
    double x = finite(host, key);
    if (x != std::floor(x) || x < lo || x > hi) {
        std::string loc = host.where(key);
        throw sdk::Error((loc.empty() ? "" : loc + ": ") + "surface: '" + key + "' must be a whole number in [" +
                         std::to_string(int64_t(lo)) + ", " + std::to_string(int64_t(hi)) + "]");
    }
    return uint32_t(x);
}

}  // namespace

FilmParams read(const sdk::Host& host) {
    FilmParams p;
    p.geometry = host.string("geometry");
    const std::string model = host.string("model");
    if (model == "film") p.model = FilmModel::Film;
    else if (model == "report") p.model = FilmModel::Report;
    else
        throw sdk::Error(host.where("model") + ": surface: 'model' must be 'film' or 'report', not '" + model + "'");
    p.viscosity = finite(host, "viscosity");
    p.kernel_radius = finite(host, "kernel_radius");
    p.friction = finite(host, "friction");
    p.adhesion = finite(host, "adhesion");
    p.surface_tension = finite(host, "surface_tension");
    p.capillary_pressure = host.boolean("capillary_pressure");
    if (p.capillary_pressure && !(p.surface_tension > 0))
        throw sdk::Error(host.where("capillary_pressure") +
                         ": surface: capillary_pressure needs surface_tension > 0 (water: 0.072 N/m)");
    if (p.capillary_pressure && p.model == FilmModel::Report)
        throw sdk::Error(host.where("capillary_pressure") +
                         ": surface: capillary_pressure is a law of model: film (model: report has no thickness field)");
    p.film_separation = host.boolean("film_separation");
    p.spatial_order = host.has("spatial_order") && host.boolean("spatial_order");
    if (p.film_separation && p.model == FilmModel::Report)
        throw sdk::Error(host.where("film_separation") +
                         ": surface: film_separation is a law of model: film (model: report has per-particle laws)");
    p.velocity_sharing = host.boolean("velocity_sharing");
    if (p.velocity_sharing && p.model == FilmModel::Report)
        throw sdk::Error(host.where("velocity_sharing") +
                         ": surface: velocity_sharing is a law of model: film (model: report has no thickness field)");
    p.density = finite(host, "density");
    p.roughness_amplitude = finite(host, "roughness.amplitude");
    p.roughness_scale = finite(host, "roughness.scale");
    p.wet_resolution = whole(host, "wetmap.resolution", 1, 64);
    p.drying_rate = finite(host, "wetmap.drying_rate");
    p.wet_friction_factor = finite(host, "wetmap.wet_friction_factor");
    p.saturation_flow = finite(host, "wetmap.saturation_flow");
    if (p.saturation_flow > 0 && p.drying_rate <= 0)
        throw sdk::Error(host.where("wetmap.saturation_flow") +
                         ": surface: a flow-based wet map (saturation_flow > 0) needs drying_rate > 0");
    // The report's friction and trail have no part in the film's laws. A
    // key the scene sets has its own place; a default has the module's.
    if (p.model == FilmModel::Film)
        for (const char* key : {"friction", "wetmap.wet_friction_factor", "wetmap.saturation_flow"})
            if (std::string loc = host.where(key); !loc.empty() && loc != host.where(""))
                host.warn(loc + ": surface: '" + key + "' is a parameter of model: report; model: film ignores it " +
                          "(its drag comes from the thickness field)");
    p.impact_normal_loss = finite(host, "impact.normal_loss");
    p.max_crossings = whole(host, "max_crossings", 1, 100000);
    p.sharp_edge_angle_deg = finite(host, "sharp_edge_angle");
    p.edge_radius = finite(host, "edge_radius");
    if (p.model == FilmModel::Report)
        if (std::string loc = host.where("edge_radius"); !loc.empty() && loc != host.where(""))
            host.warn(loc + ": surface: 'edge_radius' is a parameter of model: film; model: report ignores it " +
                      "(its sharp edges are rounded with the particle radius)");
    if (p.density <= 0 || p.roughness_scale <= 0)
        throw sdk::Error(host.where(p.density <= 0 ? "density" : "roughness.scale") +
                         ": surface: density and roughness.scale must be positive");
    return p;
}

}  // namespace fountain::surface
