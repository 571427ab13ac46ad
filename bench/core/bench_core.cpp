// The core's per-step overhead at 100k particles (issue 2, "Speed": under 2%
// of a step).
//
// Method. Every benchmark steps a whole Simulation built from a scene, so the
// host's full path runs: emitters, the step calls, fate routing and
// compaction, staging and insertion of hand-overs, entry claims. The module
// callbacks (step, insert, claim) of every module are wrapped with a timer,
// so each step splits into
//     plugin time = time inside module callbacks
//     host time   = the rest of Simulation::step()
// in the same run, which keeps the ratio meaningful on a loaded machine.
//
//   Host/*      trivial modules (bench_null_plugin.cpp), 100k particles in a
//               steady state: the host's cost in absolute terms, case by case.
//   Spray/*     the built-in spray module, 100k particles falling into the
//               wedge fountain's basin (Bullet casts, bounces, resting
//               contact), fed by an emitter and culled by max_age: a real
//               particle step, and the host's share of it.
//   Stats       Simulation::stats() (ledger + per-module masses) at 100k,
//               which the CLI calls once per frame (every 10 steps).
//   Store/*     the ParticleStore passes the host runs per step, including
//               the store's removal (Store_Remove).
//
//   bench_core --benchmark_counters_tabular=true
#include "sim/particle_store.hpp"
#include "sim/simulation.hpp"

#include <algorithm>
#include <fountain/random.h>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <chrono>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

constexpr size_t kN = 100000;
constexpr double kDt = 1.0 / 240;
constexpr double kLifetime = 1.0;                  // s: 417 particles leave and arrive per step
constexpr double kParticleMass = 1e-5;             // kg
constexpr double kRate = kN * kParticleMass / kLifetime;  // kg/s that keeps kN alive

// --- Timing wrappers around the module callbacks ---------------------------

double g_plugin_seconds = 0;
std::map<void*, ftn_module_desc> g_original;  // instance -> its callbacks before wrapping

struct Timer {
    Clock::time_point t0 = Clock::now();
    ~Timer() { g_plugin_seconds += std::chrono::duration<double>(Clock::now() - t0).count(); }
};

ftn_status timed_step(void* inst, const ftn_step_info* i, ftn_particles* p, char* e, size_t n) {
    Timer t;
    return g_original.at(inst).step(inst, i, p, e, n);
}
ftn_status timed_insert(void* inst, const ftn_insert_info* i, ftn_particles* p, size_t first, size_t count, char* e,
                        size_t n) {
    Timer t;
    return g_original.at(inst).insert(inst, i, p, first, count, e, n);
}
ftn_status timed_claim(void* inst, const ftn_claim_info* i, ftn_particles* p, uint32_t* c, size_t* k, char* e,
                       size_t n) {
    Timer t;
    return g_original.at(inst).claim(inst, i, p, c, k, e, n);
}

// Module::desc() is a const view of the module's own copy of its
// descriptor; the benchmark swaps the callbacks of that copy for timed ones.
void wrap_callbacks(fountain::Simulation& sim) {
    for (fountain::Module* m : sim.modules()) {
        auto& d = const_cast<ftn_module_desc&>(m->desc());
        g_original[m->instance()] = d;
        d.step = timed_step;
        if (d.insert) d.insert = timed_insert;
        if (d.claim) d.claim = timed_claim;
    }
}

std::unique_ptr<fountain::Simulation> load(const std::string& yaml, int threads) {
    fountain::Options o;
    o.plugin_paths = {FOUNTAIN_BENCH_PLUGIN_DIR};
    o.threads = threads;
    auto sim = fountain::Simulation::from_yaml(yaml, "bench.yaml", FOUNTAIN_SCENE_DIR, o);
    wrap_callbacks(*sim);
    return sim;
}

