// fountain-engine: run a scene, validate it, or list the plugins.
#include "output/output_error.hpp"
#include "run/output_run.hpp"
#include "run/snapshot_of.hpp"
#include "sim/simulation.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace fs = std::filesystem;
using fountain::Simulation;

namespace {

enum Exit { kOk = 0, kRuntime = 1, kScene = 2, kPlugin = 3, kOutput = 4, kUsage = 64 };

// Why --save-state could not write its file at the end of the run, asked
// before the run so that hours of stepping are not lost to a typo ("" if
// it can: the file is written beside its final name and renamed).
std::string state_path_problem(const std::string& path) {
    if (path.empty()) return "";
    std::error_code ec;
    const fs::path file(path), dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
    if (fs::is_directory(file, ec)) return "is a folder; give the name of the file to write";
    if (!fs::is_directory(dir, ec)) return "its folder " + dir.string() + " does not exist";
    if (access(dir.c_str(), W_OK | X_OK) != 0) return "its folder " + dir.string() + " cannot be written";
    return "";
}

// SIGINT/SIGTERM: the run finishes the frame it is in, writes every file
// whole (and the state, with --save-state) and exits 128 + the signal. A
// second signal ends the process at once.
volatile std::sig_atomic_t g_stop_signal = 0;
void on_stop_signal(int sig) {
    g_stop_signal = sig;
    std::signal(sig, SIG_DFL);
}

std::string module_summary(const Simulation& sim) {
    std::string s;
    for (fountain::Module* m : sim.modules())
        if (m->particles()) s += fmt::format(" {}={}", m->name(), m->particles()->size());
    return s;
}

std::string format_duration(double seconds) {
    if (seconds < 0 || !std::isfinite(seconds)) return "--";
    int s = static_cast<int>(seconds + 0.5);
    return s >= 60 ? fmt::format("{}m{:02d}s", s / 60, s % 60) : fmt::format("{}s", s);
}

int list_plugins(const fountain::Options& opt, bool json) {
    nlohmann::json types = fountain::module_types_json(opt);
    if (json) {
        std::cout << types.dump(2) << "\n";
        return kOk;
    }
    for (const auto& t : types) {
        std::cout << fmt::format("{} {} ({}, {} module) from {}\n", t["type"].get<std::string>(),
                                 t["version"].get<std::string>(), t["id"].get<std::string>(),
                                 t["kind"].get<std::string>(), t["path"].get<std::string>());
        if (!t["doc"].get<std::string>().empty()) std::cout << "  " << t["doc"].get<std::string>() << "\n";
        for (const auto& p : t["parameters"]) {
            std::string def = p["default"].is_null() ? (p.contains("required") ? "required" : "optional")
                                                     : "default " + p["default"].get<std::string>();
            std::string unit = p["unit"].get<std::string>();
            std::string range = p.contains("range") ? fmt::format(" in [{}, {}]", p["range"][0].get<double>(),
                                                                  p["range"][1].get<double>())
                                                    : "";
            std::cout << fmt::format("    {:<28} {:<20} {}{}{}  {}\n", p["path"].get<std::string>(),
                                     p["types"].get<std::string>(), def, unit.empty() ? "" : " " + unit, range,
                                     p["doc"].get<std::string>());
        }
        for (const auto& p : t["ports"])
            std::cout << fmt::format("    port {} ({}, default peers: {})  {}\n", p["name"].get<std::string>(),
                                     p["kind"].get<std::string>(), p["default_peers"].get<std::string>(),
                                     p["doc"].get<std::string>());
    }
    return kOk;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Fountain: water of fountain installations, from composed fluid modules"};
    std::vector<std::string> plugins, overrides;
    std::string out_dir, scene, resume, save_state;
    int frames = -1, threads = 0, checkpoint_every = 0, write_queue = 2;
    std::string seed;  // text: CLI11 would clamp a seed beyond int64 without a word
    bool quiet = false, check = false, list = false, json = false, version = false;
    app.add_option("--plugins", plugins, "plugin files or folders (comma separated; also FOUNTAIN_PLUGIN_PATH)")
        ->delimiter(',')
        ->allow_extra_args(false);
    app.add_option("--out", out_dir, "output folder (default: the scene's output.dir)");
    app.add_option("--frames", frames, "number of frames (default: duration x frame_rate)")->check(CLI::NonNegativeNumber);
    app.add_option("--seed", seed, "random seed in [0, 2^53] (overrides simulation.seed)");
    app.add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
    app.add_option("--set", overrides, "override a scene value: path.to.key=value (repeatable)")
        ->allow_extra_args(false);
    app.add_option("--resume", resume, "continue from a state saved by --save-state (same scene; a longer "
                                       "simulation.duration runs further)");
    app.add_option("--save-state", save_state, "at the end, save the whole state to this file for --resume");
    app.add_option("--checkpoint-every", checkpoint_every,
                   "every N frames, save the state to OUT/checkpoint.state (atomically) for --resume")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--write-queue", write_queue,
                   "frames that may wait for the output writer while the simulation steps on (default 2; 0 writes "
                   "each frame before the next is stepped)")
        ->check(CLI::Range(0, 64));
    app.add_flag("--quiet", quiet, "no progress output");
    app.add_flag("--check", check, "validate the scene and exit");
    app.add_flag("--list-plugins", list, "list module types, versions and parameter schemas");
    app.add_flag("--json", json, "with --list-plugins: machine-readable output");
    app.add_flag("--version", version, "print the version");
    app.add_option("scene", scene, "scene file (YAML)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? kOk : kUsage;
    }

