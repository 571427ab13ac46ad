#include "run/run_timings.hpp"

#include <fmt/format.h>

#include <ctime>

namespace fountain {

namespace {
double cpu_clock(clockid_t id) {
    timespec t{};
    clock_gettime(id, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
}  // namespace

double thread_cpu_seconds() { return cpu_clock(CLOCK_THREAD_CPUTIME_ID); }
double process_cpu_seconds() { return cpu_clock(CLOCK_PROCESS_CPUTIME_ID); }

double RunTimings::simulation() const {
    double s = host;
    for (const auto& [_, seconds] : modules) s += seconds;
    return s;
}

std::string RunTimings::summary() const {
    std::string per_module;
    for (const auto& [name, seconds] : modules) per_module += fmt::format("{} {:.2f}, ", name, seconds);
    std::string s = fmt::format(
        "time: wall {:.2f} s for {} frames: simulation {:.2f} s ({}host {:.2f}), stats {:.2f}, snapshots {:.2f}, "
        "checkpoints {:.2f}, {} {:.2f}, finish {:.2f}\n",
        wall, frames, simulation(), per_module, host, stats, snapshot, checkpoints,
        write_queue > 0 ? "waiting for the writer" : "writing", write_queue > 0 ? waiting : writer.total(), finish);
    // Each writer stage as wall / CPU seconds of the thread that wrote.
    const WriterTimings &w = writer, &c = writer_cpu;
    s += fmt::format("time: {} {:.2f} s (CPU {:.2f} s): spray surfacing {:.2f}/{:.2f}, spray files {:.2f}/{:.2f}, "
                     "film layers {:.2f}/{:.2f}, preview {:.2f}/{:.2f}, PNG encoding {:.2f}/{:.2f}, other files "
                     "{:.2f}/{:.2f}, stats {:.2f}/{:.2f}, checkpoints {:.2f}/{:.2f} (wall/CPU)",
                     write_queue > 0 ? fmt::format("writer beside the simulation (up to {} frames queued)", write_queue)
                                     : std::string("writing in line (part of the simulation thread's wall)"),
                     w.total(), c.total(), w.surfacing, c.surfacing, w.spray_files, c.spray_files, w.film, c.film,
                     w.preview, c.preview, w.encoding, c.encoding, w.other_files, c.other_files, w.stats, c.stats,
                     w.checkpoints, c.checkpoints);
    s += fmt::format("\ntime: CPU {:.2f} s: simulation thread {:.2f}, writer thread {:.2f}, preview thread {:.2f}, "
                     "other threads (TBB's workers, the renderer's) {:.2f}",
                     cpu_process, cpu_simulation_thread, cpu_writer_thread, cpu_preview_thread,
                     cpu_process - cpu_simulation_thread - cpu_writer_thread - cpu_preview_thread);
    return s;
}

}  // namespace fountain
