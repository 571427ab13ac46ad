#include "pool_params.hpp"

#include <cmath>
#include <cstdio>

namespace fountain::wave {

using sdk::Param;

std::vector<Param> schema() {
    constexpr uint32_t N = FTN_TYPE_NUMBER, L = FTN_TYPE_LIST, S = FTN_TYPE_STRING;
    std::vector<Param> p;
    p.push_back(Param::vector("origin", 2, "[0, 0]", "m", "x, y of grid node (0, 0)"));
    p.push_back(Param::make("origin[]", N, "coordinate").in("m"));
    p.push_back(Param::vector("size", 2, "", "m", "extent in x and y; nodes span origin .. origin + size").required());
    p.push_back(Param::make("size[]", N, "extent").in("m"));
    p.push_back(Param::make("resolution", L, "nodes in x and y (each >= 2)").sized(2));
    p.push_back(Param::make("resolution[]", FTN_TYPE_INTEGER, "node count"));
    p.push_back(Param::number("level", "0", "m", "still-water surface height z"));
    p.push_back(Param::make("ground", N | S, "ground height z, or the name of a geometry cast against from above")
                    .defaults("0")
                    .in("m"));
    p.push_back(Param::make("mask", S | L | FTN_TYPE_MAP,
                            "where water may be: a geometry name (its footprint), a polygon [[x, y], ...] "
                            "(two points: a box), {circle: [cx, cy, r]} or {annulus: [cx, cy, r_inner, r_outer]}; "
                            "absent: the whole grid")
                    .may_be_absent());
    p.push_back(Param::make("mask[]", L, "polygon point [x, y]").sized(2));
    p.push_back(Param::make("mask[][]", N, "coordinate").in("m"));
    p.push_back(Param::make("mask.circle", L, "disk [cx, cy, r]: centre and radius").sized(3).may_be_absent());
    p.push_back(Param::make("mask.circle[]", N, "centre coordinate or radius").in("m"));
    p.push_back(Param::make("mask.annulus", L, "ring [cx, cy, r_inner, r_outer]: centre and the two radii")
                    .sized(4)
                    .may_be_absent());
    p.push_back(Param::make("mask.annulus[]", N, "centre coordinate or radius").in("m"));
    p.push_back(Param::number("damping_rate", "0", "1/s",
                              "decay rate of the water's flow (momentum): exp(-rate t); a wave's amplitude "
                              "decays as exp(-rate t / 2)")
                    .range(0, 1e6));
    p.push_back(Param::make("damping", N,
                            "old scenes: Kass-Miller tau, the fraction of the flow lost per step (depends on dt); "
                            "read as damping_rate = -ln(1 - tau) / dt, with a warning")
                    .may_be_absent());
    p.push_back(Param::map("impact", "surface/spray -> wave: how a particle that falls in joins the water"));
    p.push_back(Param::number("impact.radius", "0.05", "m",
                              "radius of the kernel an impact's volume and momentum spread over (at least two "
                              "cells for results that do not depend on the grid)")
                    .range(1e-6, 1e3));
    p.push_back(Param::map("drain", "outflow: a region that removes water at a rate or holds a level"));
    p.push_back(Param::make("drain.region", L, "polygon [[x, y], ...] or box [[x0, y0], [x1, y1]]").may_be_absent());
    p.push_back(Param::make("drain.region[]", L, "point [x, y]").sized(2));
    p.push_back(Param::make("drain.region[][]", N, "coordinate").in("m"));
    p.push_back(Param::make("drain.rate", N, "depth removed per second in the region").in("m/s").may_be_absent());
    p.push_back(Param::make("drain.level", N, "surface height the region holds (removes what is above)")
                    .in("m")
                    .may_be_absent());
    p.push_back(Param::map("splash", "wave -> spray: drops where the surface rises fast"));
    p.push_back(Param::number("splash.threshold", "0", "m/s",
                              "least surface rise speed for a drop, on top of the physical criteria (docs/wave.md); "
                              "0: those alone"));
    p.push_back(Param::number("splash.particle_mass", "0.0001", "kg", "mass of one drop, taken from the water"));
    p.push_back(Param::map("overflow", "wave -> surface: water above the rim next to a surface module's mesh"));
    p.push_back(Param::number("overflow.particle_mass", "0.001", "kg",
                              "mass of one particle of the overflowing sheet"));
    p.push_back(Param::number("overflow.discharge_coefficient", "0.62", "",
                              "C_d of the weir law q = C_d (2/3) sqrt(2 g) h^(3/2) per metre of rim (0.62: a "
                              "thin, sharp rim; about 0.58 for a broad, flat one)")
                    .range(0.01, 2));
    p.push_back(Param::number("density", "1000", "kg/m^3", "water density").range(1e-9, 1e9));
    p.push_back(Param::integer("max_cells", "16777216",
                               "largest grid accepted (about 45 bytes per node); raise it for bigger grids"));
    return p;
}

namespace {

struct Reader {
    const sdk::Host& host;
    std::string name;

