#include "wave_module.hpp"

#include "footprint.hpp"

#include <fountain/random.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace fountain::wave {
namespace {

constexpr uint64_t kSplashStream = 0x5741564553504C41ull;  // "WAVESPLA"

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

}  // namespace

sdk::ModuleInfo WaveModule::info() {
    sdk::ModuleInfo m;
    m.id = "org.fountain.wave";
    m.type = "wave";
    m.version = {1, 0, 0};
    m.kind = FTN_MODULE_FIELD;
    m.doc = "Kass-Miller implicit heightfield (linearised shallow water) for basins and channels; masked walls, "
            "drain, absorbs particles that fall in, sheds splashes and overflow.";
    m.params = wave_parameters();
    m.ports = {
        {"impact", FTN_PORT_ENTRY, "surface,spray",
         "particles below the water surface of their node are absorbed: volume m/rho added, momentum starts a wave"},
        {"splash", FTN_PORT_EXIT, "spray", "drops where the surface rises faster than splash.threshold"},
        {"overflow", FTN_PORT_EXIT, "surface", "water above the rim next to a surface module's mesh"},
    };
    return m;
}

WaveModule::WaveModule(const sdk::Host& host, const ftn_create_info& info)
    : host_(host), name_(info.instance_name ? info.instance_name : "wave"), seed_(info.seed) {
    const double* g = info.gravity;
    double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (!(g[2] < 0) || std::hypot(g[0], g[1]) > 1e-12 * gn)
        throw sdk::Error("wave '" + name_ + "': gravity must point along -z (got [" + fmt(g[0]) + ", " + fmt(g[1]) +
                         ", " + fmt(g[2]) + "]): the heightfield's heights are along +z");
    config_ = read_config(host_, name_);
    build_solver(info);
    find_spills(info);
    heightfield_api_.struct_size = sizeof heightfield_api_;
    heightfield_api_.get = [](void* instance, ftn_heightfield* out) {
        const WaveModule& w = *static_cast<WaveModule*>(instance);
        const Grid& gr = w.solver_->grid();
        ftn_heightfield hf{};
        hf.struct_size = sizeof hf;
        hf.nx = static_cast<uint32_t>(gr.nx);
        hf.ny = static_cast<uint32_t>(gr.ny);
        hf.origin[0] = gr.ox;
        hf.origin[1] = gr.oy;
        hf.dx = gr.dx;
        hf.dy = gr.dy;
        hf.height = w.solver_->height();
        hf.ground = w.solver_->ground();
        hf.mask = w.solver_->mask();
        hf.level = w.config_.level;
        std::memcpy(out, &hf, out->struct_size && out->struct_size < sizeof hf ? out->struct_size : sizeof hf);
        return FTN_OK;
    };
    heightfield_api_.set_height = [](void* instance, const double* h, size_t n, char* err, size_t err_size) {
        return sdk::detail::guarded(err, err_size, [&] { static_cast<WaveModule*>(instance)->set_height(h, n); });
    };
}

ftn_mesh WaveModule::mesh(const std::string& key, const std::string& geometry) const {
    try {
        return host_.geometry(geometry);
    } catch (const sdk::Error& e) {
        std::string loc = host_.where(key);
        throw sdk::Error((loc.empty() ? "" : loc + ": ") + "wave '" + name_ + "': '" + key + "' names an " +
                         e.what() + " (not in the scene's geometry list)");
    }
}