    auto logger = spdlog::stderr_color_mt("fountain");
    spdlog::set_default_logger(logger);
    spdlog::set_pattern("%^%l%$: %v");
    if (quiet) spdlog::set_level(spdlog::level::warn);

    if (version) {
        std::cout << "fountain-engine " << FOUNTAIN_VERSION << " (plugin ABI " << FTN_ABI_MAJOR << "." << FTN_ABI_MINOR
                  << "." << FTN_ABI_PATCH << ")\n";
        return kOk;
    }
    fountain::Options opt;
    opt.plugin_paths = plugins;
    opt.threads = threads;
    opt.overrides = overrides;
    if (!seed.empty()) {
        errno = 0;
        char* end = nullptr;
        const unsigned long long v = std::strtoull(seed.c_str(), &end, 10);
        if (seed.find_first_not_of("0123456789") != std::string::npos || *end || errno == ERANGE || v > (1ull << 53)) {
            std::cerr << "error: --seed " << seed << ": expected a whole number in [0, 2^53 = " << (1ull << 53) << "]\n";
            return kScene;
        }
        opt.seed = v;
    }

    try {
        if (list) return list_plugins(opt, json);
        if (scene.empty()) {
            std::cerr << "error: no scene file given (see --help)\n";
            return kUsage;
        }
        auto sim = Simulation::load(scene, opt);
        fountain::check_output_support(*sim);
        if (!resume.empty()) sim->load_state(resume);
        if (!save_state.empty() || checkpoint_every > 0) sim->check_restartable();  // before the run, not after it
        if (std::string why = state_path_problem(save_state); !why.empty()) {
            std::cerr << "error: --save-state " << save_state << ": " << why << "\n";
            return kOutput;
        }
        if (check) {
            if (!quiet) std::cout << scene << ": ok (" << sim->modules().size() << " modules)\n";
            return kOk;
        }

        fs::path out = out_dir.empty() ? fs::path(sim->output().dir) : fs::path(out_dir);
        std::error_code ec;
        fs::create_directories(out, ec);
        if (ec || !fs::is_directory(out)) {
            std::cerr << "error: cannot create the output folder " << out << ": " << ec.message() << "\n";
            return kOutput;
        }
        std::signal(SIGINT, on_stop_signal);  // before any file is opened
        std::signal(SIGTERM, on_stop_signal);
        const int first = sim->frame();
        const int total = frames >= 0 ? first + frames : sim->frame_count();
        fountain::OutputRun run(*sim, {out, total, checkpoint_every, write_queue});
        if (total <= first && !quiet)
            spdlog::warn("nothing to run: the state is at frame {} and the scene ends at frame {} (raise "
                         "simulation.duration or give --frames)",
                         first, total);
        bool tty = isatty(STDERR_FILENO) && !quiet;
        auto t0 = std::chrono::steady_clock::now();
        int last_percent = -1;
        fountain::OutputRun::Hooks hooks;
        hooks.stop = [] { return g_stop_signal != 0; };
        hooks.stepped = [&] {  // the frame is stepped; its files may still be in the writer's queue
            const int done = sim->frame();
            double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            double eta = elapsed / (done - first) * (total - done);
            if (tty) {
                int width = 30, filled = width * done / std::max(total, 1);
                std::fprintf(stderr, "\r[%s%s] frame %d/%d t=%.2fs%s ETA %s   ", std::string(filled, '#').c_str(),
                             std::string(width - filled, '-').c_str(), done, total, sim->time(),
                             module_summary(*sim).c_str(), format_duration(eta).c_str());
            } else if (!quiet) {
                int percent = 100 * done / std::max(total, 1);
                if (percent / 10 != last_percent / 10 || done == total) {
                    last_percent = percent;
                    spdlog::info("frame {}/{} t={:.2f}s{} elapsed {}", done, total, sim->time(), module_summary(*sim),
                                 format_duration(elapsed));
                }
            }
        };
        run.run(hooks);
        if (tty) std::fprintf(stderr, "\n");
        run.finish();
        if (!save_state.empty()) sim->save_state(save_state);
        if (g_stop_signal) {
            spdlog::warn("stopped by signal {} after frame {}: the files written are whole{}", int(g_stop_signal),
                         sim->frame(), save_state.empty() ? "" : "; --resume " + save_state + " continues");
            return 128 + g_stop_signal;
        }
        fountain::Ledger l = sim->ledger();
        if (!quiet)
            spdlog::info("done: {} frames in {} -> {} (emitted {:.6g} kg, imbalance {:.2e})", std::max(total - first, 0),
                         format_duration(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()),
                         out.string(), l.emitted, l.imbalance());
        // Where the wall time went (the simulation's modules, the outputs).
        if (!quiet) {
            std::istringstream lines(run.timings().summary());
            for (std::string line; std::getline(lines, line);) spdlog::info("{}", line);
        }
        return kOk;
    } catch (const fountain::SceneError& e) {
        std::cerr << e.what() << "\n";
        return kScene;
    } catch (const fountain::PluginError& e) {
        std::cerr << "error: " << e.what() << "\n";
        return kPlugin;
    } catch (const fountain::output::OutputError& e) {
        std::cerr << "error: " << e.what() << "\n";
        return kOutput;
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return kRuntime;
    }
}
