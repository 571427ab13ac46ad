// sim.run() with and without an output folder (OutputRun, as the CLI), and
// render_preview.
#include "simulation.hpp"

#include "convert.hpp"
#include "output/output_error.hpp"
#include "run/output_run.hpp"
#include "run/snapshot_of.hpp"

#if defined(FOUNTAIN_PY_HAS_PREVIEW)
#include "output/png_io.hpp"
#include "preview/renderer.hpp"
#endif

#include <pybind11/numpy.h>

#include <cstring>

namespace fountain::python {

namespace {

// RunTimings as a dict: seconds (wall, except the "cpu" entries) and the
// CLI's three `time:` lines as "summary".
py::dict timings_dict(const RunTimings& t) {
    py::dict modules, writer, cpu, d;
    for (const auto& [name, seconds] : t.modules) modules[py::str(name)] = seconds;
    const WriterTimings& w = t.writer;
    writer["surfacing"] = w.surfacing, writer["spray_files"] = w.spray_files, writer["film"] = w.film;
    writer["preview"] = w.preview, writer["encoding"] = w.encoding, writer["other_files"] = w.other_files;
    writer["stats"] = w.stats, writer["checkpoints"] = w.checkpoints, writer["total"] = w.total();
    cpu["process"] = t.cpu_process, cpu["simulation_thread"] = t.cpu_simulation_thread;
    cpu["writer_thread"] = t.cpu_writer_thread, cpu["preview_thread"] = t.cpu_preview_thread;
    d["wall"] = t.wall, d["frames"] = t.frames, d["write_queue"] = t.write_queue;
    d["simulation"] = t.simulation(), d["modules"] = modules, d["host"] = t.host, d["stats"] = t.stats;
    d["snapshots"] = t.snapshot, d["checkpoints"] = t.checkpoints, d["waiting"] = t.waiting, d["finish"] = t.finish;
    d["writer"] = writer, d["cpu"] = cpu, d["summary"] = t.summary();
    return d;
}

}  // namespace

PySimulation::PySimulation(std::unique_ptr<Simulation> sim) : sim_(std::move(sim)) {}
PySimulation::~PySimulation() = default;

void PySimulation::run(std::optional<int> frames, py::object out) {
    Busy busy(*this, "run");
    run_timings_ = py::none();
    int total = frames ? *frames : std::max(0, sim_->frame_count() - sim_->frame());
    if (total < 0) throw py::value_error("frames must be >= 0");
    if (py::isinstance<py::bool_>(out)) out = out.cast<bool>() ? py::object(py::str(sim_->output().dir)) : py::none();
    // After each frame, with the GIL: the exporter hooks, then Ctrl-C.
    auto after_frame = [&] {
        if (!exporters_.empty()) {
            std::vector<py::object> hooks = exporters_;
            py::object s = self();
            int frame = sim_->frame();
            for (const py::object& h : hooks) call_hook("exporter", h, [&] { h(s, frame); });
        }
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    };
    if (out.is_none()) {
        for (int f = 0; f < total; ++f) {
            engine([&] { sim_->step_frame(); });
            try {
                after_frame();
            } catch (const HookFailed&) {
                raise_pending();
            }
        }
        return;
    }
    // Writing what the CLI writes, as the CLI does (earlier stats records
    // kept when the run starts past frame 0, after load_state or a run()).
    OutputRun run(*sim_, {fspath(out), sim_->frame() + total, 0});
    // Exporters run once the frame's files are written (the run waits for
    // the writer then); Ctrl-C is checked as soon as a frame is stepped.
    OutputRun::Hooks hooks;
    if (!exporters_.empty())
        hooks.after_frame = [&] {
            py::gil_scoped_acquire gil;
            after_frame();
        };
    else
        hooks.stepped = [&] {
            py::gil_scoped_acquire gil;
            after_frame();
        };
    engine([&] {
        run.run(hooks);
        run.finish();
    });
    run_timings_ = timings_dict(run.timings());
}

py::object PySimulation::render_preview(py::object path, std::optional<int> width, std::optional<int> height) {
    check_access();
#if defined(FOUNTAIN_PY_HAS_PREVIEW)
    PreviewSettings ps = sim_->output().preview;
    if (width) ps.width = *width;
    if (height) ps.height = *height;
    if (ps.width < 1 || ps.height < 1 || ps.width > 16384 || ps.height > 16384)
        throw py::value_error("render_preview: width and height must be in 1..16384");
    std::optional<std::string> file;
    if (!path.is_none()) file = fspath(path);
    output::Image image;
    {
        output::Snapshot snap = snapshot_of(*sim_);
        py::gil_scoped_release release;
        if (!renderer_ || renderer_->width() != ps.width || renderer_->height() != ps.height) {
            renderer_.reset();
            renderer_ = std::make_unique<preview::Renderer>(ps.width, ps.height);
        }
        image = renderer_->render(snap, ps);
        if (file) output::write_png(*file, image);
    }
    py::array_t<uint8_t> a({image.height, image.width, image.channels});
    std::memcpy(a.mutable_data(), image.pixels.data(), image.pixels.size());
    return std::move(a);
#else
    (void)path;
    (void)width;
    (void)height;
    throw output::OutputError("render_preview: this build has no preview renderer (FOUNTAIN_WITH_PREVIEW=OFF)");
#endif
}

}  // namespace fountain::python