void WaveModule::build_solver(const ftn_create_info& info) {
    const Grid& grid = config_.grid;
    const size_t n = grid.cells();
    std::vector<double> ground(n);
    std::vector<uint8_t> mask(n, 1);
    if (const double* flat = std::get_if<double>(&config_.ground)) {
        std::fill(ground.begin(), ground.end(), *flat);
    } else {
        const std::string& geo = std::get<std::string>(config_.ground);
        ground = top_heights(grid, mesh("ground", geo));
        // Nodes the ground mesh does not lie under hold no water.
        double lowest = std::numeric_limits<double>::infinity();
        for (double z : ground)
            if (!std::isnan(z)) lowest = std::min(lowest, z);
        if (!std::isfinite(lowest))
            throw sdk::Error(host_.where("ground") + ": wave '" + name_ + "': ground geometry '" + geo +
                             "' lies under no node of the grid (check origin, size and the mesh's position)");
        for (size_t c = 0; c < n; ++c)
            if (std::isnan(ground[c])) ground[c] = lowest, mask[c] = 0;
    }
    if (const Region* poly = std::get_if<Region>(&config_.mask)) {
        for (size_t j = 0; j < grid.ny; ++j)
            for (size_t i = 0; i < grid.nx; ++i)
                if (!poly->contains(grid.x(i), grid.y(j))) mask[grid.index(i, j)] = 0;
    } else if (const std::string* geo = std::get_if<std::string>(&config_.mask)) {
        std::vector<double> foot = top_heights(grid, mesh("mask", *geo));
        for (size_t c = 0; c < n; ++c)
            if (std::isnan(foot[c])) mask[c] = 0;
    }
    if (std::none_of(mask.begin(), mask.end(), [](uint8_t m) { return m != 0; }))
        throw sdk::Error(host_.where("mask") + ": wave '" + name_ + "': the mask leaves no node of the grid for water");
    if (config_.drain) {
        for (size_t j = 0; j < grid.ny; ++j)
            for (size_t i = 0; i < grid.nx; ++i)
                if (mask[grid.index(i, j)] && config_.drain->region.contains(grid.x(i), grid.y(j)))
                    drain_nodes_.push_back(grid.index(i, j));
        if (drain_nodes_.empty())
            host_.warn("wave '" + name_ + "': the drain region covers no wet-able node; it drains nothing");
    }
    solver_ = std::make_unique<Solver>(grid, std::move(ground), std::move(mask), -info.gravity[2], config_.level);
    initial_mass_ = config_.density * solver_->volume();
}

void WaveModule::find_spills(const ftn_create_info& info) {
    const Grid& g = config_.grid;
    const uint8_t* mask = solver_->mask();
    std::vector<ftn_mesh> meshes;
    for (uint32_t k = 0; k < info.handover_geometry_count; ++k)
        meshes.push_back(mesh("overflow", info.handover_geometries[k]));
    if (meshes.empty()) return;
    for (size_t j = 0; j < g.ny; ++j)
        for (size_t i = 0; i < g.nx; ++i) {
            if (!mask[g.index(i, j)]) continue;
            // Outside neighbours in a fixed order: -x, +x, -y, +y.
            const long di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
            for (int k = 0; k < 4; ++k) {
                long a = static_cast<long>(i) + di[k], b = static_cast<long>(j) + dj[k];
                if (a >= 0 && b >= 0 && a < static_cast<long>(g.nx) && b < static_cast<long>(g.ny) &&
                    mask[g.index(a, b)])
                    continue;  // inside the mask: water flows there by itself
                double x = g.ox + a * g.dx, y = g.oy + b * g.dy, rim = std::numeric_limits<double>::quiet_NaN();
                for (const ftn_mesh& m : meshes) {
                    double z = top_height_at(m, x, y);
                    if (!std::isnan(z) && !(z <= rim)) rim = z;
                }
                if (!std::isnan(rim)) {
                    spills_.push_back({g.index(i, j), x, y, rim});
                    break;
                }
            }
        }
}

void WaveModule::set_height(const double* h, size_t n) {
    const Grid& g = config_.grid;
    if (n != g.cells())
        throw sdk::Error("wave '" + name_ + "': set_height needs " + std::to_string(g.ny) + " x " +
                         std::to_string(g.nx) + " = " + std::to_string(g.cells()) + " heights, got " +
                         std::to_string(n));
    for (size_t c = 0; c < n; ++c) {
        if (!solver_->mask()[c]) continue;
        if (!std::isfinite(h[c]) || h[c] < solver_->ground()[c])
            throw sdk::Error("wave '" + name_ + "': set_height: node (i=" + std::to_string(c % g.nx) +
                             ", j=" + std::to_string(c / g.nx) + ") height " + fmt(h[c]) +
                             (std::isfinite(h[c]) ? " is below the ground " + fmt(solver_->ground()[c]) +
                                                        " (negative depth)"
                                                  : " is not a finite number"));
    }
    solver_->set_surface(h);
    initial_mass_ = config_.density * solver_->volume() - (absorbed_ - drained_ - splashed_ - overflowed_);
}

// The implicit solve conserves volume only to rounding (about 1e-16 of the
// pool per step, which over thousands of steps rivals the ledger's 1e-9 of
// the emitted mass). Spread the difference to the counted mass evenly over
// the wet nodes, so the grid always holds exactly what the ledger says.
void WaveModule::correct_drift() {
    // The drift grows by ~1e-16 per step: every 64 steps is plenty, and keeps
    // the two extra passes over the grid out of most steps.
    if (++steps_ % 64 != 0) return;
    const double area = config_.grid.cell_area(), rho = config_.density;
    double diff = held_mass() / rho - solver_->volume();
    if (diff == 0) return;
    const size_t n = config_.grid.cells();
    size_t wet = 0;
    for (size_t c = 0; c < n; ++c) wet += solver_->depth(c) > 0;
    if (wet == 0) return;
    const double dh = diff / (static_cast<double>(wet) * area);
    for (size_t c = 0; c < n; ++c)
        if (solver_->depth(c) > 0) solver_->add_depth(c, dh);
}

