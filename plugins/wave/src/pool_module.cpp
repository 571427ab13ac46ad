#include "pool_module.hpp"

#include "footprint.hpp"
#include "format.hpp"

#include <fountain/random.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

namespace fountain::wave {
namespace {

constexpr uint64_t kSplashStream = 0x5741564553504C41ull;  // "WAVESPLA"

}  // namespace

sdk::ModuleInfo PoolModule::info() {
    sdk::ModuleInfo m;
    m.id = "org.fountain.wave";
    m.type = "wave";
    m.version = {1, 0, 0};
    m.kind = FTN_MODULE_FIELD;
    m.doc = "Kass-Miller implicit heightfield (linearised shallow water) for basins and channels; masked walls, "
            "drain, absorbs particles that fall in, sheds splashes and overflow.";
    m.params = schema();
    m.ports = {
        {"impact", FTN_PORT_ENTRY, FTN_CAP_FILM "," FTN_CAP_DROPS,
         "particles that enter the water through its surface from above are absorbed: volume m/rho and the "
         "vertical momentum spread over impact.radius"},
        {"splash", FTN_PORT_EXIT, FTN_CAP_DROPS,
         "drops where the rising surface decelerates faster than gravity, paid from the water's kinetic energy"},
        {"overflow", FTN_PORT_EXIT, FTN_CAP_FILM,
         "a weir's sheet over the rim of a surface module's mesh next to the mask: q = C_d (2/3) sqrt(2 g) h^(3/2)"},
    };
    m.capabilities = {FTN_CAP_HEIGHTFIELD};
    return m;
}

PoolModule::PoolModule(const sdk::Host& host, const ftn_create_info& info)
    : host_(host), name_(info.instance_name ? info.instance_name : "wave"), seed_(info.seed) {
    const double* g = info.gravity;
    double gn = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (!(g[2] < 0) || std::hypot(g[0], g[1]) > 1e-12 * gn)
        throw sdk::Error("wave '" + name_ + "': gravity must point along -z (got [" + fmt(g[0]) + ", " + fmt(g[1]) +
                         ", " + fmt(g[2]) + "]): the heightfield's heights are along +z");
    gravity_ = -g[2];
    params_ = read(host_, name_, info.dt);
    build_solver(info);
    if (solver_->datum() != 0)  // the ground as z's for the heightfield capability (it does not change)
        for (size_t c = 0; c < params_.grid.cells(); ++c)
            shown_ground_.push_back(solver_->ground()[c] + solver_->datum());
    find_low_ground();
    find_spills(info);
    heightfield_api_.struct_size = sizeof heightfield_api_;
    heightfield_api_.get = [](void* instance, ftn_heightfield* out) {
        const PoolModule& w = *static_cast<PoolModule*>(instance);
        const Grid& gr = w.solver_->grid();
        ftn_heightfield hf{};
        hf.struct_size = sizeof hf;
        hf.nx = static_cast<uint32_t>(gr.nx);
        hf.ny = static_cast<uint32_t>(gr.ny);
        hf.origin[0] = gr.ox;
        hf.origin[1] = gr.oy;
        hf.dx = gr.dx;
        hf.dy = gr.dy;
        const Solver& sv = *w.solver_;
        hf.height = sv.height();
        hf.ground = sv.ground();
        if (sv.datum() != 0) {  // the solver's heights above its datum, as z's
            w.shown_height_.resize(gr.cells());
            for (size_t c = 0; c < gr.cells(); ++c) w.shown_height_[c] = sv.height()[c] + sv.datum();
            hf.height = w.shown_height_.data();
            hf.ground = w.shown_ground_.data();
        }
        hf.mask = w.solver_->mask();
        hf.level = w.params_.level;
        return sdk::hand_out(hf, out);
    };
    heightfield_api_.set_height = [](void* instance, const double* h, size_t n, char* err, size_t err_size) {
        return sdk::detail::guarded(err, err_size, [&] { static_cast<PoolModule*>(instance)->set_height(h, n); });
    };
    heightfield_api_.withdraw = [](void* instance, double mass, double* taken, char* err, size_t err_size) {
        return sdk::detail::guarded(err, err_size, [&] { *taken = static_cast<PoolModule*>(instance)->withdraw(mass); });
    };
}

ftn_mesh PoolModule::mesh(const std::string& key, const std::string& geometry) const {
    try {
        return host_.geometry(geometry);
    } catch (const sdk::Error& e) {
        std::string loc = host_.where(key);
        throw sdk::Error((loc.empty() ? "" : loc + ": ") + "wave '" + name_ + "': '" + key + "' names an " +
                         e.what() + " (not in the scene's geometry list)");
    }
}

void PoolModule::build_solver(const ftn_create_info& info) {
    const Grid& grid = params_.grid;
    const size_t n = grid.cells();
    std::vector<double> ground(n);
    std::vector<uint8_t> mask(n, 1);
    if (const double* flat = std::get_if<double>(&params_.ground)) {
        std::fill(ground.begin(), ground.end(), *flat);
    } else {
        const std::string& geo = std::get<std::string>(params_.ground);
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
    if (const Region* poly = std::get_if<Region>(&params_.mask)) {
        for (size_t j = 0; j < grid.ny; ++j)
            for (size_t i = 0; i < grid.nx; ++i)
                if (!poly->contains(grid.x(i), grid.y(j))) mask[grid.index(i, j)] = 0;
    } else if (const std::string* geo = std::get_if<std::string>(&params_.mask)) {
        std::vector<double> foot = top_heights(grid, mesh("mask", *geo));
        for (size_t c = 0; c < n; ++c)
            if (std::isnan(foot[c])) mask[c] = 0;
    }
    if (std::none_of(mask.begin(), mask.end(), [](uint8_t m) { return m != 0; }))
        throw sdk::Error(host_.where("mask") + ": wave '" + name_ + "': the mask leaves no node of the grid for water");
    if (params_.drain) {
        for (size_t j = 0; j < grid.ny; ++j)
            for (size_t i = 0; i < grid.nx; ++i)
                if (mask[grid.index(i, j)] && params_.drain->region.contains(grid.x(i), grid.y(j)))
                    drain_nodes_.push_back(grid.index(i, j));
        if (drain_nodes_.empty())
            host_.warn("wave '" + name_ + "': the drain region covers no wet-able node; it drains nothing");
    }
    solver_ = std::make_unique<Solver>(grid, std::move(ground), std::move(mask), -info.gravity[2], params_.level);
}

// The lowest ground of each wet node and its wet neighbours: a particle on
// a sloping floor lies up to half a cell's rise below its node's ground and
// is still in the water; only one below this is under the pool.
void PoolModule::find_low_ground() {
    const Grid& g = params_.grid;
    const double* b = solver_->ground();
    const uint8_t* m = solver_->mask();
    low_ground_.assign(b, b + g.cells());
    for (size_t j = 0; j < g.ny; ++j)
        for (size_t i = 0; i < g.nx; ++i) {
            const size_t c = g.index(i, j);
            if (!m[c]) continue;
            for (size_t jj = j > 0 ? j - 1 : 0; jj <= std::min(j + 1, g.ny - 1); ++jj)
                for (size_t ii = i > 0 ? i - 1 : 0; ii <= std::min(i + 1, g.nx - 1); ++ii)
                    if (m[g.index(ii, jj)]) low_ground_[c] = std::min(low_ground_[c], b[g.index(ii, jj)]);
        }
}

void PoolModule::set_height(const double* h, size_t n) {
    const Grid& g = params_.grid;
    if (n != g.cells())
        throw sdk::Error("wave '" + name_ + "': set_height needs " + std::to_string(g.ny) + " x " +
                         std::to_string(g.nx) + " = " + std::to_string(g.cells()) + " heights, got " +
                         std::to_string(n));
    for (size_t c = 0; c < n; ++c) {
        if (!solver_->mask()[c]) continue;
        // Compared as the solver stores them (above its datum).
        if (!std::isfinite(h[c]) || solver_->above_datum(h[c]) < solver_->ground()[c])
            throw sdk::Error("wave '" + name_ + "': set_height: node (i=" + std::to_string(c % g.nx) +
                             ", j=" + std::to_string(c / g.nx) + ") height " + fmt(h[c]) +
                             (std::isfinite(h[c]) ? " is below the ground " +
                                                        fmt(solver_->ground()[c] + solver_->datum()) +
                                                        " (negative depth)"
                                                  : " is not a finite number"));
    }
    solver_->set_surface(h);
}

// The wet nodes' surface drops evenly (a pump's intake draws a basin down
// without a wave); a node shallower than the drop gives what it has, the
// rest is spread over the nodes still wet. The mass returned is rho times
// the exact change of the heights: what volume() lost, not what was asked.
double PoolModule::withdraw(double mass) {
    if (!std::isfinite(mass) || mass < 0)
        throw sdk::Error("wave '" + name_ + "': withdraw: mass " + fmt(mass) + " kg is not a finite mass >= 0");
    const double area = params_.grid.cell_area(), rho = params_.density;
    const size_t n = params_.grid.cells();
    double left = mass / (rho * area);  // the sum of depths still to remove (m)
    RunningSum removed;  // of the height changes
    for (int round = 0; round < 64 && left > 0; ++round) {
        size_t wet = 0;
        for (size_t c = 0; c < n; ++c)
            if (solver_->depth(c) > 0) ++wet;
        if (wet == 0) break;
        const double drop = left / double(wet);
        for (size_t c = 0; c < n; ++c) {
            const double d = solver_->depth(c);
            if (!(d > 0)) continue;
            const double h0 = solver_->height()[c];
            solver_->add_depth(c, -std::min(drop, d));
            const double dh = h0 - solver_->height()[c];  // exact: what the volume count loses here
            removed.add(dh);
            left -= dh;
        }
        if (left <= 1e-15 * mass / (rho * area)) break;  // rounding only
    }
    return removed.value() * rho * area;
}

void PoolModule::step(const ftn_step_info& info) {
    solver_->step(info.dt, params_.damping_rate);
    drain(info.dt);
    splash(info);
    overflow(info);
}

// Rate: depth rate * dt leaves each drain node (never more than it holds).
// Level: what stands above the level leaves. Both time levels change alike.
void PoolModule::drain(double dt) {
    if (!params_.drain) return;
    const DrainParams& d = *params_.drain;
    double removed = 0;
    const double level = d.level ? solver_->above_datum(*d.level) : 0.0;
    for (size_t c : drain_nodes_) {
        double depth = solver_->depth(c);
        double take = d.rate ? std::min(*d.rate * dt, depth)
                             : std::clamp(solver_->height()[c] - level, 0.0, depth);
        if (take > 0) {
            solver_->add_depth(c, -take);
            removed += take;
        }
    }
    drained_.add(removed * params_.grid.cell_area() * params_.density);
}

bool PoolModule::hand_over(uint32_t port, const std::vector<double>& pos, const std::vector<double>& vel,
                           const std::vector<double>& mass, const char* what) {
    ftn_status s = host_.spawn(port, mass.size(), pos.data(), vel.data(), mass.data());
    if (s == FTN_NOT_CONNECTED) return false;  // nobody takes it: the water stays
    if (s != FTN_OK)
        throw sdk::Error("wave '" + name_ + "': the host refused " + std::to_string(mass.size()) + " " + what +
                         " particles " +
                         (s == FTN_OUT_OF_MEMORY
                              ? "(more particles than this machine's memory holds: is the pool's level far above "
                                "its rims, or a particle mass too small?)"
                              : "(status " + std::to_string(static_cast<int>(s)) + ")"));
    return true;
}

// Splash (docs/wave.md, "splash"). A parcel of the surface leaves as a drop
// where the surface rises (w > 0) and decelerates faster than gravity (the
// heightfield's own law a = g div(d grad h) gives a < -g): in free flight
// the parcel outruns the surface. It must also rise fast enough for its
// ballistic height w^2 / 2g to clear its own diameter 2r (r from
// splash.particle_mass), and at least splash.threshold. The drop leaves from
// the surface with the water's velocity there (u_x, u_y, w). Its kinetic
// energy, and the m g delta / 2 by which its height exceeds that of the
// layer it is taken from, come out of the kinetic energy of the node's face
// flows (scaled down alike), so the field loses at least the drop's
// mechanical energy; a node whose flows hold less sheds nothing.
void PoolModule::splash(const ftn_step_info& info) {
    if (!host_.port_connected(kSplash)) return;
    const Grid& g = params_.grid;
    const double* h = solver_->height();
    const double* hp = solver_->height_prev();
    const float* qx = solver_->flow_x();
    const float* qy = solver_->flow_y();
    const uint8_t* mk = solver_->mask();
    const double m = params_.splash_particle_mass, area = g.cell_area(), rho = params_.density, grav = gravity_;
    const double delta = m / (rho * area);  // depth one drop takes
    const double radius = std::cbrt(3 * m / (4 * M_PI * rho));
    const double rise = std::max(params_.splash_threshold, std::sqrt(4 * grav * radius)) * info.dt;
    // The node's faces: flow, x or y, and the node on the other side.
    struct Face {
        size_t index, other;
        bool x;
    };
    auto faces = [&](size_t c, Face f[4]) {
        size_t k = 0, i = c % g.nx, j = c / g.nx;
        if (i + 1 < g.nx && mk[c + 1]) f[k++] = {c, c + 1, true};
        if (i > 0 && mk[c - 1]) f[k++] = {c - 1, c - 1, true};
        if (j + 1 < g.ny && mk[c + g.nx]) f[k++] = {c, c + g.nx, false};
        if (j > 0 && mk[c - g.nx]) f[k++] = {c - g.nx, c - g.nx, false};
        return k;
    };
    auto decelerates = [&](size_t c) {
        Face f[4];
        double a = 0;
        for (size_t k = 0, n = faces(c, f); k < n; ++k) {
            const double d = 0.5 * (solver_->depth(c) + solver_->depth(f[k].other)), s = f[k].x ? g.dx : g.dy;
            a += grav * d * (h[f[k].other] - h[c]) / (s * s);
        }
        return a < -grav;
    };
    std::vector<std::vector<size_t>> rows(g.ny);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, g.ny, 16), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t j = r.begin(); j != r.end(); ++j)
            for (size_t c = j * g.nx, e = c + g.nx; c < e; ++c)
                if (h[c] - hp[c] > rise && solver_->depth(c) >= delta && decelerates(c)) rows[j].push_back(c);
    });
    std::vector<size_t> nodes;
    for (const auto& r : rows) nodes.insert(nodes.end(), r.begin(), r.end());
    if (nodes.empty()) return;
    // In index order, on an overlay of the flows and depths changed so far;
    // applied only once the host has taken the drops.
    std::map<size_t, double> fx, fy, taken;
    auto flow = [&](const Face& f) {
        auto& over = f.x ? fx : fy;
        auto it = over.find(f.index);
        return it != over.end() ? it->second : (f.x ? qx : qy)[f.index];
    };
    auto depth = [&](size_t c) { return solver_->depth(c) - (taken.count(c) ? delta : 0.0); };
    std::vector<double> pos, vel;
    std::vector<size_t> shed;
    for (size_t c : nodes) {
        Face f[4];
        const size_t n = faces(c, f);
        double before = 0, after = 0, ux = 0, uy = 0;  // sum Q^2 / d before and after the drop leaves
        for (size_t k = 0; k < n; ++k) {
            const double q = flow(f[k]), d = 0.5 * (depth(c) + depth(f[k].other)), d1 = d - 0.5 * delta;
            if (!(d1 > 0) || q == 0) continue;
            before += q * q / d;
            after += q * q / d1;
            (f[k].x ? ux : uy) += 0.5 * q / d;  // the node's velocity: the mean of its two faces'
        }
        const double w = (h[c] - hp[c]) / info.dt;
        const double need = 0.5 * m * (ux * ux + uy * uy + w * w) + 0.5 * m * grav * delta;
        const double s2 = (0.5 * rho * area * before - need) / (0.5 * rho * area * after);
        if (!(s2 >= 0)) continue;  // the flows hold less than the drop would carry
        const double scale = std::sqrt(s2);
        for (size_t k = 0; k < n; ++k) (f[k].x ? fx : fy)[f[k].index] = flow(f[k]) * scale;
        taken[c] = delta;
        shed.push_back(c);
        auto u = [&](uint64_t key) { return ftn_random_uniform(seed_ ^ info.seed, kSplashStream, c, info.step, key); };
        pos.insert(pos.end(),
                   {g.x(c % g.nx) + (u(0) - 0.5) * g.dx, g.y(c / g.nx) + (u(1) - 0.5) * g.dy, h[c] + solver_->datum()});
        vel.insert(vel.end(), {ux, uy, w});
    }
    if (shed.empty()) return;
    std::vector<double> mass(shed.size(), m);
    if (!hand_over(kSplash, pos, vel, mass, "splash")) return;
    for (const auto& [c, q] : fx) solver_->set_flow_x(c, q);
    for (const auto& [c, q] : fy) solver_->set_flow_y(c, q);
    for (size_t c : shed) solver_->add_depth(c, -delta);
    splashed_ += m * static_cast<double>(shed.size());
}

