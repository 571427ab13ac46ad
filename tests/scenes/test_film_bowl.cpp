// The film model through the engine: a hemispherical bowl fed at its
// centre fills, then overflows its rim on all sides (issue 13; film
// pressure -grad(g_n h) and velocity sharing, docs/physics.md). Over the
// last 8 s of 40 the bowl holds a steady amount, the water leaving over the
// rim (film -> spray: the rim is the mesh's open edge) equals the inflow
// within 5%, and it leaves along at least 3/4 of the rim's length.
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unordered_set>
#include <vector>

using namespace fountain;

namespace {

constexpr double kRadius = 0.08;  // m: the bowl's inner radius; the rim is at z = kRadius
constexpr int kRings = 8, kSegments = 32;

// The inside of a hemisphere of kRadius about (0, 0, kRadius): the pole at
// the origin, kRings rings up to the rim; normals point into the bowl.
void write_bowl(const std::string& path) {
    std::ofstream f(path);
    f << "v 0 0 0\n";
    for (int k = 1; k <= kRings; ++k) {
        const double phi = 0.5 * M_PI * k / kRings;
        for (int s = 0; s < kSegments; ++s) {
            const double a = 2 * M_PI * s / kSegments;
            f << "v " << kRadius * std::sin(phi) * std::cos(a) << ' ' << kRadius * std::sin(phi) * std::sin(a) << ' '
              << kRadius * (1 - std::cos(phi)) << '\n';
        }
    }
    auto v = [](int k, int s) { return 2 + (k - 1) * kSegments + (s % kSegments); };  // OBJ indices from 1
    for (int s = 0; s < kSegments; ++s) f << "f 1 " << v(1, s) << ' ' << v(1, s + 1) << '\n';
    for (int k = 1; k < kRings; ++k)
        for (int s = 0; s < kSegments; ++s)
            f << "f " << v(k, s) << ' ' << v(k + 1, s) << ' ' << v(k + 1, s + 1) << "\nf " << v(k, s) << ' '
              << v(k + 1, s + 1) << ' ' << v(k, s + 1) << '\n';
}

}  // namespace

TEST(FilmBowl, FedAtItsCentreFillsThenOverflowsItsRimOnAllSides) {
    const std::string dir = ::testing::TempDir() + "film_bowl_" + std::to_string(getpid());
    std::filesystem::create_directories(dir);
    write_bowl(dir + "/bowl.obj");
    const double rate = 0.5, t_end = 40.0, window = 8.0;  // kg/s; s
    const std::string text = R"(fountain: 1
simulation: {dt: 0.004166666666666667, frame_rate: 24, duration: 40.0, seed: 1, bounds: {min: [-1, -1, -1], max: [1, 1, 1]}}
geometry: {bowl: {mesh: bowl.obj}}
modules:
  film: {type: surface, geometry: bowl, model: film, kernel_radius: 0.015, velocity_sharing: true, wetmap: {resolution: 3}}
  spray: {type: spray}
emitters:
  feed: {module: film, shape: point, position: [0, 0, 0.01], rate: 0.5, particle_mass: 0.0002, velocity: [0, 0, -0.1]}
output: {preview: false}
)";
    Options o;
    o.threads = 2;
    auto sim = Simulation::from_yaml(text, "bowl.yaml", dir, o);
    const int steps = int(std::lround(t_end / sim->dt())), last = int(std::lround(window / sim->dt()));
    double emitted0 = 0, held0 = 0, out0 = 0;
    std::vector<double> per_arc(kSegments, 0.0);  // mass leaving over the rim, per segment of it
    std::unordered_set<uint64_t> seen;
    auto out_mass = [&] {
        for (const auto& t : sim->transitions())
            if (t.name == "film->spray") return t.mass;
        return 0.0;
    };
    for (int n = 0; n < steps; ++n) {
        if (n == steps - last)
            emitted0 = sim->ledger().emitted, held0 = sim->module("film")->mass(), out0 = out_mass();
        sim->step();
        if (n < steps - last) continue;
        const ParticleStore* p = sim->module("spray")->particles();
        for (size_t i = 0; i < p->size(); ++i) {
            if (!seen.insert(p->id()[i]).second) continue;  // counted where it first flew
            const double* x = p->position() + 3 * i;
            const double a = std::atan2(x[1], x[0]) + M_PI;
            per_arc[std::min(kSegments - 1, int(a / (2 * M_PI) * kSegments))] += p->mass()[i];
        }
    }
    const double inflow = sim->ledger().emitted - emitted0;
    const double held = sim->module("film")->mass(), out = out_mass() - out0;
    // How stirred the water in the bowl is: its particles' rms speed.
    const ParticleStore* film = sim->module("film")->particles();
    double v2 = 0;
    for (size_t i = 0; i < film->size(); ++i)
        for (int k = 0; k < 3; ++k) v2 += film->velocity()[3 * i + k] * film->velocity()[3 * i + k];
    const double rms = film->size() ? std::sqrt(v2 / double(film->size())) : 0.0;
    int wet_arcs = 0;
    double most = 0;
    for (double m : per_arc) most = std::max(most, m);
    for (double m : per_arc) wet_arcs += m > 0.1 * out / kSegments;
    // Brim-full: the water standing level with the rim, 2/3 pi R^3 rho; the
    // model's h is volume per unit area of the stone, so it counts the bowl
    // full at h = R everywhere, 2 pi R^3 rho (docs/physics.md, "Velocity
    // sharing": the capacity limit).
    const double brim_full = 1000 * 2.0 / 3.0 * M_PI * std::pow(kRadius, 3), model_full = 3 * brim_full;
    std::printf("bowl (R %.2f m, brim-full %.3f kg, %.3f kg in the model's h): holds %.3f kg (%.3f %.0f s before), "
                "%.0f%% of brim-full, %.0f%% of the model's; last %.0f s in %.4f kg, over the rim %.4f kg (%+.2f%%); "
                "%d of %d rim segments overflow (largest share %.3f); rms speed %.3f m/s\n",
                kRadius, brim_full, model_full, held, held0, window, 100 * held / brim_full, 100 * held / model_full,
                window, inflow, out, 100 * (out / inflow - 1), wet_arcs, kSegments, most / out, rms);
    // Filled: it holds a steady amount, more than half a second of inflow,
    // and near what the model counts as full (measured 66%; 29% before the
    // particles shared the film's velocity: the water was stirred at
    // 0.75 m/s rms and ran over the rim early). Against the true brim-full
    // volume that is over twice what the bowl holds: the model's capacity
    // limit, not a fill.
    EXPECT_GT(held, 0.5 * rate);
    EXPECT_GT(held / model_full, 0.5) << "fill fraction (of the model's full) when it overflows";
    EXPECT_LT(rms, 0.45) << "the water in the bowl is stirred";
    EXPECT_NEAR(held, held0, 0.05 * held) << "the bowl holds a steady amount";
    EXPECT_NEAR(out, inflow, 0.05 * inflow);
    EXPECT_GE(wet_arcs, 3 * kSegments / 4) << "overflow along at least 3/4 of the rim";
    std::filesystem::remove_all(dir);
}
