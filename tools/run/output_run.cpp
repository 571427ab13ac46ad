#include "run/output_run.hpp"

#include "output/output_error.hpp"
#include "run/frame_writer.hpp"
#include "run/snapshot_copy.hpp"
#include "run/snapshot_of.hpp"
#include "run/step_clock.hpp"
#include "run/write_queue.hpp"
#include "sim/state_file.hpp"

#include <spdlog/spdlog.h>

#include <string>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

namespace fountain {

namespace {

// A checkpoint saved but not yet the folder's: hidden, one name per frame
// (a later checkpoint must not overwrite one whose frames are still queued).
fs::path pending_checkpoint(const fs::path& out, int frame) {
    return out / (output::frame_name(".checkpoint-", frame) + ".state");
}

// Pending checkpoints a killed run left behind (never read: only
// OUT/checkpoint.state is resumed from).
void remove_pending_checkpoints(const fs::path& out) {
    std::error_code ec;
    std::vector<fs::path> stale;
    for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.rfind(".checkpoint-", 0) == 0 && it->path().extension() == ".state") stale.push_back(it->path());
    }
    for (const fs::path& p : stale) fs::remove(p, ec);
}

// The frame a saved state is at, or -1 if the file cannot be read as one
// (a damaged checkpoint is refused with its own error when resumed from).
int64_t state_frame(const fs::path& path) {
    try {
        StateReader r(path.string());
        StateCursor clock = r.section("clock");
        clock.value<uint64_t>("the step");
        return clock.value<int64_t>("the frame");
    } catch (const std::exception&) {
        return -1;
    }
}

}  // namespace

OutputRun::OutputRun(Simulation& sim, Settings settings) : sim_(sim), settings_(std::move(settings)) {
    check_output_support(sim_);  // before the folder or any file is made
    std::error_code ec;
    fs::create_directories(settings_.out, ec);
    if (ec || !fs::is_directory(settings_.out))
        throw output::OutputError("cannot create the output folder " + settings_.out.string() + ": " + ec.message());
    writer_ = std::make_unique<output::FrameWriter>(effective_output(sim_), settings_.out,
                                                    run_info_of(sim_, settings_.last_frame), snapshot_of(sim_));
    // The previews are rendered and encoded on a thread of their own, after
    // the writer thread has written the frame's other files (what they draw
    // comes from those): the two stages work on two frames at once. The
    // renderer is made on the thread that renders and ends there (the
    // queue's last act); made now, so a renderer that cannot be made is
    // an error before any file of the run's frames.
    preview_queue_ = std::make_unique<WriteQueue>(writer_->writes_previews() ? settings_.write_queue : 0,
                                                  [w = writer_.get()] { w->close_renderer(); });
    queue_ = std::make_unique<WriteQueue>(settings_.write_queue);
    preview_queue_->push([w = writer_.get()] { w->open_renderer(); });
    preview_queue_->drain();
    remove_pending_checkpoints(settings_.out);
    // A run keeps the records of the frames before its first one only, so
    // a checkpoint an older run left in the folder at a later frame (or any,
    // for a run from frame 0) no longer matches stats.jsonl.part: removed
    // before that file is started again, so a kill before this run's first
    // checkpoint cannot leave it to be resumed from. One at or before the
    // first frame (the state this run resumes from, say) stays.
    const fs::path old_checkpoint = settings_.out / "checkpoint.state";
    if (fs::exists(old_checkpoint, ec) && (sim_.frame() == 0 || state_frame(old_checkpoint) > sim_.frame())) {
        if (!fs::remove(old_checkpoint, ec) || ec)
            throw output::OutputError("cannot remove the older " + old_checkpoint.string() + " (this run starts at frame " +
                                      std::to_string(sim_.frame()) + "): " + ec.message());
        spdlog::info("removed the older {}: this run starts at frame {}", old_checkpoint.string(), sim_.frame());
    }
    // A run that starts past frame 0 (resumed from a state, or continuing)
    // keeps the folder's records of the frames before it.
    stats_ = std::make_unique<StatsFile>(settings_.out, stats_before(settings_.out, sim_.frame()));
    timings_.write_queue = queue_->capacity();
}

OutputRun::~OutputRun() {
    // The frames already queued are written (as they would have been in
    // line) before the stats file decides what it keeps: the writer's
    // first, as its frames queue their previews.
    for (WriteQueue* q : {queue_.get(), preview_queue_.get()})
        if (std::exception_ptr failed = q->close()) try {
                std::rethrow_exception(failed);
            } catch (const std::exception& e) {
                spdlog::error("writing the outputs of an abandoned run: {}", e.what());
            } catch (...) {
                spdlog::error("writing the outputs of an abandoned run failed");
            }
    // Abandoned (an error) with a checkpoint in the folder: keep the records
    // for --resume OUT/checkpoint.state, as a killed run does.
    std::error_code ec;
    if (stats_ && !finished_ && settings_.checkpoint_every > 0 && fs::exists(settings_.out / "checkpoint.state", ec))
        stats_->keep();
}