// held: the grid's water, rho times its volume; the ledger takes it relative
// to the start, so the solver's own conservation is what closes it.
ftn_field_mass PoolModule::field_mass() const {
    ftn_field_mass m{};
    m.struct_size = sizeof m;
    m.held = params_.density * solver_->volume();
    m.drained = drained_.value();
    return m;
}

const void* PoolModule::capability(const char* id) {
    if (id && std::strcmp(id, FTN_CAP_HEIGHTFIELD) == 0) return &heightfield_api_;
    return nullptr;
}

void PoolModule::save_state(sdk::StateWriter& w) const {
    const size_t n = solver_->grid().cells();
    w.array(solver_->height(), n);
    w.array(solver_->height_prev(), n);
    // The flows as doubles, as before they were stored as floats (exact).
    for (const float* q : {solver_->flow_x(), solver_->flow_y()}) {
        std::vector<double> d(q, q + n);
        w.array(d.data(), n);
    }
    w.value(solver_->limited());
    for (double v : {absorbed_, drained_.sum, splashed_, overflowed_}) w.value(v);
    w.array(owed_.data(), owed_.size());
    w.array(sent_.data(), sent_.size());
    w.value(solver_->datum());  // the heights above are above it (appended: older files hold z's)
    w.value(drained_.carry);    // appended with it
}