void WaveModule::step(const ftn_step_info& info) {
    solver_->step(info.dt, config_.damping);
    drain(info.dt);
    splash(info);
    overflow();
    correct_drift();
}

// Impact model (docs/wave.md): the particle's volume m/rho joins the node's
// water at both time levels (exact mass), and its vertical momentum m v_z
// sets the water column under it in motion: the column of area A and
// effective depth L = min(d, max(dx, dy)) gets the surface velocity
// w = m v_z / (rho A L), limited so the dip stays within half the depth;
// the same volume rate rises at the wet neighbours, so the impulse moves
// no water by itself and starts a ring wave.
void WaveModule::absorb(size_t node, double mass, const double* velocity, double dt) {
    const Grid& g = config_.grid;
    const double rho = config_.density, area = g.cell_area();
    solver_->add_depth(node, mass / (rho * area));
    absorbed_ += mass;
    double d = solver_->depth(node);
    if (!(d > 0) || !(velocity[2] < 0)) return;
    double L = std::min(d, std::max(g.dx, g.dy));
    double dip = std::max(mass * velocity[2] / (rho * area * L) * dt, -0.5 * d);
    size_t i = node % g.nx, j = node / g.nx, nb[4], k = 0;
    if (i > 0) nb[k++] = node - 1;
    if (i + 1 < g.nx) nb[k++] = node + 1;
    if (j > 0) nb[k++] = node - g.nx;
    if (j + 1 < g.ny) nb[k++] = node + g.nx;
    size_t wet = 0;
    for (size_t a = 0; a < k; ++a) nb[wet] = nb[a], wet += solver_->depth(nb[a]) > 0;
    if (wet == 0) return;
    solver_->add_motion(node, dip);
    for (size_t a = 0; a < wet; ++a) solver_->add_motion(nb[a], -dip / static_cast<double>(wet));
}

size_t WaveModule::claim(const ftn_claim_info& info, sdk::Particles& p, uint32_t* claims) {
    const Grid& g = config_.grid;
    const double* pos = p.position();
    size_t taken = 0;
    for (size_t k = 0; k < p.size(); ++k) {
        auto node = g.cell_at(pos[3 * k], pos[3 * k + 1]);
        if (!node || !solver_->mask()[*node] || !(pos[3 * k + 2] < solver_->height()[*node])) continue;
        claims[k] = 1;
        ++taken;
        absorb(*node, p.mass()[k], p.velocity() + 3 * k, info.dt);
    }
    return taken;
}

// Rate: depth rate * dt leaves each drain node (never more than it holds).
// Level: what stands above the level leaves. Both time levels change alike.
void WaveModule::drain(double dt) {
    if (!config_.drain) return;
    const DrainConfig& d = *config_.drain;
    double removed = 0;
    for (size_t c : drain_nodes_) {
        double depth = solver_->depth(c);
        double take = d.rate ? std::min(*d.rate * dt, depth)
                             : std::clamp(solver_->height()[c] - *d.level, 0.0, depth);
        if (take > 0) {
            solver_->add_depth(c, -take);
            removed += take;
        }
    }
    drained_ += removed * config_.grid.cell_area() * config_.density;
}

bool WaveModule::hand_over(uint32_t port, const std::vector<double>& pos, const std::vector<double>& vel,
                           const std::vector<double>& mass, const char* what) {
    ftn_status s = host_.spawn(port, mass.size(), pos.data(), vel.data(), mass.data());
    if (s == FTN_NOT_CONNECTED) return false;  // nobody takes it: the water stays
    if (s != FTN_OK)
        throw sdk::Error("wave '" + name_ + "': the host refused " + std::to_string(mass.size()) + " " + what +
                         " particles (status " + std::to_string(static_cast<int>(s)) + ")");
    return true;
}

