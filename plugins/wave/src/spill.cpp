// Water leaving a pool module over its rim: where the spill points are
// (found once, at create) and the weir overflow through them each step.
#include "pool_module.hpp"

#include "footprint.hpp"
#include "format.hpp"

#include <fountain/random.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace fountain::wave {
namespace {

constexpr uint64_t kOverflowStream = 0x574156454F564552ull;  // "WAVEOVER"

}  // namespace

// Spill faces (docs/wave.md, "overflow"). For each face between a mask
// node and the outside, the rim is the highest top of the hand-over meshes
// on the way out: the first point, one to four cells out along the face's
// direction, where a mesh stands above the node's ground. A mesh top no
// higher than the ground is the floor under a mask drawn inside its wall,
// never a rim. The sheet leaves along the face's line, for a region mask
// moved half a cell out along the boundary's exact outward normal (on the
// rim, not over the water
// inside a bowl's wall, where a film handed it would run back down the
// wall; a shift along the normal keeps the faces' lines tiling the rim)
// and moves along that normal (exact for a region mask, from the mask's shape for a
// geometry mask); a staircase of faces covers a sloping boundary of length
// s with faces of total length s (|n_x| + |n_y|), so each face stands for
// its length over |n_x| + |n_y| of rim.
void PoolModule::find_spills(const ftn_create_info& info) {
    const Grid& g = params_.grid;
    const uint8_t* mask = solver_->mask();
    std::vector<ftn_mesh> meshes;
    for (uint32_t k = 0; k < info.handover_geometry_count; ++k)
        meshes.push_back(mesh("overflow", info.handover_geometries[k]));
    if (meshes.empty()) return;
    auto wet = [&](long a, long b) {
        return a >= 0 && b >= 0 && a < static_cast<long>(g.nx) && b < static_cast<long>(g.ny) && mask[g.index(a, b)];
    };
    // Outward normal from the mask's shape: the mean offset of the outside
    // nodes within two cells.
    auto shape_normal = [&](long i, long j, double ex, double ey) -> std::array<double, 2> {
        double sx = 0, sy = 0;
        for (long b = -2; b <= 2; ++b)
            for (long a = -2; a <= 2; ++a)
                if (a * a + b * b <= 4 && !wet(i + a, j + b)) sx += a * g.dx, sy += b * g.dy;
        const double len = std::hypot(sx, sy);
        return len > 0 ? std::array<double, 2>{sx / len, sy / len} : std::array<double, 2>{ex, ey};
    };
    const Region* region = std::get_if<Region>(&params_.mask);
    size_t floors = 0;
    double lowest_rim = std::numeric_limits<double>::infinity();
    for (size_t j = 0; j < g.ny; ++j)
        for (size_t i = 0; i < g.nx; ++i) {
            const size_t c = g.index(i, j);
            if (!mask[c]) continue;
            const double ground = solver_->ground()[c] + solver_->datum();  // z, as the meshes' tops
            // Outside neighbours in a fixed order: -x, +x, -y, +y.
            const long di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
            for (int k = 0; k < 4; ++k) {
                if (wet(long(i) + di[k], long(j) + dj[k])) continue;  // inside: water flows there by itself
                double rim = std::numeric_limits<double>::quiet_NaN();
                long steps = 0;
                for (long s = 1; s <= 4 && std::isnan(rim); ++s) {
                    const double x = g.x(i) + double(s * di[k]) * g.dx, y = g.y(j) + double(s * dj[k]) * g.dy;
                    double top = std::numeric_limits<double>::quiet_NaN();
                    for (const ftn_mesh& m : meshes) {
                        double z = top_height_at(m, x, y);
                        if (!std::isnan(z) && !(z <= top)) top = z;
                    }
                    if (std::isnan(top)) break;  // off the meshes: nothing to spill onto
                    if (top > ground + 1e-9 * (1 + std::abs(ground))) rim = top, steps = s;
                    else ++floors;
                }
                if (std::isnan(rim)) continue;
                const double ex = di[k], ey = dj[k], off = double(steps) - 0.5;
                std::array<double, 2> n = region ? region->outward_normal(g.x(i) + 0.5 * ex * g.dx, g.y(j) + 0.5 * ey * g.dy)
                                                 : shape_normal(long(i), long(j), ex, ey);
                const double out = region ? 0.5 : 0.0;  // a geometry mask's normal is too coarse to shift along
                Spill sp{c,   g.x(i) + off * ex * g.dx + out * n[0] * g.dx, g.y(j) + off * ey * g.dy + out * n[1] * g.dy,
                         0.5 * ey * g.dx, 0.5 * ex * g.dy, ex, ey, rim, 0};
                // The boundary's normal even where it runs nearly along the face
                // (a staircase's step at the boundary's extreme): the sheet
                // leaves the bowl, not the face.
                sp.nx = n[0], sp.ny = n[1];
                sp.length = (k < 2 ? g.dy : g.dx) / (std::abs(n[0]) + std::abs(n[1]));
                spills_.push_back(sp);
                lowest_rim = std::min(lowest_rim, rim);
            }
        }
    owed_.assign(spills_.size(), 0.0);
    sent_.assign(spills_.size(), 0.0);
    std::string loc = host_.where("mask");
    if (floors)
        host_.warn((loc.empty() ? "" : loc + ": ") + "wave '" + name_ + "': " + std::to_string(floors) +
                   " points next to the mask lie over a hand-over mesh no higher than the water's ground; they are "
                   "taken as floor, not as a rim (is the mask drawn inside the bowl's wall?)");
    if (lowest_rim < params_.level) {
        std::string lv = host_.where("level");
        host_.warn((lv.empty() ? "" : lv + ": ") + "wave '" + name_ + "': the lowest rim the water spills over (z = " +
                   fmt(lowest_rim) + " m) lies below the still-water level " + fmt(params_.level) +
                   " m: the water above it overflows from the start");
    }
}