void PoolModule::load_state(sdk::StateReader& r) {
    const size_t n = solver_->grid().cells();
    std::vector<double> h(n), hp(n), qx(n), qy(n);
    r.array(h.data(), n, "the water surface");
    r.array(hp.data(), n, "the water surface's previous level");
    r.array(qx.data(), n, "the water's flow along x");
    r.array(qy.data(), n, "the water's flow along y");
    const uint64_t limited = r.value<uint64_t>();
    double v[4];
    for (double& x : v) x = r.value<double>();
    r.array(owed_.data(), owed_.size(), "the overflow's mass on its way over the rims");
    r.array(sent_.data(), sent_.size(), "the overflow's particle counts per rim face");
    // A state saved before the datum holds the heights as z's (and no
    // carry of the drained sum).
    const bool appended = r.left() >= 2 * sizeof(double);
    const double saved_datum = appended ? r.value<double>() : 0.0;
    const double drained_carry = appended ? r.value<double>() : 0.0;
    if (saved_datum != solver_->datum())
        for (std::vector<double>* a : {&h, &hp})
            for (double& z : *a) z = solver_->above_datum(z + saved_datum);
    solver_->restore(h.data(), hp.data(), qx.data(), qy.data(), limited);
    absorbed_ = v[0], drained_ = {v[1], drained_carry}, splashed_ = v[2], overflowed_ = v[3];
}

}  // namespace fountain::wave
