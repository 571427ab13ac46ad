// The Kass-Miller solver against numbers: wave speed sqrt(g d), volume
// conservation, reflection at a masked wall (against the mirror image),
// wet/dry without negative depth, thread-count independence, and the
// vectorised kernels against a plain Thomas solve, bit for bit.
#include "solver.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <functional>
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

double relative_drift(Solver& s, int steps, double dt, double tau, double* min_depth = nullptr) {
    double v0 = s.volume();
    for (int k = 0; k < steps; ++k) {
        s.step(dt, tau);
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
    EXPECT_GT(s.refilled(), 0u) << "the run-up should have exercised the negative-depth fix";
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
        for (int k = 0; k < 200; ++k) s.step(0.01, 0.01);
        return std::vector<double>(s.height(), s.height() + g.cells());
    };
    std::vector<double> one = run(1), two = run(2);
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
}

// The solver's vectorised, cloned kernels (AVX-512, AVX2 or baseline, as
// the CPU allows) against a plain per-line Thomas solve written directly
// from the equations: the same IEEE operations in the same order, so the
// same bits, on odd sizes (padding), with a mask (walls) and a ground that
// varies. All wet, so the negative-depth fix (tested above) stays out.
std::vector<double> plain_step(const Grid& g, const std::vector<double>& h, const std::vector<double>& hp,
                               const std::vector<double>& b, const std::vector<uint8_t>& m, double dt, double tau) {
    auto e = [](double k, double ha, double hb, double ba, double bb, uint8_t ma, uint8_t mb) {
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
    std::vector<double> star(g.cells()), out(g.cells());
    for (size_t j = 0; j < ny; ++j) {
        std::vector<double> ef(nx, 0.0), r(nx);
        for (size_t i = 0; i < nx; ++i) {
            size_t c = j * nx + i;
            if (i + 1 < nx) ef[i] = e(kx, h[c], h[c + 1], b[c], b[c + 1], m[c], m[c + 1]);
            r[i] = h[c] + (1 - tau) * (h[c] - hp[c]);
        }
        std::vector<double> x = thomas(ef, r);
        for (size_t i = 0; i < nx; ++i) star[j * nx + i] = x[i];
    }
    for (size_t i = 0; i < nx; ++i) {
        std::vector<double> ef(ny, 0.0), r(ny);
        for (size_t j = 0; j < ny; ++j) {
            size_t c = j * nx + i;
            if (j + 1 < ny) ef[j] = e(ky, h[c], h[c + nx], b[c], b[c + nx], m[c], m[c + nx]);
            r[j] = star[c];
        }
        std::vector<double> x = thomas(ef, r);
        for (size_t j = 0; j < ny; ++j) out[j * nx + i] = x[j];
    }
    return out;
}

TEST(Solver, KernelsMatchAPlainThomasSolveBitForBit) {
    for (auto [nx, ny] : {std::pair<size_t, size_t>{37, 41}, {130, 19}, {515, 66}}) {
        Grid g = make_grid(nx, ny, 0.02);
        std::vector<double> b(g.cells());
        std::vector<uint8_t> m(g.cells());
        for (size_t c = 0; c < b.size(); ++c) {
            double x = g.x(c % nx) / g.x(nx - 1), y = g.y(c / nx) / g.y(ny - 1);
            b[c] = 0.05 * x + 0.02 * std::sin(9 * y);
            m[c] = (x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5) < 0.2;  // a round basin
        }
        Solver s(g, b, m, kG, 0.3);
        set_bump(s, 0.3, [&](double x, double y) { return gaussian(x, y, g.x(nx / 3), g.y(ny / 2), 0.03, 0.1); });
        std::vector<double> h(s.height(), s.height() + g.cells()), hp = h;
        for (int k = 0; k < 20; ++k) {
            std::vector<double> next = plain_step(g, h, hp, b, m, 0.01, 0.02);
            for (size_t c = 0; c < next.size(); ++c)
                if (!m[c]) next[c] = b[c];  // outside the mask: identity rows keep the ground
            hp = h, h = next;
            s.step(0.01, 0.02);
        }
        ASSERT_EQ(s.refilled(), 0u);
        EXPECT_EQ(std::memcmp(h.data(), s.height(), h.size() * sizeof(double)), 0) << nx << " x " << ny;
    }
}

}  // namespace
}  // namespace fountain::wave
