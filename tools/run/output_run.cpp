#include "run/output_run.hpp"

#include "output/output_error.hpp"
#include "run/frame_writer.hpp"
#include "run/snapshot_of.hpp"
#include "run/step_clock.hpp"

#include <chrono>
#include <string>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

namespace fountain {

OutputRun::OutputRun(Simulation& sim, Settings settings) : sim_(sim), settings_(std::move(settings)) {
    check_output_support(sim_);  // before the folder or any file is made
    std::error_code ec;
    fs::create_directories(settings_.out, ec);
    if (ec || !fs::is_directory(settings_.out))
        throw output::OutputError("cannot create the output folder " + settings_.out.string() + ": " + ec.message());
    writer_ = std::make_unique<output::FrameWriter>(effective_output(sim_), settings_.out,
                                                    run_info_of(sim_, settings_.last_frame), snapshot_of(sim_));
    // A run that starts past frame 0 (resumed from a state, or continuing)
    // keeps the folder's records of the frames before it.
    stats_ = std::make_unique<StatsFile>(settings_.out, stats_before(settings_.out, sim_.frame()));
}

OutputRun::~OutputRun() {
    // Abandoned (an error) with a checkpoint in the folder: keep the records
    // for --resume OUT/checkpoint.state, as a killed run does.
    std::error_code ec;
    if (stats_ && !finished_ && settings_.checkpoint_every > 0 && fs::exists(settings_.out / "checkpoint.state", ec))
        stats_->keep();
}

void OutputRun::run(const Hooks& hooks) {
    ScopedSeconds wall(timings_.wall);
    StepClock clock(sim_);
    struct Tally {  // the clock's seconds reach the timings however the loop ends
        const StepClock& clock;
        RunTimings& t;
        ~Tally() {
            t.modules = clock.modules();
            t.host = clock.host();
        }
    } tally{clock, timings_};
    const WriterTimings& written = writer_->timings();
    const int every = settings_.checkpoint_every, end = settings_.last_frame;
    for (int f = sim_.frame(); f < end && !(hooks.stop && hooks.stop()); ++f) {
        clock.step_frame();
        ++timings_.frames;
        {
            ScopedSeconds t(timings_.stats);
            stats_->write(sim_.stats());
        }
        writer_->write(snapshot_of(sim_));
        timings_.writer = written;
        if (every > 0 && (f + 1) % every == 0 && f + 1 < end) {
            ScopedSeconds t(timings_.checkpoints);
            // The records up to this frame reach stats.jsonl.part before the
            // state that follows them (save_state writes a temporary file and
            // renames it): a run killed at any moment resumes from the last
            // whole checkpoint, finds its records, and rewrites every later
            // record and frame file with the same bytes.
            stats_->flush();
            sim_.save_state((settings_.out / "checkpoint.state").string());
        }
        if (hooks.after_frame) hooks.after_frame();
    }
}

void OutputRun::finish() {
    ScopedSeconds wall(timings_.wall), t(timings_.finish);
    writer_->finish();
    stats_->commit();
    finished_ = true;
}

}  // namespace fountain