// Steps the simulation in the benchmark loop and reports per-step figures.
void run_steps(benchmark::State& state, fountain::Simulation& sim, const char* module) {
    g_plugin_seconds = 0;
    double total = 0;
    for (auto _ : state) {
        auto t0 = Clock::now();
        sim.step();
        total += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    const double it = static_cast<double>(state.iterations());
    const double plugin = g_plugin_seconds / it, step = total / it;
    state.counters["particles"] = static_cast<double>(sim.module(module)->particles()->size());
    state.counters["step_ms"] = step * 1e3;
    state.counters["plugin_ms"] = plugin * 1e3;
    state.counters["host_ms"] = (step - plugin) * 1e3;
    state.counters["host_%"] = 100.0 * (step - plugin) / step;
}

// kN particles uniformly in [0, 1]^3 at rest, ages uniform in [0, kLifetime)
// so that they leave at an even rate.
void preload(fountain::Simulation& sim, const std::string& module, double z0 = 0.0) {
    std::vector<double> x(3 * kN), v(3 * kN, 0.0), m(kN, kParticleMass);
    for (size_t i = 0; i < kN; ++i)
        for (int k = 0; k < 3; ++k) x[3 * i + k] = ftn_random_uniform(11, 0, i, 0, k) + (k == 2 ? z0 : 0.0);
    sim.emit(module, kN, x.data(), v.data(), m.data());
    fountain::ParticleStore& s = *sim.module(module)->particles();
    size_t age = s.find("age");
    auto* a = static_cast<double*>(s.data(age));
    for (size_t i = 0; i < s.size(); ++i) a[i] = kLifetime * ftn_random_uniform(11, 1, i, 0, 0);
}

std::string header() {
    return fmt::format(R"(fountain: 1
simulation: {{dt: {}, frame_rate: 24, duration: 1000, seed: 1,
             bounds: {{min: [-10, -10, -10], max: [10, 10, 10]}}}}
output: {{preview: false}}
)",
                       kDt);
}

std::string emitter(const std::string& name, const std::string& module, double z, double rate) {
    return fmt::format(R"(  {}: {{module: {}, shape: disk, center: [0.5, 0.5, {}], radius: 0.5,
        rate: {}, particle_mass: {}, velocity: [0, 0, 0]}}
)",
                       name, module, z, rate, kParticleMass);
}

// --- Host cost with trivial modules ----------------------------------------

// 100k particles, nothing arrives or leaves: the step calls, fate reset, views.
void Host_Idle(benchmark::State& state) {
    auto sim = load(header() + "modules:\n  a: {type: bench_null}\ntransitions: []\n", 1);
    preload(*sim, "a");
    run_steps(state, *sim, "a");
}

// Steady state: an emitter adds 417 particles per step, 417 reach their
// lifetime and are culled: emission, fate routing, compaction.
void Host_Steady(benchmark::State& state) {
    auto sim = load(header() + fmt::format("modules:\n  a: {{type: bench_null, lifetime: {}}}\n", kLifetime) +
                        "transitions: []\nemitters:\n" + emitter("feed", "a", 0.5, kRate),
                    1);
    preload(*sim, "a");
    run_steps(state, *sim, "a");
}

// As Steady, and 417 per step leave through an exit port into module b
// (which culls them a step later): staging, shared-channel copy, insert.
void Host_Exit(benchmark::State& state) {
    auto sim = load(header() +
                        fmt::format("modules:\n  a: {{type: bench_null, lifetime: {}, exit_age: {}}}\n"
                                    "  b: {{type: bench_null, lifetime: 0}}\n",
                                    kLifetime * 1.5, kLifetime * 0.999) +
                        "transitions: [{from: a, to: b, on: out}]\nemitters:\n" + emitter("feed", "a", 0.5, kRate),
                    1);
    preload(*sim, "a");
    run_steps(state, *sim, "a");
}

// As Steady, plus an entry transition a -> pool: every step the host offers
// all 100k candidates to the field's claim(), which takes the 417 emitted
// below its level (a second emitter): the claim plumbing and compaction.
void Host_Entry(benchmark::State& state) {
    auto sim = load(header() +
                        fmt::format("modules:\n  a: {{type: bench_null, lifetime: {}}}\n"
                                    "  pool: {{type: bench_pool, level: -0.5}}\n",
                                    kLifetime) +
                        "transitions: [{from: a, to: pool, on: catch}]\nemitters:\n" +
                        emitter("feed", "a", 0.5, kRate) + emitter("sink", "a", -1.0, kRate),
                    1);
    preload(*sim, "a");
    run_steps(state, *sim, "a");
}

