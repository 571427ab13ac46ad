#include "simulation.hpp"

#include "convert.hpp"
#include "module_views.hpp"
#include "scene_dict.hpp"

#include <pybind11/stl.h>

#include <filesystem>

namespace fs = std::filesystem;

namespace fountain::python {

void PySimulation::add_emitter(py::object fn) {
    if (!PyCallable_Check(fn.ptr())) throw py::type_error("add_emitter needs a callable(sim, dt)");
    emitters_.push_back(fn);
    if (emitters_.size() == 1)
        sim_->script_emitters.push_back([this](Simulation&, double dt) {
            py::gil_scoped_acquire gil;
            std::vector<py::object> hooks = emitters_;  // a hook may add hooks
            py::object s = self();
            for (const py::object& h : hooks) call_hook("emitter", h, [&] { h(s, dt); });
        });
}

void PySimulation::add_on_step(py::object fn) {
    if (!PyCallable_Check(fn.ptr())) throw py::type_error("on_step needs a callable(sim)");
    on_step_.push_back(fn);
    if (!sim_->on_step)
        sim_->on_step = [this](Simulation&) {
            py::gil_scoped_acquire gil;
            std::vector<py::object> hooks = on_step_;
            py::object s = self();
            for (const py::object& h : hooks) call_hook("on_step", h, [&] { h(s); });
        };
}

void PySimulation::add_exporter(py::object fn) {
    if (!PyCallable_Check(fn.ptr())) throw py::type_error("add_exporter needs a callable(sim, frame)");
    exporters_.push_back(fn);
}

bool PySimulation::remove_hook(py::handle fn) {
    bool found = false;
    for (auto* list : {&emitters_, &on_step_, &exporters_})
        for (auto it = list->begin(); it != list->end();)
            if (it->is(fn) || it->equal(fn)) {
                it = list->erase(it);
                found = true;
            } else {
                ++it;
            }
    return found;  // the dispatchers stay installed and call nothing
}

py::dict PySimulation::hooks() const {
    py::dict d;
    d["emitter"] = py::cast(emitters_);
    d["on_step"] = py::cast(on_step_);
    d["exporter"] = py::cast(exporters_);
    return d;
}

void PySimulation::step(int n) {
    Busy busy(*this, "step");
    for (int i = 0; i < n; ++i) {
        engine([&] { sim_->step(); });
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
}

void PySimulation::step_frame() {
    Busy busy(*this, "step_frame");
    engine([&] { sim_->step_frame(); });
}

// seed=: the CLI's range, [0, 2^53] (a value outside it would otherwise
// surface as pybind's overload mismatch or cast error).
std::optional<uint64_t> seed_of(py::handle seed) {
    if (seed.is_none()) return std::nullopt;
    PyObject* index = py::isinstance<py::bool_>(seed) ? nullptr : PyNumber_Index(seed.ptr());  // int, numpy ints
    if (!index) {
        PyErr_Clear();
        throw py::type_error("seed must be an int, not " + type_name(seed));
    }
    const py::int_ v = py::reinterpret_steal<py::int_>(index);
    if (v < py::int_(0) || v > py::int_(uint64_t{1} << 53))
        throw py::value_error("seed must be a whole number in [0, 2^53] (got " + py::str(seed).cast<std::string>() + ")");
    return v.cast<uint64_t>();
}

Options make_options(py::object plugins, py::object seed, int threads, py::object overrides) {
    Options opt;
    if (!plugins.is_none()) {
        if (py::isinstance<py::str>(plugins) || py::hasattr(plugins, "__fspath__")) {
            opt.plugin_paths.push_back(fspath(plugins));
        } else {
            for (auto p : plugins) opt.plugin_paths.push_back(fspath(p));
        }
    }
    opt.seed = seed_of(seed);
    if (threads < 0) throw py::value_error("threads must be >= 0");
    opt.threads = threads;
    if (!overrides.is_none()) {
        if (py::isinstance<py::str>(overrides)) {
            opt.overrides.push_back(overrides.cast<std::string>());
        } else if (py::isinstance<py::dict>(overrides)) {
            for (auto item : overrides.cast<py::dict>())
                opt.overrides.push_back(py::str(item.first).cast<std::string>() + "=" + to_yaml_value(item.second));
        } else if (py::isinstance<py::list>(overrides) || py::isinstance<py::tuple>(overrides)) {
            for (auto o : overrides) {
                if (!py::isinstance<py::str>(o))
                    throw py::type_error("overrides: a list's entries are 'path.to.key=value' strings, not " +
                                         type_name(o));
                opt.overrides.push_back(o.cast<std::string>());
            }
        } else {
            throw py::type_error("overrides must be a dict {\"path.to.key\": value}, a list of 'path.to.key=value' "
                                 "strings or one such string, not " +
                                 type_name(overrides));
        }
    }
    return opt;
}

std::unique_ptr<PySimulation> make_simulation(py::object scene, py::object plugins, py::object seed,
                                              int threads, py::object overrides, py::object base_dir) {
    Options opt = make_options(plugins, seed, threads, overrides);
    py::object abc = py::module_::import("collections.abc");
    std::unique_ptr<Simulation> sim;
    if (py::isinstance(scene, abc.attr("Mapping"))) {
        YamlText y = to_yaml(scene);
        std::string dir = base_dir.is_none() ? fs::current_path().string() : fspath(base_dir);
        try {
            py::gil_scoped_release release;
            sim = Simulation::from_yaml(y.text, "<dict>", dir, opt);
        } catch (const fountain::SceneError& e) {
            // The key path of the reported line, where it agrees with the
            // message's own leading path (an override's value has no line of
            // the dict).
            std::string path = e.file == "<dict>" ? y.path_at(e.line, e.column) : std::string();
            if (!path.empty()) {
                std::string prefix = e.message.substr(0, e.message.find(": "));
                auto starts = [](const std::string& a, const std::string& b) {
                    return a.size() >= b.size() && a.compare(0, b.size(), b) == 0 &&
                           (a.size() == b.size() || a[b.size()] == '.' || a[b.size()] == '[');
                };
                if (starts(path, prefix) || starts(prefix, path)) raise_scene_error(e, &path);
            }
            raise_scene_error(e);
        }
    } else if (py::isinstance<py::str>(scene) || py::hasattr(scene, "__fspath__")) {
        if (!base_dir.is_none()) throw py::type_error("base_dir= is for dict scenes (a file's paths resolve against its folder)");
        std::string path = fspath(scene);
        py::gil_scoped_release release;
        sim = Simulation::load(path, opt);
    } else {
        throw py::type_error("Simulation(scene): scene must be a path or a dict, not " +
                             type_name(scene));
    }
    return std::make_unique<PySimulation>(std::move(sim));
}

void bind_simulation(py::module_& m) {
    py::class_<PySimulation>(m, "Simulation", R"doc(
A scene loaded into module instances and stepped at a fixed dt.

Simulation(scene, *, plugins=None, seed=None, threads=0, overrides=None,
           base_dir=None)

scene      a path to a YAML scene, or a dict with the YAML's structure
           (relative paths in a dict resolve against base_dir, default the
           current folder). Same validation and errors either way.
plugins    plugin files or folders to load besides the built-ins
seed       overrides simulation.seed (a whole number in [0, 2^53])
threads    worker threads (0: all cores)
overrides  {"path.to.key": value} or ["path.to.key=value", ...] like the
           CLI's --set

Raises SceneError (with file, line, column) or PluginError.)doc")
        .def(py::init(&make_simulation), py::arg("scene"), py::kw_only(), py::arg("plugins") = py::none(),
             py::arg("seed") = py::none(), py::arg("threads") = 0, py::arg("overrides") = py::none(),
             py::arg("base_dir") = py::none())
        .def_static(
            "from_yaml",
            [](const std::string& text, py::object base_dir, py::object plugins, py::object seed,
               int threads, py::object overrides) {
                fountain::Options opt = make_options(plugins, seed, threads, overrides);
                std::string dir = base_dir.is_none() ? fs::current_path().string() : fspath(base_dir);
                std::unique_ptr<Simulation> sim;
                {
                    py::gil_scoped_release release;
                    sim = Simulation::from_yaml(text, "<yaml>", dir, opt);
                }
                return std::make_unique<PySimulation>(std::move(sim));
            },
            py::arg("text"), py::kw_only(), py::arg("base_dir") = py::none(), py::arg("plugins") = py::none(),
            py::arg("seed") = py::none(), py::arg("threads") = 0, py::arg("overrides") = py::none(),
            "A simulation from YAML text (errors name the file '<yaml>').")
        .def("step", &PySimulation::step, py::arg("n") = 1,
             "Advance n fixed steps of dt (the GIL is released while the engine works; hooks run in between).")
        .def("step_frame", &PySimulation::step_frame, "Advance the steps of one output frame (1 / frame_rate).")
        .def("run", &PySimulation::run, py::arg("frames") = py::none(), py::arg("out") = py::none(), R"doc(
Run `frames` output frames (default: to the scene's duration). With `out`
(a folder, or True for the scene's output.dir), write what the CLI writes there: stats.jsonl (one record per frame, renamed
into place when the run completes) and the outputs the scene's `output`
section asks for (preview frames, particle files, ...). Exporter hooks are
called after each frame with (sim, frame).)doc")
        .def("save_state", [](PySimulation& s, py::object path) {
            s.check_access();
            s.sim().save_state(fspath(path));
        }, py::arg("path"), R"doc(
Save the whole state between steps (time, particles, the modules' own state,
emitters, ledger, transition counts) to a file, for load_state.)doc")
        .def("load_state", [](PySimulation& s, py::object path) {
            s.check_access();
            s.sim().load_state(fspath(path));
        }, py::arg("path"), R"doc(
Continue from a file of save_state, on a simulation just loaded from the
same scene (simulation.duration and output may differ). Stepping on gives
the same bits as never stopping; run() then runs the remaining frames.)doc")
        .def("render_preview", &PySimulation::render_preview, py::arg("path") = py::none(), py::kw_only(),
             py::arg("width") = py::none(), py::arg("height") = py::none(),
             "Render the current state with the scene's preview camera; write a PNG to `path` if given. "
             "Returns the image as an (height, width, channels) uint8 array.")
        .def("add_emitter", [](PySimulation& s, py::object fn) { s.add_emitter(fn); return fn; }, py::arg("fn"),
             "Call fn(sim, dt) at the start of every step (before the scene's emitters); it may call "
             "sim.modules[name].emit(...). Returns fn, so it works as a decorator.")
        .def("on_step", [](PySimulation& s, py::object fn) { s.add_on_step(fn); return fn; }, py::arg("fn"),
             "Call fn(sim) after every step (e.g. to animate a Python emitter's rate). Returns fn.")
        .def("add_exporter", [](PySimulation& s, py::object fn) { s.add_exporter(fn); return fn; }, py::arg("fn"),
             "Call fn(sim, frame) after each frame of run() (after the frame's files are written). Returns fn.")
        .def("remove_hook", &PySimulation::remove_hook, py::arg("fn"), "Remove a hook; True if it was installed.")
        .def_property_readonly("hooks", &PySimulation::hooks)
        .def_property_readonly("run_timings", &PySimulation::run_timings,
                               "Where the last run(out=...) spent its time (dict; None before one): wall seconds per "
                               "module and writer stage, CPU seconds per thread, and the CLI's `time:` lines as "
                               "'summary'.")
        .def_property_readonly("time", [](PySimulation& s) { return s.sim().time(); }, "Simulated time, s.")
        .def_property_readonly("frame", [](PySimulation& s) { return s.sim().frame(); }, "Frames completed.")
        .def_property_readonly("dt", [](PySimulation& s) { return s.sim().dt(); })
        .def_property_readonly("frame_rate", [](PySimulation& s) { return s.sim().frame_rate(); })
        .def_property_readonly("frame_count", [](PySimulation& s) { return s.sim().frame_count(); },
                               "Frames in the scene's duration.")
        .def_property_readonly("steps_per_frame", [](PySimulation& s) { return s.sim().steps_per_frame(); })
        .def_property_readonly("seed", [](PySimulation& s) { return s.sim().seed(); })
        .def_property_readonly("scene_path", [](PySimulation& s) { return s.sim().scene_path(); })
        .def_property_readonly("modules", [](py::object self) {
            PySimulation& s = self.cast<PySimulation&>();
            py::dict d;
            for (fountain::Module* mod : s.sim().modules()) d[py::str(mod->name())] = PyModule{self, &s, mod};
            return d;
        }, "The scene's modules in scene order: a dict name -> Module.")
        .def("module", [](py::object self, const std::string& name) {
            return get_module(self, self.cast<PySimulation&>(), name);
        }, py::arg("name"))
        .def_property_readonly("ledger", [](PySimulation& s) {
            s.check_access();
            return json_to_py(s.sim().ledger_json());  // the ledger's own JSON, as in stats.jsonl
        }, "The mass ledger now, kg: emitted, alive, held, drained, culled, injected (water set from Python: "
           "set_height, writes to particle masses), recirculated (drawn from pools by emitters with a source), "
           "imbalance.")
        .def("stats", [](PySimulation& s) {
            s.check_access();
            return json_to_py(s.sim().stats());
        }, "The record stats.jsonl holds for the current frame (frame, time, modules, transitions, ledger).")
        .def("__repr__", [](PySimulation& s) {
            return "<fountain.Simulation '" + s.sim().scene_path() + "' t=" + std::to_string(s.sim().time()) +
                   " frame " + std::to_string(s.sim().frame()) + ", " + std::to_string(s.sim().modules().size()) +
                   " modules>";
        });
}

}  // namespace fountain::python