    [[noreturn]] void fail(const std::string& path, const std::string& what) const {
        std::string loc = host.where(path);
        throw sdk::Error((loc.empty() ? "" : loc + ": ") + "wave '" + name + "': '" + path + "' " + what);
    }
    double number(const std::string& path) const {
        double v = host.number(path);
        if (!std::isfinite(v)) fail(path, "must be a finite number");
        return v;
    }
    std::array<double, 2> pair(const std::string& path) const {
        if (!(host.type(path) & FTN_TYPE_LIST)) fail(path, "must be a list [x, y]");
        if (host.length(path) != 2) fail(path, "must have exactly two entries [x, y]");
        return {number(path + "[0]"), number(path + "[1]")};
    }
    // {circle: [cx, cy, r]} or {annulus: [cx, cy, r_inner, r_outer]}.
    Region round(const std::string& path) const {
        const bool circle = host.has(path + ".circle"), annulus = host.has(path + ".annulus");
        if (circle == annulus)
            fail(path, "needs exactly one of 'circle: [cx, cy, r]' or 'annulus: [cx, cy, r_inner, r_outer]'");
        const std::string key = path + (circle ? ".circle" : ".annulus");
        const size_t n = circle ? 3 : 4;
        if (!(host.type(key) & FTN_TYPE_LIST) || host.length(key) != n)
            fail(key, circle ? "must be a list [cx, cy, r]" : "must be a list [cx, cy, r_inner, r_outer]");
        std::array<double, 4> v{};
        for (size_t k = 0; k < n; ++k) v[k] = number(key + "[" + std::to_string(k) + "]");
        try {
            return circle ? Region::circle({v[0], v[1], v[2]}, "'" + key + "'") : Region::annulus(v, "'" + key + "'");
        } catch (const sdk::Error& e) {
            std::string loc = host.where(key);
            throw sdk::Error((loc.empty() ? "" : loc + ": ") + "wave '" + name + "': " + e.what());
        }
    }
    Region region(const std::string& path) const {
        if (!(host.type(path) & FTN_TYPE_LIST)) fail(path, "must be a list of points [[x, y], ...]");
        std::vector<std::array<double, 2>> pts(host.length(path));
        for (size_t k = 0; k < pts.size(); ++k) pts[k] = pair(path + "[" + std::to_string(k) + "]");
        try {
            return Region(std::move(pts), "'" + path + "'");
        } catch (const sdk::Error& e) {
            std::string loc = host.where(path);
            throw sdk::Error((loc.empty() ? "" : loc + ": ") + "wave '" + name + "': " + e.what());
        }
    }
};

std::string mebibytes(double bytes) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.0f MiB", bytes / (1024.0 * 1024.0));
    return buf;
}

}  // namespace