// --- A real particle step: spray at 100k ---------------------------------------

// Drops thrown up from a disk over the wedge fountain's basin fall in,
// bounce and come to rest; max_age = 1 s culls them, so ~100k stay alive.
std::unique_ptr<fountain::Simulation> spray_scene(int threads) {
    std::string yaml = header() + fmt::format(R"(geometry:
  basin: {{mesh: meshes/basin.obj, restitution: 0.1, friction: 0.5}}
modules:
  spray: {{type: spray, colliders: [basin], max_age: {}}}
transitions: []
emitters:
  jet: {{module: spray, shape: disk, center: [0, 0, 0.6], radius: 0.8, rate: {},
        particle_mass: {}, velocity: [0.3, 0, 2.5], speed_spread: 0.4}}
)",
                                              kLifetime, kRate, kParticleMass);
    // Bounds of the wedge fountain.
    yaml.replace(yaml.find("min: [-10, -10, -10]"), 20, "min: [-1.6, -1.6, -0.5]");
    yaml.replace(yaml.find("max: [10, 10, 10]"), 17, "max: [4.7, 1.6, 3.6]");
    auto sim = load(yaml, threads);
    // Warm up to the steady state (1 s of emission).
    for (int i = 0; i < static_cast<int>(kLifetime / kDt) + 24; ++i) sim->step();
    return sim;
}

void Spray(benchmark::State& state) {
    std::unique_ptr<fountain::Simulation> sim;
    try {
        sim = spray_scene(static_cast<int>(state.range(0)));
    } catch (const std::exception& e) {  // the spray plugin is not built
        state.SkipWithError(e.what());
        return;
    }
    run_steps(state, *sim, "spray");
}

// --- Per frame: the stats record (ledger, masses) -------------------------------

void Stats(benchmark::State& state) {
    auto sim = load(header() + "modules:\n  a: {type: bench_null}\ntransitions: []\n", 1);
    preload(*sim, "a");
    for (auto _ : state) benchmark::DoNotOptimize(sim->stats());
    state.counters["steps_per_frame"] = sim->steps_per_frame();
}

// --- The store's per-step passes ------------------------------------------------

fountain::ParticleStore make_store() {
    std::vector<ftn_channel_desc> extra = {{sizeof(ftn_channel_desc), "age", FTN_F64, 1, 0.0, ""}};
    fountain::ParticleStore s(extra);
    s.append(kN);
    return s;
}

void Store_ResetFate(benchmark::State& state) {
    auto s = make_store();
    for (auto _ : state) {
        s.reset_fate();
        benchmark::DoNotOptimize(s.fate());
    }
}

// 417 of 100k removed at spread-out indices (the steady-state loss per step),
// as route_exits removes them: holes filled from the end.
void Store_Remove(benchmark::State& state) {
    auto s = make_store();
    const size_t gone = static_cast<size_t>(kN * kDt / kLifetime);
    std::vector<size_t> removed;
    for (auto _ : state) {
        state.PauseTiming();
        s.append(kN - s.size());
        removed.clear();
        for (size_t j = 0; j < gone; ++j) removed.push_back((j * 7919 * 13) % kN);
        std::sort(removed.begin(), removed.end());
        removed.erase(std::unique(removed.begin(), removed.end()), removed.end());
        state.ResumeTiming();
        s.remove(removed);
    }
}

void Store_TotalMass(benchmark::State& state) {
    auto s = make_store();
    for (auto _ : state) benchmark::DoNotOptimize(s.total_mass());
}

}  // namespace

BENCHMARK(Host_Idle)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Host_Steady)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Host_Exit)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Host_Entry)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Spray)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Stats)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(Store_ResetFate)->Unit(benchmark::kMicrosecond);
BENCHMARK(Store_Remove)->Unit(benchmark::kMicrosecond);
BENCHMARK(Store_TotalMass)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
