// The pool's impact transition (docs/wave.md, "Transitions"): which
// particles of a source enter the water (claim) and how their volume and
// momentum join the field (absorb).
#include "pool_module.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>
#include <vector>

namespace fountain::wave {

// Impact model (docs/wave.md, "impact"): the particle's volume m/rho and
// its vertical momentum are spread over the nodes within impact.radius R of
// where it fell, with weights w ~ (1 - r^2/R^2)^2 summing to 1 (over the
// mask; a kernel that meets no node falls back to the particle's node).
// The volume joins the water (depth only: exact mass). The momentum p = m
// |v_z| acts as an impulsive pressure P = p w / A on the surface; its
// gradient starts the flow Q = -(L / rho) grad P across each wet face, over
// the layer L = min(d, R) that an impulse of that size sets in motion. It
// moves no water by itself and starts a ring wave whose energy depends on R,
// not on the cells. Horizontal momentum is not passed on.
void PoolModule::absorb(const double* position, double mass, const double* velocity) {
    const Grid& g = params_.grid;
    const double rho = params_.density, area = g.cell_area(), R = params_.impact_radius;
    const double px = position[0], py = position[1];
    auto lo = [](double v, size_t n) { return static_cast<size_t>(std::clamp(std::ceil(v), 0.0, double(n - 1))); };
    auto hi = [](double v, size_t n) { return static_cast<size_t>(std::clamp(std::floor(v), 0.0, double(n - 1))); };
    // The box holds the kernel and the particle's own node (claim found it).
    const size_t own = *g.cell_at(px, py), oi = own % g.nx, oj = own / g.nx;
    const size_t i0 = std::min(oi, lo((px - R - g.ox) / g.dx, g.nx)), i1 = std::max(oi, hi((px + R - g.ox) / g.dx, g.nx));
    const size_t j0 = std::min(oj, lo((py - R - g.oy) / g.dy, g.ny)), j1 = std::max(oj, hi((py + R - g.oy) / g.dy, g.ny));
    // Weights on the box of nodes around the kernel, row-major from (i0, j0).
    const size_t bw = i1 - i0 + 1, bh = j1 - j0 + 1;
    std::vector<double> w(bw * bh, 0.0);
    double total = 0;
    for (size_t j = j0; j <= j1; ++j)
        for (size_t i = i0; i <= i1; ++i) {
            const double rx = g.x(i) - px, ry = g.y(j) - py, q = 1 - (rx * rx + ry * ry) / (R * R);
            if (!solver_->mask()[g.index(i, j)] || !(q > 0)) continue;
            w[(j - j0) * bw + (i - i0)] = q * q;
            total += q * q;
        }
    if (!(total > 0)) w[(oj - j0) * bw + (oi - i0)] = total = 1;  // no node within R: its own node
    for (size_t j = j0; j <= j1; ++j)
        for (size_t i = i0; i <= i1; ++i)
            if (double& wc = w[(j - j0) * bw + (i - i0)]; wc > 0) {
                wc /= total;
                solver_->add_depth(g.index(i, j), mass / rho * wc / area);
            }
    absorbed_ += mass;
    if (!(velocity[2] < 0)) return;
    // Impulsive pressure at the box's nodes (Pa s), 0 outside it; every face
    // with a box node at one end carries its gradient.
    const double p = -mass * velocity[2];
    auto pressure = [&](size_t i, size_t j) {
        if (i < i0 || i > i1 || j < j0 || j > j1) return 0.0;
        return p * w[(j - j0) * bw + (i - i0)] / area;
    };
    auto flow = [&](size_t a, size_t b, double pa, double pb, double spacing) {
        if (!solver_->mask()[a] || !solver_->mask()[b] || pa == pb) return 0.0;
        const double d = 0.5 * (solver_->depth(a) + solver_->depth(b));
        return d > 0 ? std::min(d, R) / rho * (pa - pb) / spacing : 0.0;
    };
    const size_t fi0 = i0 > 0 ? i0 - 1 : 0, fj0 = j0 > 0 ? j0 - 1 : 0;
    for (size_t j = fj0; j <= j1; ++j)
        for (size_t i = fi0; i <= i1; ++i) {
            const size_t c = g.index(i, j);
            if (i + 1 < g.nx) solver_->add_flow_x(c, flow(c, c + 1, pressure(i, j), pressure(i + 1, j), g.dx));
            if (j + 1 < g.ny) solver_->add_flow_y(c, flow(c, c + g.nx, pressure(i, j), pressure(i, j + 1), g.dy));
        }
}

template <class F>
void PoolModule::around(size_t node, F&& f) const {
    const Grid& g = params_.grid;
    const long i = static_cast<long>(node % g.nx), j = static_cast<long>(node / g.nx);
    for (long b = j - 1; b <= j + 1; ++b)
        for (long a = i - 1; a <= i + 1; ++a)
            if (a >= 0 && b >= 0 && a < static_cast<long>(g.nx) && b < static_cast<long>(g.ny))
                f(g.index(static_cast<size_t>(a), static_cast<size_t>(b)));
}

// The node whose water a point is in: the node of its cell if that is in
// the mask; else, for a region mask, the nearest masked neighbour if the
// point lies inside the exact region: the strip between the mask's
// staircase of cells and a round bowl's wall is water too (a film running
// down the inner wall reaches the floor there).
std::optional<size_t> PoolModule::water_node(double x, double y) const {
    const Grid& g = params_.grid;
    auto node = g.cell_at(x, y);
    if (!node) return std::nullopt;
    const uint8_t* m = solver_->mask();
    if (m[*node]) return node;
    const Region* region = std::get_if<Region>(&params_.mask);
    if (!region || !region->contains(x, y)) return std::nullopt;
    std::optional<size_t> best;
    double best_d = std::numeric_limits<double>::infinity();
    around(*node, [&](size_t c) {
        const double d = std::hypot(g.x(c % g.nx) - x, g.y(c / g.nx) - y);
        if (m[c] && d < best_d) best = c, best_d = d;
    });
    return best;
}

bool PoolModule::below_some_surface(double x, double y, double z) const {
    auto node = params_.grid.cell_at(x, y);
    if (!node) return false;
    const uint8_t* m = solver_->mask();
    const double* h = solver_->height();
    const double zr = solver_->above_datum(z);
    if (m[*node]) return zr < h[*node];
    bool below = false;
    around(*node, [&](size_t c) { below = below || (m[c] && zr < h[c]); });
    return below;
}

size_t PoolModule::claim(const ftn_claim_info& info, sdk::Particles& p, uint32_t* claims) {
    const Grid& g = params_.grid;
    const double* pos = p.position();
    const double* prev = p.position_prev() ? p.position_prev() : pos;
    size_t taken = 0;
    // The highest wet surface, raised after each absorb by what it can add
    // to one node (its volume over a cell, weights <= 1; the same rounding
    // as absorb's): no particle at or above it is claimed. Only where the
    // particles are many against the nodes (it scans the grid).
    double ceiling = p.size() * 8 >= g.cells() ? highest_surface() : INFINITY;
    for (size_t k = 0; k < p.size(); ++k) {
        // (Most particles of a film above the water fail the first tests.)
        if (!(solver_->above_datum(pos[3 * k + 2]) < ceiling)) continue;
        if (!below_some_surface(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2])) continue;
        auto node = water_node(pos[3 * k], pos[3 * k + 1]);
        if (!node) continue;
        // Only through the surface from above, into the water's depth: below
        // the surface now, and either within the depth or having come from
        // above the surface in this step (a fast drop that crossed it all);
        // never a particle that was below the ground (under the pool). The
        // ground here is the lowest around the node (a sloping floor), less
        // the rounding of a mesh read in single precision: a film resting
        // on a floor mesh at the ground's height lies up to that below it.
        // (Heights above the solver's datum.)
        const double z = solver_->above_datum(pos[3 * k + 2]), z0 = solver_->above_datum(prev[3 * k + 2]);
        const double h = solver_->height()[*node];
        const double b = low_ground_[*node] - 4 * std::numeric_limits<float>::epsilon() *
                                                  std::max(1.0, std::abs(low_ground_[*node] + solver_->datum()));
        if (!(z < h) || !(z0 >= b) || !(z >= b || z0 >= h)) continue;
        claims[k] = 1;
        ++taken;
        absorb(pos + 3 * k, p.mass()[k], p.velocity() + 3 * k);
        const double rise = p.mass()[k] / params_.density / g.cell_area();
        ceiling = rise >= 0 ? ceiling + rise : INFINITY;
    }
    return taken;
}

double PoolModule::highest_surface() const {
    const uint8_t* m = solver_->mask();
    const double* h = solver_->height();
    double top = -INFINITY;
    for (size_t c = 0, n = params_.grid.cells(); c < n; ++c)
        if (m[c] && h[c] > top) top = h[c];
    return top;
}

}  // namespace fountain::wave
