// Where a run's wall time goes: the simulation (each module's step), the
// output writer's stages, and the time the simulation waited for the
// writer. Filled by OutputRun and FrameWriter; the CLI prints summary() at
// the end of a run. Wall-clock seconds, never written into an output file
// (the files stay the same bytes from run to run).
#pragma once

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace fountain {

// Seconds in the frame writer's stages, on whichever thread writes.
struct WriterTimings {
    double surfacing = 0;    // the spray level set (and its mesh, for spray_vdb.mesh) (OpenVDB)
    double spray_files = 0;  // writing spray_NNNN.vdb (and .ply)
    double film = 0;         // film layers: surfacing and their .ply
    double preview = 0;      // rendering the preview (OSMesa)
    double encoding = 0;     // encoding and writing the preview PNGs
    double other_files = 0;  // particles, pool meshes, wet-map atlases
    double stats = 0;        // stats.jsonl records
    double checkpoints = 0;  // making a saved state the folder's checkpoint
    double total() const {
        return surfacing + spray_files + film + preview + encoding + other_files + stats + checkpoints;
    }
};

struct RunTimings {
    std::vector<std::pair<std::string, double>> modules;  // each module's step, in step order
    double host = 0;         // the rest of a step: emitting, routing, claims, the ledger
    double stats = 0;        // building each frame's stats record
    double snapshot = 0;     // copying a frame for the writer
    double checkpoints = 0;  // saving the state (save_state)
    double waiting = 0;      // the simulation waiting for the writer (a full queue, hooks)
    double finish = 0;       // the last frames, the manifest, the video, stats.jsonl
    double wall = 0;         // run() and finish() together
    // CPU seconds of run() and finish(): the whole process, the calling
    // (simulation) thread, the writer thread, the preview thread (which
    // renders and encodes the previews beside the writer); the rest ran on
    // TBB's workers and the renderer's own threads.
    double cpu_process = 0, cpu_simulation_thread = 0, cpu_writer_thread = 0, cpu_preview_thread = 0;
    int frames = 0;          // frames stepped
    int write_queue = 0;     // frames that may wait for the writer (0: written in line)
    WriterTimings writer;
    // The CPU seconds of the thread that ran each stage (the writer's, the
    // preview's for the preview and its encoding) in the same stages (their
    // wall seconds above also count the time it waited for a core or for
    // the renderer's threads).
    WriterTimings writer_cpu;

    double simulation() const;
    // Three lines: the simulation thread's wall time, the writer's stages,
    // the CPU time.
    std::string summary() const;
};

// CPU seconds so far of the calling thread, and of the whole process.
double thread_cpu_seconds();
double process_cpu_seconds();

// Adds the seconds of its own lifetime to a counter, and the calling
// thread's CPU seconds in it to a second one when given.
class ScopedSeconds {
public:
    explicit ScopedSeconds(double& into, double* cpu_into = nullptr)
        : into_(into), cpu_into_(cpu_into), start_(std::chrono::steady_clock::now()),
          cpu_start_(cpu_into ? thread_cpu_seconds() : 0.0) {}
    ~ScopedSeconds() {
        into_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        if (cpu_into_) *cpu_into_ += thread_cpu_seconds() - cpu_start_;
    }
    ScopedSeconds(const ScopedSeconds&) = delete;
    ScopedSeconds& operator=(const ScopedSeconds&) = delete;

private:
    double& into_;
    double* cpu_into_;
    std::chrono::steady_clock::time_point start_;
    double cpu_start_;
};

}  // namespace fountain
