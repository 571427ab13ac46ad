// A run that writes its outputs: the one loop behind `fountain-engine
// --out` and Python's sim.run(out=...). In order:
//   1. the scene's outputs are checked against this build (SceneError);
//   2. the output folder is made and the frame writer set up (the manifest
//      without frames, the geometry; OutputError for a refused setting);
//   3. the folder's stats.jsonl records of the frames up to the run's first
//      frame are kept (a resumed or continued run), then stats.jsonl.part
//      is opened (after the writer: a refused setting leaves no file); a
//      run first removes an older OUT/checkpoint.state whose records it
//      does not keep (any, from frame 0; one at a later frame than its
//      first, when resumed or continued);
//   4. every frame: step, its stats record, its files, a checkpoint when due;
//   5. finish(): the manifest with its frames, the video, stats.jsonl.
// The files of step 4 are written beside the simulation: each frame's
// stats record and a copy of its state (SnapshotCopy) go into a bounded
// queue (WriteQueue) that one writer thread works through in frame order;
// the writer queues each frame's preview (FrameWriter::write_preview) for
// a second thread, the renderer's, in a bounded queue of its own, so the
// files are the same bytes as when written in line. A checkpoint
// is saved under a hidden name and becomes OUT/checkpoint.state on the
// writer thread, after the records and files (previews included) of every
// frame before it: it never claims a frame that is still in a queue. An error of the writer
// comes out of run() or finish() as it would in line (the frame's files are
// written under temporary names, so none is left half-written).
// Without finish() (an error) the temporary stats file is removed, unless
// the run saves checkpoints and OUT/checkpoint.state exists: then it stays,
// as a killed run's does, so --resume OUT/checkpoint.state keeps its records.
#pragma once

#include "output/stats_file.hpp"
#include "run/run_timings.hpp"
#include "sim/simulation.hpp"

#include <filesystem>
#include <functional>
#include <memory>

namespace fountain {

namespace output {
class FrameWriter;
}
class WriteQueue;

class OutputRun {
public:
    struct Settings {
        std::filesystem::path out;  // the output folder
        int last_frame = 0;         // the run ends when the simulation is at this frame
        int checkpoint_every = 0;   // > 0: OUT/checkpoint.state every N frames (counted from frame 0)
        // Frames that may wait for the writer while the simulation steps on;
        // 0 writes each frame's files before the next frame is stepped.
        int write_queue = 2;
    };
    // Called between frames: `stop` before each frame (true ends the run
    // early; finish() still writes every file whole), `stepped` once the
    // frame is stepped and queued for writing (its files may not be written
    // yet), `after_frame` once the frame's files are written (the run waits
    // for the writer to get there). Any may throw to abandon the run.
    struct Hooks {
        std::function<bool()> stop;
        std::function<void()> stepped;
        std::function<void()> after_frame;
    };

    // Steps 1-3. The simulation must outlive the run.
    OutputRun(Simulation& sim, Settings settings);
    // An abandoned run still writes the frames it queued (unless writing
    // failed), so the files on disk are those of every frame stepped.
    ~OutputRun();
    OutputRun(const OutputRun&) = delete;
    OutputRun& operator=(const OutputRun&) = delete;

    // Step 4, from the simulation's frame to last_frame (no frame if it is
    // there already or beyond).
    void run(const Hooks& hooks = {});
    // Step 5.
    void finish();

    const std::filesystem::path& out_dir() const { return settings_.out; }
    // Where the wall time went (complete after finish()).
    const RunTimings& timings() const { return timings_; }

private:
    void checkpoint(int frame);
    void drain();  // until every frame queued so far is written, previews included

    Simulation& sim_;
    Settings settings_;
    std::unique_ptr<output::FrameWriter> writer_;
    std::unique_ptr<StatsFile> stats_;
    // After writer_ and stats_: their jobs use them; the writer's jobs queue
    // the previews' (the preview queue goes last).
    std::unique_ptr<WriteQueue> preview_queue_;
    std::unique_ptr<WriteQueue> queue_;
    WriterTimings queued_, queued_cpu_;  // the stats and checkpoint jobs' seconds (writer thread): wall, CPU
    RunTimings timings_;
    bool finished_ = false;
};

}  // namespace fountain