PoolParams read(const sdk::Host& host, const std::string& name, double dt) {
    Reader r{host, name};
    PoolParams c;
    c.max_cells = r.number("max_cells");
    auto origin = r.pair("origin");
    auto size = r.pair("size");
    auto res = r.pair("resolution");
    for (int k = 0; k < 2; ++k)
        if (res[k] < 2 || res[k] != std::floor(res[k]))
            r.fail("resolution", "must be two whole numbers >= 2 (got " + std::to_string(res[k]) + ")");
    double cells = res[0] * res[1];
    if (cells > c.max_cells)
        r.fail("resolution", "asks for " + std::to_string(static_cast<long long>(res[0])) + " x " +
                                 std::to_string(static_cast<long long>(res[1])) + " nodes, which would need " +
                                 mebibytes(cells * kBytesPerCell) + "; that is above max_cells = " +
                                 std::to_string(static_cast<long long>(c.max_cells)) +
                                 " (raise 'max_cells' to allow it)");
    c.grid.nx = static_cast<size_t>(res[0]);
    c.grid.ny = static_cast<size_t>(res[1]);
    c.grid.ox = origin[0];
    c.grid.oy = origin[1];
    c.grid.dx = size[0] / (res[0] - 1);
    c.grid.dy = size[1] / (res[1] - 1);
    if (!(c.grid.dx > 0) || !(c.grid.dy > 0))
        r.fail("size", "must be positive in x and y (node spacing dx = " + std::to_string(c.grid.dx) +
                           ", dy = " + std::to_string(c.grid.dy) + " m)");
    // A cell's area and volume are products of the spacings: they must stay
    // normal doubles, or every depth's mass rounds to 0 or NaN.
    const double area = c.grid.dx * c.grid.dy;
    if (!std::isnormal(area) || !std::isnormal(area * c.grid.dx))
        r.fail("size", "gives cells of " + std::to_string(c.grid.dx) + " x " + std::to_string(c.grid.dy) +
                           " m, whose area a double cannot hold; use a size in metres");

    c.level = r.number("level");
    if (host.type("ground") & FTN_TYPE_STRING) {
        c.ground = host.string("ground");
    } else {
        double b = r.number("ground");
        if (c.level < b)
            r.fail("level", "is below the flat ground (" + std::to_string(c.level) + " < " + std::to_string(b) +
                                " m): that is a negative depth; use level = ground for an empty basin");
        c.ground = b;
    }
    if (host.has("mask")) {
        if (host.type("mask") & FTN_TYPE_STRING)
            c.mask = host.string("mask");
        else if (host.type("mask") & FTN_TYPE_MAP)
            c.mask = r.round("mask");
        else
            c.mask = r.region("mask");
    }

    c.damping_rate = r.number("damping_rate");
    if (c.damping_rate < 0) r.fail("damping_rate", "must be >= 0 (1/s)");
    if (host.has("damping")) {
        if (host.has("damping_rate") && c.damping_rate != 0)
            r.fail("damping", "and 'damping_rate' are both given: keep 'damping_rate' (1/s) alone");
        double tau = r.number("damping");
        if (tau < 0 || tau >= 1) r.fail("damping", "must be in [0, 1): it is the fraction lost per step");
        if (!(dt > 0)) r.fail("damping", "needs the scene's dt to convert to a rate (got dt = " + std::to_string(dt) + ")");
        c.damping_rate = -std::log1p(-tau) / dt;
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "'damping: %g' is a fraction lost per step, so its effect depends on dt; at this scene's "
                      "dt = %g s it is 'damping_rate: %.6g' (1/s), which decays the same at any dt: use that",
                      tau, dt, c.damping_rate);
        std::string loc = host.where("damping");
        host.warn((loc.empty() ? "" : loc + ": ") + "wave '" + name + "': " + buf);
    }
    c.impact_radius = r.number("impact.radius");
    if (!(c.impact_radius > 0)) r.fail("impact.radius", "must be > 0 m");

    if (host.has("drain.region")) {
        bool rate = host.has("drain.rate"), level = host.has("drain.level");
        if (rate == level) r.fail("drain", "needs exactly one of 'rate' (m/s) or 'level' (m) with its 'region'");
        DrainParams d{r.region("drain.region"), std::nullopt, std::nullopt};
        if (rate) {
            d.rate = r.number("drain.rate");
            if (*d.rate < 0) r.fail("drain.rate", "must be >= 0 m/s");
        } else {
            d.level = r.number("drain.level");
        }
        c.drain = std::move(d);
    } else if (host.has("drain.rate") || host.has("drain.level")) {
        r.fail("drain", "has a rate or level but no 'region'");
    }

    c.splash_threshold = r.number("splash.threshold");
    if (c.splash_threshold < 0) r.fail("splash.threshold", "must be >= 0 m/s");
    c.splash_particle_mass = r.number("splash.particle_mass");
    if (!(c.splash_particle_mass > 0)) r.fail("splash.particle_mass", "must be > 0 kg");
    c.overflow_particle_mass = r.number("overflow.particle_mass");
    if (!(c.overflow_particle_mass > 0)) r.fail("overflow.particle_mass", "must be > 0 kg");
    c.discharge_coefficient = r.number("overflow.discharge_coefficient");
    if (!(c.discharge_coefficient > 0)) r.fail("overflow.discharge_coefficient", "must be > 0");
    c.density = r.number("density");
    if (!(c.density > 0)) r.fail("density", "must be > 0 kg/m^3");
    return c;
}

}  // namespace fountain::wave
