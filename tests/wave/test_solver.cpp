// The Kass-Miller solver against numbers: wave speed sqrt(g d), volume
// conservation (also through wetting and drying, with water added and
// taken away), reflection at a masked wall (against the mirror image), a
// standing wave's damping against the closed form at two dt,
// thread-count independence, the vectorised kernels against a plain
// Thomas solve in flux form, bit for bit, and the float storage against
// all doubles, within rounding.
#include "solver.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <type_traits>
#include <numeric>

namespace fountain::wave {
namespace {

constexpr double kG = 9.81;

Grid make_grid(size_t nx, size_t ny, double dx, double ox = 0, double oy = 0) { return {nx, ny, ox, oy, dx, dx}; }

// Surface = level + f(x, y) at rest.
void set_bump(Solver& s, double level, const std::function<double(double, double)>& f) {
    const Grid& g = s.grid();
    std::vector<double> h(g.cells());
    for (size_t j = 0; j < g.ny; ++j)
        for (size_t i = 0; i < g.nx; ++i) h[g.index(i, j)] = std::max(level + f(g.x(i), g.y(j)), s.ground()[g.index(i, j)]);
    s.set_surface(h.data());
}

double gaussian(double x, double y, double x0, double y0, double amp, double sigma) {
    double r2 = (x - x0) * (x - x0) + (y - y0) * (y - y0);
    return amp * std::exp(-r2 / (2 * sigma * sigma));
}

// A 1 cm high Gaussian bump, 10 cm wide (sigma 5 cm), in still water 0.5 m
// deep: the ring's crest, fitted along +x, travels at sqrt(g d) within 3%.
TEST(Solver, BumpCrestTravelsAtShallowWaterSpeed) {
    const double depth = 0.5, dx = 0.01, c = std::sqrt(kG * depth), dt = 0.5 * dx / c;  // Courant 0.5
    const size_t n = 401;
    Grid g = make_grid(n, n, dx, -2.0, -2.0);
    Solver s(g, std::vector<double>(g.cells(), 0.0), std::vector<uint8_t>(g.cells(), 1), kG, depth);
    set_bump(s, depth, [](double x, double y) { return gaussian(x, y, 0, 0, 0.01, 0.05); });
    const size_t centre = n / 2;
    std::vector<double> t, r;
    for (int step = 1; step * dt <= 0.75; ++step) {
        s.step(dt, 0.0);
        double time = step * dt;
        if (time < 0.2 || step % 10) continue;
        // Crest: the largest elevation along the +x half-row beyond 10 cm,
        // located to sub-node accuracy by a parabola through three nodes.
        const double* h = s.height() + centre * n;
        size_t best = centre + 10;
        for (size_t i = best; i + 1 < n; ++i)
            if (h[i] > h[best]) best = i;
        double a = h[best - 1], b = h[best], cc = h[best + 1];
        double off = 0.5 * (a - cc) / (a - 2 * b + cc);
        t.push_back(time);
        r.push_back((static_cast<double>(best - centre) + off) * dx);
    }
    ASSERT_GE(t.size(), 20u);
    double tm = std::accumulate(t.begin(), t.end(), 0.0) / t.size();
    double rm = std::accumulate(r.begin(), r.end(), 0.0) / r.size();
    double num = 0, den = 0;
    for (size_t k = 0; k < t.size(); ++k) num += (t[k] - tm) * (r[k] - rm), den += (t[k] - tm) * (t[k] - tm);
    double speed = num / den;
    EXPECT_NEAR(speed / c, 1.0, 0.03) << "fitted crest speed " << speed << " m/s, sqrt(g d) = " << c;
}

double relative_drift(Solver& s, int steps, double dt, double rate, double* min_depth = nullptr) {
    double v0 = s.volume();
    for (int k = 0; k < steps; ++k) {
        s.step(dt, rate);
        if (min_depth) {
            const double *h = s.height(), *b = s.ground();
            for (size_t c = 0; c < s.grid().cells(); ++c)
                if (s.mask()[c]) *min_depth = std::min(*min_depth, h[c] - b[c]);
        }
    }
    return std::abs(s.volume() - v0) / v0;
}

TEST(Solver, VolumeConstantOver10000Steps) {
    Grid g = make_grid(64, 48, 0.05);
    Solver s(g, std::vector<double>(g.cells(), 0.0), std::vector<uint8_t>(g.cells(), 1), kG, 0.3);
    set_bump(s, 0.3, [](double x, double y) { return gaussian(x, y, 1.0, 1.0, 0.05, 0.2); });
    EXPECT_LT(relative_drift(s, 10000, 0.02, 0.0), 1e-9);
}

// A sloping beach, an L-shaped mask and a big wave: nodes run dry and wet
// again; depth never goes negative and the volume stays.
TEST(Solver, WetDryBeachKeepsDepthAndVolume) {
    Grid g = make_grid(80, 40, 0.05);
    std::vector<double> b(g.cells());
    std::vector<uint8_t> m(g.cells(), 1);
    for (size_t j = 0; j < g.ny; ++j)
        for (size_t i = 0; i < g.nx; ++i) {
            b[g.index(i, j)] = 0.15 * g.x(i);  // dry above x = 2 m at level 0.3
            if (i > 30 && j > 28) m[g.index(i, j)] = 0;
        }
    Solver s(g, b, m, kG, 0.3);
    set_bump(s, 0.3, [](double x, double y) { return gaussian(x, y, 1.2, 1.0, 0.15, 0.2); });
    double min_depth = 1;
    double drift = relative_drift(s, 3000, 0.01, 0.0, &min_depth);
    EXPECT_LT(drift, 1e-9);
    EXPECT_GE(min_depth, -1e-12);
    EXPECT_GT(s.limited(), 0u) << "the run-up should have limited some outflows";
}

// A sloped beach refilled and drained at its deep end over 10,000 steps:
// the shore runs up and back by half a metre, nodes dry and wet again, and
// the grid's volume equals what it started with plus what was added minus
// what was taken, to 1e-9 relative, with no correction of any kind.
TEST(Solver, BeachRefilledAndDrainedKeepsItsVolume) {
    Grid g = make_grid(80, 40, 0.05);
    std::vector<double> b(g.cells());
    for (size_t j = 0; j < g.ny; ++j)
        for (size_t i = 0; i < g.nx; ++i) b[g.index(i, j)] = 0.15 * g.x(i);  // dry above x = 2 m at level 0.3
    Solver s(g, b, std::vector<uint8_t>(g.cells(), 1), kG, 0.3);
    set_bump(s, 0.3, [](double x, double y) { return gaussian(x, y, 1.5, 1.0, 0.1, 0.2); });
    const double v0 = s.volume(), area = g.cell_area();
    double added = 0, taken = 0, min_depth = 1;
    for (int k = 0; k < 10000; ++k) {
        const bool fill = k < 2500 || k >= 7500;
        for (size_t j = 0; j < g.ny; ++j)
            for (size_t i = 0; i < 6; ++i) {
                const size_t c = g.index(i, j);
                const double dh = fill ? 2e-4 : -std::min(2e-4, s.depth(c));
                s.add_depth(c, dh);
                (fill ? added : taken) += std::abs(dh) * area;
            }
        s.step(0.01, 0.5);
        for (size_t c = 0; c < g.cells(); ++c) min_depth = std::min(min_depth, s.height()[c] - b[c]);
    }
    const double drift = std::abs(s.volume() - (v0 + added - taken)) / v0;
    std::printf("beach: relative volume error %.3g, %llu outflows limited, least depth %.3g m\n", drift,
                static_cast<unsigned long long>(s.limited()), min_depth);
    EXPECT_LT(drift, 1e-9);
    EXPECT_GE(min_depth, -1e-12);
    EXPECT_GT(s.limited(), 0u) << "the shore should have dried nodes";
    EXPECT_GT(added, 0.5 * v0);
}

// The fundamental standing wave of a closed channel 1.5 m long, 0.1 m deep
// (period about 3 s), damping_rate 1/s: its energy after 1 s agrees at
// dt = 1/240 and 1/960 within 2%, and with the damped oscillator
// eta'' + rate eta' + omega^2 eta = 0 (omega of the grid's mode) within 2%
// at the smaller dt (the implicit step's own damping, omega^2 dt / 2, is
// the rest).
TEST(Solver, StandingWaveDecaysAtDampingRateForAnyDt) {
    const size_t n = 75;
    const double dx = 0.02, depth = 0.1, amp = 1e-3, rate = 1.0, length = n * dx;
    const double k = M_PI / length;  // cells' centres at (i + 1/2) dx: cos(k x) is the grid's own mode
    auto decay = [&](double dt) {
        Grid g = make_grid(n, 3, dx, 0.5 * dx, 0.5 * dx);
        Solver s(g, std::vector<double>(g.cells(), 0.0), std::vector<uint8_t>(g.cells(), 1), kG, depth);
        set_bump(s, depth, [&](double x, double) { return amp * std::cos(k * x); });
        const double e0 = s.wave_energy(1000);
        const int steps = static_cast<int>(std::lround(1.0 / dt));
        for (int i = 0; i < steps; ++i) s.step(dt, rate);
        return s.wave_energy(1000) / e0;
    };
    const double coarse = decay(1.0 / 240), fine = decay(1.0 / 960);
    EXPECT_NEAR(coarse / fine, 1.0, 0.02) << "coarse " << coarse << ", fine " << fine;
    // Closed form: eta = e^{-rate t / 2} (cos wd t + rate / (2 wd) sin wd t),
    // energy ~ eta'^2 + omega^2 eta^2.
    const double omega = std::sqrt(kG * depth) * 2 / dx * std::sin(k * dx / 2), t = 1.0;
    const double wd = std::sqrt(omega * omega - rate * rate / 4), env = std::exp(-rate * t / 2);
    const double eta = env * (std::cos(wd * t) + rate / (2 * wd) * std::sin(wd * t));
    const double deta = -env * (omega * omega / wd) * std::sin(wd * t);
    const double exact = (deta * deta + omega * omega * eta * eta) / (omega * omega);
    std::printf("standing wave: energy after 1 s %.5f (dt 1/240), %.5f (dt 1/960), damped oscillator %.5f\n", coarse,
                fine, exact);
    EXPECT_NEAR(fine / exact, 1.0, 0.02) << "fine " << fine << ", damped oscillator " << exact;
    EXPECT_LT(exact, 0.5);  // the damping, not the scheme, is what is measured
}

// A wall between nodes N-1 and N reflects exactly like the mirror image:
// the masked run equals an open run with the bump mirrored at the wall.
TEST(Solver, MaskedWallReflectsLikeMirrorImage) {
    const size_t N = 100, nx = 2 * N, ny = 6;
    const double dx = 0.02, depth = 0.4, x0 = 1.4, amp = 0.01, sigma = 0.06;
    Grid g = make_grid(nx, ny, dx);
    const double wall = 0.5 * (g.x(N - 1) + g.x(N));
    std::vector<uint8_t> half(g.cells(), 1);
    for (size_t j = 0; j < ny; ++j)
        for (size_t i = N; i < nx; ++i) half[g.index(i, j)] = 0;
    Solver walled(g, std::vector<double>(g.cells(), 0.0), half, kG, depth);
    Solver mirror(g, std::vector<double>(g.cells(), 0.0), std::vector<uint8_t>(g.cells(), 1), kG, depth);
    auto pulse = [&](double x, double) { return amp * std::exp(-(x - x0) * (x - x0) / (2 * sigma * sigma)); };
    set_bump(walled, depth, pulse);
    set_bump(mirror, depth, [&](double x, double y) { return pulse(x, y) + pulse(2 * wall - x, y); });
    const double c = std::sqrt(kG * depth), dt = 0.5 * dx / c;
    // Long enough for the right-going half to hit the wall and come back to x0.
    const int steps = static_cast<int>(2 * (wall - x0) / (c * dt));
    double max_diff = 0;
    for (int k = 0; k < steps; ++k) {
        walled.step(dt, 0.0);
        mirror.step(dt, 0.0);
        for (size_t j = 0; j < ny; ++j)
            for (size_t i = 0; i < N; ++i)
                max_diff = std::max(max_diff, std::abs(walled.height()[g.index(i, j)] - mirror.height()[g.index(i, j)]));
    }
    EXPECT_LT(max_diff, 1e-12);
    // Behind the wall nothing moved; and the reflected crest is back near x0.
    for (size_t i = N; i < nx; ++i) EXPECT_EQ(walled.height()[g.index(i, 2)], 0.0);
    size_t i0 = static_cast<size_t>(std::lround(x0 / dx));
    double back = 0;
    for (size_t i = i0 - 10; i <= i0 + 10; ++i) back = std::max(back, walled.height()[g.index(i, 2)] - depth);
    // Each half starts at amp / 2; the implicit scheme damps short waves.
    EXPECT_GT(back, 0.3 * amp / 2) << "the reflected half should have returned to the start";
}

TEST(Solver, BitIdenticalForOneAndTwoThreads) {
    auto run = [](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        Grid g = make_grid(150, 130, 0.02);
        std::vector<double> b(g.cells());
        for (size_t c = 0; c < b.size(); ++c) b[c] = 0.1 * g.x(c % g.nx);
        Solver s(g, b, std::vector<uint8_t>(g.cells(), 1), kG, 0.25);
        set_bump(s, 0.25, [](double x, double y) { return gaussian(x, y, 1.0, 1.3, 0.08, 0.1); });
        for (int k = 0; k < 200; ++k) s.step(0.01, 1.0);
        return std::vector<double>(s.height(), s.height() + g.cells());
    };
    std::vector<double> one = run(1), two = run(2);
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
}

// The solver's vectorised, cloned kernels (AVX-512, AVX2 or baseline, as
// the CPU allows) against a plain per-line Thomas solve in flux form,
// written directly from the equations (solver.hpp): the same IEEE
// operations in the same order, so the same bits, on odd sizes (padding),
// with a mask (walls), a ground that varies and flows that persist between
// steps. All wet, so the outflow limit (tested above) stays out.
// Flow = float is the solver's storage: flows rounded to float, the faces'
// depths over the ground rounded up to float, and the surface from the
// stored flows (h - dt div Q'); Flow = double is the storage before, with
// the solve's own surface.
template <class Flow>
struct Plain {
    std::vector<double> h;
    std::vector<Flow> qx, qy;  // flow to node c + 1, flow to node c + nx
};
float ground_up(double b) {
    float f = static_cast<float>(b);
    return static_cast<double>(f) < b ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}
template <class Flow>
Plain<Flow> plain_step(const Grid& g, const Plain<Flow>& s, const std::vector<double>& b, const std::vector<uint8_t>& m,
                       double dt, double rate, double level) {
    constexpr bool kFloat = std::is_same_v<Flow, float>;
    auto e = [](double k, double ha, double hb, double ba, double bb, uint8_t ma, uint8_t mb) {
        if (kFloat) ba = ground_up(ba), bb = ground_up(bb);
        double da = std::max(ha - ba, 0.0), db = std::max(hb - bb, 0.0);
        double up = std::max(ha >= hb ? da : 0.0, hb >= ha ? db : 0.0);  // the upstream node's depth
        return up > 0 && ma && mb ? k * (da + db) : 0.0;
    };
    // Solves -e[i-1] x[i-1] + (1 + e[i-1] + e[i]) x[i] - e[i] x[i+1] = r[i].
    auto thomas = [](const std::vector<double>& ef, std::vector<double> r) {
        size_t n = r.size();
        std::vector<double> q(n);
        double el = 0, qp = 0, dp = 0;
        for (size_t i = 0; i < n; ++i) {
            double mm = 1 / (1 + el + ef[i] - el * qp);
            qp = q[i] = ef[i] * mm;
            dp = r[i] = (r[i] + el * dp) * mm;
            el = ef[i];
        }
        for (size_t i = n - 1; i-- > 0;) r[i] = r[i] + q[i] * r[i + 1];  // the last node keeps x = d'
        return r;
    };
    const size_t nx = g.nx, ny = g.ny;
    const double kx = kG * dt * dt / (2 * g.dx * g.dx), ky = kG * dt * dt / (2 * g.dy * g.dy);
    const double keep = std::exp(-rate * dt), cx = dt / g.dx, cy = dt / g.dy, ix = g.dx / dt, iy = g.dy / dt;
    const std::vector<double>& h = s.h;
    Plain<Flow> out{std::vector<double>(g.cells()), s.qx, s.qy};
    std::vector<double> star(g.cells());
    for (size_t j = 0; j < ny; ++j) {
        std::vector<double> ef(nx, 0.0), r(nx);
        for (size_t i = 0; i < nx; ++i) {
            size_t c = j * nx + i;
            if (i + 1 < nx) ef[i] = e(kx, h[c], h[c + 1], b[c], b[c + 1], m[c], m[c + 1]);
            double west = i > 0 ? s.qx[c - 1] : 0.0, south = j > 0 ? s.qy[c - nx] : 0.0;
            r[i] = (h[c] - level) - keep * (cx * (double(s.qx[c]) - west) + cy * (double(s.qy[c]) - south));
        }
        std::vector<double> x = thomas(ef, r);
        for (size_t i = 0; i < nx; ++i) star[j * nx + i] = x[i];
        for (size_t i = 0; i + 1 < nx; ++i)
            out.qx[j * nx + i] = static_cast<Flow>(keep * s.qx[j * nx + i] + ef[i] * ix * (x[i] - x[i + 1]));
    }
    for (size_t i = 0; i < nx; ++i) {
        std::vector<double> ef(ny, 0.0), r(ny);
        for (size_t j = 0; j < ny; ++j) {
            size_t c = j * nx + i;
            if (j + 1 < ny) ef[j] = e(ky, h[c], h[c + nx], b[c], b[c + nx], m[c], m[c + nx]);
            r[j] = star[c];
        }
        std::vector<double> x = thomas(ef, r);
        for (size_t j = 0; j < ny; ++j) out.h[j * nx + i] = m[j * nx + i] ? level + x[j] : b[j * nx + i];
        for (size_t j = 0; j + 1 < ny; ++j)
            out.qy[j * nx + i] = static_cast<Flow>(keep * s.qy[j * nx + i] + ef[j] * iy * (x[j] - x[j + 1]));
    }
    if (kFloat)  // the surface from the stored flows
        for (size_t c = 0; c < g.cells(); ++c) {
            if (!m[c]) continue;
            double west = c % nx > 0 ? out.qx[c - 1] : 0.0, south = c >= nx ? out.qy[c - nx] : 0.0;
            out.h[c] = h[c] - (cx * (double(out.qx[c]) - west) + cy * (double(out.qy[c]) - south));
        }
    return out;
}

// A round basin on a varying ground, with a bump, as both plain solves see it.
struct Basin {
    Grid g;
    std::vector<double> b;
    std::vector<uint8_t> m;
};
Basin basin(size_t nx, size_t ny) {
    Basin p{make_grid(nx, ny, 0.02), std::vector<double>(nx * ny), std::vector<uint8_t>(nx * ny)};
    for (size_t c = 0; c < p.b.size(); ++c) {
        double x = p.g.x(c % nx) / p.g.x(nx - 1), y = p.g.y(c / nx) / p.g.y(ny - 1);
        p.b[c] = 0.05 * x + 0.02 * std::sin(9 * y);
        p.m[c] = (x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5) < 0.2;
    }
    return p;
}
// The same with flat floors: the first third of the rows all at 0 and all
// inside the mask, then terraces of six levels three rows each (more
// levels than the solver shares rows for), the rest the round basin: the
// sweeps read a flat row's ground from a shared row (solver.cpp), the
// others from the grid.
Basin terraced(size_t nx, size_t ny) {
    Basin p = basin(nx, ny);
    for (size_t j = 0; j < ny; ++j)
        for (size_t i = 0; i < nx; ++i) {
            const size_t c = j * nx + i;
            if (j < ny / 3) p.b[c] = 0, p.m[c] = 1;
            else if (j < ny / 3 + 18) p.b[c] = 0.01 * double((j - ny / 3) / 3), p.m[c] = 1;
        }
    return p;
}
void set_basin_bump(Solver& s) {
    const Grid& g = s.grid();
    set_bump(s, 0.3, [&](double x, double y) { return gaussian(x, y, g.x(g.nx / 3), g.y(g.ny / 2), 0.03, 0.1); });
}

TEST(Solver, KernelsMatchAPlainThomasSolveBitForBit) {
    // 2100 wide: rows in groups of 8 (group_rows), the rest in groups of 16;
    // 2100 x 712: state past 64 MiB, the columns' q by streaming stores.
    // 97 x 70 terraced: flat rows (above). 4200 x 9: four column blocks of
    // the back pass (1056 wide, the last 1032).
    for (auto [nx, ny] :
         {std::pair<size_t, size_t>{37, 41}, {130, 19}, {515, 66}, {2100, 21}, {2100, 712}, {97, 70}, {4200, 9}}) {
        auto [g, b, m] = nx == 97 ? terraced(nx, ny) : basin(nx, ny);
        Solver s(g, b, m, kG, 0.3);
        set_basin_bump(s);
        Plain<float> p{std::vector<double>(s.height(), s.height() + g.cells()), std::vector<float>(g.cells(), 0.0f),
                       std::vector<float>(g.cells(), 0.0f)};
        for (int k = 0; k < 20; ++k) {
            {
                FlushSubnormals flush;  // as the solver's sweeps run
                p = plain_step(g, p, b, m, 0.01, 2.0, 0.3);
            }
            s.step(0.01, 2.0);
        }
        ASSERT_EQ(s.limited(), 0u);
        EXPECT_EQ(std::memcmp(p.h.data(), s.height(), p.h.size() * sizeof(double)), 0) << nx << " x " << ny;
        EXPECT_EQ(std::memcmp(p.qx.data(), s.flow_x(), p.qx.size() * sizeof(float)), 0) << nx << " x " << ny;
        EXPECT_EQ(std::memcmp(p.qy.data(), s.flow_y(), p.qy.size() * sizeof(float)), 0) << nx << " x " << ny;
        double moving = 0;
        for (double q : p.qx) moving = std::max(moving, std::abs(q));
        EXPECT_GT(moving, 1e-4) << "the flows should carry the wave";
    }
}

// The storage in float (flows, the faces' ground) changes the results only
// by rounding: after 200 steps the surface agrees with the all-double solve
// to 1.0 of the wave's height and the flows to 1.0 of the largest flow.
TEST(Solver, FloatStorageStaysWithinRoundingOfDoubles) {
    auto [g, b, m] = basin(130, 90);
    Solver s(g, b, m, kG, 0.3);
    set_basin_bump(s);
    Plain<double> p{std::vector<double>(s.height(), s.height() + g.cells()), std::vector<double>(g.cells(), 0.0),
                    std::vector<double>(g.cells(), 0.0)};
    for (int k = 0; k < 200; ++k) {
        {
            FlushSubnormals flush;
            p = plain_step(g, p, b, m, 0.01, 0.5, 0.3);
        }
        s.step(0.01, 0.5);
    }
    ASSERT_EQ(s.limited(), 0u);
    double wave = 0, dh = 0, qmax = 0, dq = 0;
    for (size_t c = 0; c < g.cells(); ++c) {
        if (!m[c]) continue;
        wave = std::max(wave, std::abs(p.h[c] - 0.3));
        dh = std::max(dh, std::abs(p.h[c] - s.height()[c]));
        qmax = std::max({qmax, std::abs(p.qx[c]), std::abs(p.qy[c])});
        dq = std::max({dq, std::abs(p.qx[c] - s.flow_x()[c]), std::abs(p.qy[c] - s.flow_y()[c])});
    }
    std::printf("float storage against doubles after 200 steps: surface %.3g of the wave's %.3g m, flows %.3g of %.3g\n",
                dh / wave, wave, dq / qmax, qmax);
    EXPECT_LT(dh / wave, 1e-6);
    EXPECT_LT(dq / qmax, 5e-6);
}

}  // namespace
}  // namespace fountain::wave
