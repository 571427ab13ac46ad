#include "scene/wind_desc.hpp"

#include "scene/schema_entry.hpp"

namespace fountain {

std::vector<SchemaEntry> wind_schema_entries() {
    return {
        optional(entry("wind", FTN_TYPE_MAP, std::nullopt, "", "air velocity that spray drag acts against")),
        vec("wind.velocity", 3, "[0, 0, 0]", "m/s", "steady wind"),
        elems("wind.velocity"),
        optional(entry("wind.gust", FTN_TYPE_MAP, std::nullopt, "", "gusts: deterministic noise keyed by the seed")),
        ranged(entry("wind.gust.amplitude", FTN_TYPE_NUMBER, std::nullopt, "m/s", "RMS gust speed"), 0, 1e3),
        ranged(entry("wind.gust.scale", FTN_TYPE_NUMBER, std::nullopt, "m", "gust wavelength"), 1e-3, 1e6),
        ranged(entry("wind.gust.period", FTN_TYPE_NUMBER, std::nullopt, "s", "mean gust period"), 1e-3, 1e6),
    };
}

ftn_wind parse_wind(const std::string& file, const YAML::Node& wind) {
    ftn_wind w{};
    if (!wind.IsDefined() || !wind.IsMap()) return w;
    require_finite(file, wind["velocity"], "simulation.wind.velocity");
    Eigen::Vector3d v = vec3(file, wind["velocity"], "simulation.wind.velocity");
    if (v.norm() > 1e3) fail_at(file, wind["velocity"], "simulation.wind.velocity: faster than 1000 m/s");
    for (int k = 0; k < 3; ++k) w.velocity[k] = v[k];
    YAML::Node g = wind["gust"];
    if (g.IsDefined() && g.IsMap()) {
        w.gust_amplitude = as_number(file, g["amplitude"], "simulation.wind.gust.amplitude");
        w.gust_scale = as_number(file, g["scale"], "simulation.wind.gust.scale");
        w.gust_period = as_number(file, g["period"], "simulation.wind.gust.period");
    }
    return w;
}

}  // namespace fountain