void OutputRun::run(const Hooks& hooks) {
    ScopedSeconds wall(timings_.wall);
    StepClock clock(sim_);
    struct Tally {  // the clock's and the queue's seconds reach the timings however the loop ends
        const StepClock& clock;
        WriteQueue &queue, &previews;
        RunTimings& t;
        double thread_cpu = thread_cpu_seconds(), process_cpu = process_cpu_seconds();
        ~Tally() {
            t.modules = clock.modules();
            t.host = clock.host();
            t.waiting = queue.waited();
            t.cpu_simulation_thread += thread_cpu_seconds() - thread_cpu;
            t.cpu_process += process_cpu_seconds() - process_cpu;
            t.cpu_writer_thread = queue.cpu();
            t.cpu_preview_thread = previews.cpu();
        }
    } tally{clock, *queue_, *preview_queue_, timings_};
    const bool in_line = queue_->capacity() == 0;
    const int every = settings_.checkpoint_every, end = settings_.last_frame;
    for (int f = sim_.frame(); f < end && !(hooks.stop && hooks.stop()); ++f) {
        clock.step_frame();
        ++timings_.frames;
        std::string record;
        {
            ScopedSeconds t(timings_.stats);
            record = StatsFile::line_of(sim_.stats());  // a NaN stops the run here, before the frame's files
        }
        if (in_line) {
            {
                ScopedSeconds t(queued_.stats, &queued_cpu_.stats);
                stats_->write(record);
            }
            writer_->write(snapshot_of(sim_, writer_->reads_films()));
        } else {
            std::shared_ptr<const SnapshotCopy> copy;
            if (writer_->writes(sim_.frame())) {
                ScopedSeconds t(timings_.snapshot);
                output::Snapshot frame_only{sim_.frame(), sim_.time(), {}, {}, {}, {}, {}};  // enough for the manifest
                copy = std::make_shared<const SnapshotCopy>(writer_->reads_state() ? snapshot_of(sim_, writer_->reads_films()) : frame_only);
            }
            queue_->push([this, record = std::move(record), copy] {
                {
                    ScopedSeconds t(queued_.stats, &queued_cpu_.stats);
                    stats_->write(record);
                }
                if (!copy) return;
                if (std::shared_ptr<const output::FrameWriter::Water> water = writer_->write_files(copy->view()))
                    preview_queue_->push([this, copy, water] { writer_->write_preview(copy->view(), *water); });
            });
        }
        if (every > 0 && (f + 1) % every == 0 && f + 1 < end) checkpoint(f + 1);
        if (hooks.stepped) hooks.stepped();
        if (hooks.after_frame) {
            drain();
            hooks.after_frame();
        }
    }
}

void OutputRun::drain() {
    queue_->drain();  // its frames have queued their previews
    preview_queue_->drain();
}

void OutputRun::checkpoint(int frame) {
    // The records up to this frame reach stats.jsonl.part before the state
    // becomes OUT/checkpoint.state (save_state writes a temporary file and
    // renames it): a run killed at any moment resumes from the last whole
    // checkpoint, finds its records, and rewrites every later record and
    // frame file with the same bytes.
    const fs::path final_path = settings_.out / "checkpoint.state";
    ScopedSeconds t(timings_.checkpoints);
    if (queue_->capacity() == 0) {
        stats_->flush();
        sim_.save_state(final_path.string());
        return;
    }
    // Saved now (the simulation moves on), claimed once the writer has
    // written every frame up to this one.
    const fs::path pending = pending_checkpoint(settings_.out, frame);
    sim_.save_state(pending.string());
    queue_->push([this, pending, final_path] {
        preview_queue_->drain();  // the previews of the frames before it too
        ScopedSeconds t(queued_.checkpoints, &queued_cpu_.checkpoints);
        stats_->flush();
        std::error_code ec;
        fs::rename(pending, final_path, ec);
        if (ec) throw output::OutputError("cannot rename " + pending.string() + " to " + final_path.string() + ": " +
                                          ec.message());
    });
}

void OutputRun::finish() {
    ScopedSeconds wall(timings_.wall);
    const double thread_cpu = thread_cpu_seconds(), process_cpu = process_cpu_seconds();
    drain();  // the last frames
    timings_.waiting = queue_->waited();
    timings_.cpu_writer_thread = queue_->cpu();
    timings_.cpu_preview_thread = preview_queue_->cpu();
    WriterTimings& w = timings_.writer;
    w = writer_->timings();
    w.stats = queued_.stats;
    w.checkpoints = queued_.checkpoints;
    WriterTimings& c = timings_.writer_cpu;
    c = writer_->cpu_timings();
    c.stats = queued_cpu_.stats;
    c.checkpoints = queued_cpu_.checkpoints;
    ScopedSeconds t(timings_.finish);
    writer_->finish();
    stats_->commit();
    finished_ = true;
    timings_.cpu_simulation_thread += thread_cpu_seconds() - thread_cpu;
    timings_.cpu_process += process_cpu_seconds() - process_cpu;
}

}  // namespace fountain