// Overflow as a weir (docs/wave.md, "overflow"). Over a rim with head
// h = surface - rim at its node, q = C_d (2/3) sqrt(2 g) h^(3/2) per metre
// of rim leaves, q L dt each step (never more than the node holds above
// the rim). It leaves as particles of overflow.particle_mass, the
// remainder carried to the next step, so the count follows the flow and not
// the grid; they are spread evenly along the face's line (half a cell out) at the rim's height and move outward with the sheet's mean speed
// over the crest, q / (2h/3) = C_d sqrt(2 g h). The depth taken is exactly
// the mass handed over.
void PoolModule::overflow(const ftn_step_info& info) {
    if (spills_.empty() || !host_.port_connected(kOverflow)) return;
    const double area = params_.grid.cell_area(), rho = params_.density, mp = params_.overflow_particle_mass;
    const double law = params_.discharge_coefficient * (2.0 / 3.0) * std::sqrt(2 * gravity_);
    std::vector<double> pos, vel, mass;
    std::vector<std::pair<size_t, size_t>> taken;  // spill, particles
    std::map<size_t, double> left;                 // per node: mass above its rims not yet taken this step
    std::vector<double> owed = owed_, sent = sent_;
    for (size_t k = 0; k < spills_.size(); ++k) {
        const Spill& s = spills_[k];
        const double head = std::min(solver_->height()[s.node] - solver_->above_datum(s.rim), solver_->depth(s.node));
        if (!(head > 0)) {
            owed[k] = 0;  // below the rim: nothing is on its way over
            continue;
        }
        auto [it, fresh] = left.try_emplace(s.node, head * area * rho);
        owed[k] = std::min(owed[k] + law * std::pow(head, 1.5) * s.length * info.dt * rho, it->second);
        const size_t n = static_cast<size_t>(std::floor(owed[k] / mp));
        if (n == 0) continue;
        owed[k] -= static_cast<double>(n) * mp;
        it->second -= static_cast<double>(n) * mp;
        const double speed = params_.discharge_coefficient * std::sqrt(2 * gravity_ * head);
        // The m-th particle over a face at frac(m / golden ratio) along it
        // (from a random start): evenly spread however few leave per step.
        const double start = ftn_random_uniform(seed_, kOverflowStream, k, 0, 0);
        for (size_t p = 0; p < n; ++p) {
            const double u = std::fmod(start + (sent[k] + static_cast<double>(p)) * 0.6180339887498949, 1.0);
            const double t = 2 * u - 1;
            pos.insert(pos.end(), {s.x + t * s.ax, s.y + t * s.ay, s.rim});
            vel.insert(vel.end(), {speed * s.nx, speed * s.ny, 0.0});
            mass.push_back(mp);
        }
        taken.emplace_back(k, n);
        sent[k] += static_cast<double>(n);
    }
    if (!taken.empty() && !hand_over(kOverflow, pos, vel, mass, "overflow")) return;
    owed_ = std::move(owed);
    sent_ = std::move(sent);
    for (const auto& [k, n] : taken) {
        solver_->add_depth(spills_[k].node, -static_cast<double>(n) * mp / (rho * area));
        overflowed_ += static_cast<double>(n) * mp;
    }
}

}  // namespace fountain::wave