// A node whose surface rises faster than the threshold sheds one drop of
// particle_mass per step (if it holds that much), from a random point of
// its cell at the surface, going up with the surface speed w and a random
// sideways part of 0.2 w (counter-based RNG: seed, node, step).
void WaveModule::splash(const ftn_step_info& info) {
    if (!host_.port_connected(kSplash)) return;
    const Grid& g = config_.grid;
    const double* h = solver_->height();
    const double* hp = solver_->height_prev();
    const double m = config_.splash_particle_mass, area = g.cell_area(), rho = config_.density;
    const double rise = config_.splash_threshold * info.dt;
    std::vector<std::vector<size_t>> rows(g.ny);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, g.ny, 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t j = r.begin(); j != r.end(); ++j)
            for (size_t c = j * g.nx, e = c + g.nx; c < e; ++c)
                if (h[c] - hp[c] > rise && solver_->depth(c) * area * rho >= m) rows[j].push_back(c);
    });
    std::vector<size_t> nodes;
    for (const auto& r : rows) nodes.insert(nodes.end(), r.begin(), r.end());
    if (nodes.empty()) return;
    std::vector<double> pos(3 * nodes.size()), vel(3 * nodes.size()), mass(nodes.size(), m);
    for (size_t k = 0; k < nodes.size(); ++k) {
        size_t c = nodes[k];
        auto u = [&](uint64_t key) { return ftn_random_uniform(seed_ ^ info.seed, kSplashStream, c, info.step, key); };
        auto n = [&](uint64_t key) { return ftn_random_normal(seed_ ^ info.seed, kSplashStream, c, info.step, key); };
        double w = (h[c] - hp[c]) / info.dt;
        pos[3 * k] = g.x(c % g.nx) + (u(0) - 0.5) * g.dx;
        pos[3 * k + 1] = g.y(c / g.nx) + (u(1) - 0.5) * g.dy;
        pos[3 * k + 2] = h[c];
        vel[3 * k] = 0.2 * w * n(2);
        vel[3 * k + 1] = 0.2 * w * n(4);
        vel[3 * k + 2] = w;
    }
    if (!hand_over(kSplash, pos, vel, mass, "splash")) return;
    for (size_t c : nodes) solver_->add_depth(c, -m / (rho * area));
    splashed_ += m * static_cast<double>(nodes.size());
}

// Water above a spill node's rim leaves as one particle per node and step,
// placed on the surface module's mesh at the outside neighbour, at rest;
// less than overflow.particle_mass waits until more has gathered.
void WaveModule::overflow() {
    if (spills_.empty() || !host_.port_connected(kOverflow)) return;
    const double area = config_.grid.cell_area(), rho = config_.density;
    std::vector<double> pos, vel, mass;
    std::vector<std::pair<size_t, double>> taken;
    for (const Spill& s : spills_) {
        double vol = std::min(solver_->height()[s.node] - s.rim, solver_->depth(s.node)) * area;
        if (!(vol * rho >= config_.overflow_particle_mass)) continue;
        pos.insert(pos.end(), {s.x, s.y, s.rim});
        vel.insert(vel.end(), {0.0, 0.0, 0.0});
        mass.push_back(vol * rho);
        taken.emplace_back(s.node, vol / area);
    }
    if (taken.empty() || !hand_over(kOverflow, pos, vel, mass, "overflow")) return;
    for (const auto& [c, dh] : taken) solver_->add_depth(c, -dh);
    for (double m : mass) overflowed_ += m;
}

ftn_field_mass WaveModule::field_mass() const {
    ftn_field_mass m{};
    m.struct_size = sizeof m;
    m.held = held_mass();
    m.drained = drained_;
    return m;
}

const void* WaveModule::capability(const char* id) {
    if (id && std::strcmp(id, FTN_CAP_HEIGHTFIELD) == 0) return &heightfield_api_;
    return nullptr;
}

void WaveModule::save_state(sdk::StateWriter& w) const {
    const size_t n = solver_->grid().cells();
    w.array(solver_->height(), n);
    w.array(solver_->height_prev(), n);
    w.value(solver_->refilled());
    for (double v : {absorbed_, drained_, splashed_, overflowed_, initial_mass_}) w.value(v);
    w.value(steps_);
}

void WaveModule::load_state(sdk::StateReader& r) {
    const size_t n = solver_->grid().cells();
    std::vector<double> h(n), hp(n);
    r.array(h.data(), n, "the water surface");
    r.array(hp.data(), n, "the water surface's previous level");
    const uint64_t refilled = r.value<uint64_t>();
    double v[5];
    for (double& x : v) x = r.value<double>();
    const uint64_t steps = r.value<uint64_t>();
    solver_->restore(h.data(), hp.data(), refilled);
    absorbed_ = v[0], drained_ = v[1], splashed_ = v[2], overflowed_ = v[3], initial_mass_ = v[4];
    steps_ = steps;
}

}  // namespace fountain::wave
