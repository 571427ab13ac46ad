// The Python module `fountain._fountain`: the engine's Simulation with its
// particles as zero-copy numpy views, Python hooks, and Fountain's errors as
// Python exception types. See docs/python.md.
#include "scene_dict.hpp"
#include "sim/simulation.hpp"
#include "snapshot_of.hpp"
#include "stats_file.hpp"

#if defined(FOUNTAIN_WITH_FRAME_WRITER)
#include "frame_writer.hpp"
#endif
#if defined(FOUNTAIN_PY_HAS_PREVIEW)
#include "output/png_io.hpp"
#include "preview/renderer.hpp"
#endif
#include "output/output_error.hpp"

#include <fountain/ext/film.h>

#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace py = pybind11;
namespace fs = std::filesystem;

namespace fountain::python {
namespace {

// Exception types, created from Python source at import (see kErrorsSource).
py::object g_scene_error, g_plugin_error, g_hook_error, g_output_error;

const char* kErrorsSource = R"PY(
class FountainError(RuntimeError):
    """Base class of the errors Fountain raises."""


class SceneError(FountainError):
    """Bad scene input: an unknown key, a wrong type, a missing file ...

    Attributes: ``file`` (the scene file, or ``"<dict>"`` for a dict scene),
    ``line`` and ``column`` (1-based, 0 if unknown), ``message`` (the text
    without the location) and ``path`` (for a dict scene: the key path of
    that line, e.g. ``"modules.film.rate"``; else None).
    """

    def __init__(self, message, file="", line=0, column=0, path=None):
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.path = path
        text = f"{file}:{line}:{column}: error: {message}" if file else message
        if path and not message.startswith(path + ":"):
            text += f" (scene key {path})"
        super().__init__(text)

    def __reduce__(self):
        return (type(self), (self.message, self.file, self.line, self.column, self.path))


class PluginError(FountainError):
    """A plugin that cannot be loaded, or a module that failed while stepping."""


class OutputError(FountainError):
    """An output file that could not be written, or an output this build lacks."""


class HookError(FountainError):
    """A Python hook raised. ``hook`` names its kind ("emitter", "on_step",
    "exporter"), ``callable`` is the function, and ``__cause__`` is the
    original exception (shown in the traceback)."""

    def __init__(self, hook, func, message):
        self.hook = hook
        self.callable = func
        super().__init__(message)
)PY";

// The C++ host's SceneError as fountain.SceneError (path: the dict key path).
[[noreturn]] void raise_scene_error(const fountain::SceneError& e, const std::string* path = nullptr) {
    py::object exc = g_scene_error(e.message, e.file, e.line, e.column, path ? py::object(py::str(*path)) : py::none());
    PyErr_SetObject(g_scene_error.ptr(), exc.ptr());
    throw py::error_already_set();
}

// Thrown through the engine when a Python hook raised; the Python error is
// kept in PySimulation::pending_ and raised once the GIL is back.
struct HookFailed : std::exception {
    const char* what() const noexcept override { return "a Python hook raised"; }
};

py::object json_to_py(const nlohmann::ordered_json& j);
py::object json_to_py(const nlohmann::json& j);

template <class J>
py::object json_to_py_impl(const J& j) {
    switch (j.type()) {
        case nlohmann::json::value_t::object: {
            py::dict d;
            for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = json_to_py_impl(it.value());
            return std::move(d);
        }
        case nlohmann::json::value_t::array: {
            py::list l;
            for (const auto& v : j) l.append(json_to_py_impl(v));
            return std::move(l);
        }
        case nlohmann::json::value_t::string: return py::str(j.template get<std::string>());
        case nlohmann::json::value_t::boolean: return py::bool_(j.template get<bool>());
        case nlohmann::json::value_t::number_integer: return py::int_(j.template get<int64_t>());
        case nlohmann::json::value_t::number_unsigned: return py::int_(j.template get<uint64_t>());
        case nlohmann::json::value_t::number_float: return py::float_(j.template get<double>());
        default: return py::none();
    }
}
py::object json_to_py(const nlohmann::ordered_json& j) { return json_to_py_impl(j); }
py::object json_to_py(const nlohmann::json& j) { return json_to_py_impl(j); }

py::dtype dtype_of(uint32_t scalar) {
    switch (scalar) {
        case FTN_F32: return py::dtype::of<float>();
        case FTN_F64: return py::dtype::of<double>();
        case FTN_U32: return py::dtype::of<uint32_t>();
        case FTN_I32: return py::dtype::of<int32_t>();
        case FTN_U64: return py::dtype::of<uint64_t>();
        default: throw std::runtime_error("unknown channel scalar type " + std::to_string(scalar));
    }
}

void set_readonly(py::array& a) { py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_; }

std::string fspath(py::handle p) { return py::module_::import("os").attr("fspath")(p).cast<std::string>(); }

class PySimulation;

// sim.modules[name]: keeps its Simulation alive.
struct PyModule {
    py::object owner;  // the Python Simulation
    PySimulation* sim = nullptr;
    Module* module = nullptr;
};

class PySimulation {
public:
    explicit PySimulation(std::unique_ptr<Simulation> sim) : sim_(std::move(sim)) {}

    Simulation& sim() { return *sim_; }

    // Access from a thread other than the one stepping is refused (the GIL
    // is released while stepping); hooks run on the stepping thread.
    void check_access() const {
        if (busy_.load() && std::this_thread::get_id() != owner_)
            throw std::runtime_error("the simulation is stepping in another thread");
    }

    struct Busy {
        PySimulation& s;
        explicit Busy(PySimulation& sim, const char* what) : s(sim) {
            if (s.busy_.load()) {
                if (std::this_thread::get_id() == s.owner_)
                    throw std::runtime_error(std::string(what) + "() cannot be called from a hook while the simulation steps");
                throw std::runtime_error("the simulation is stepping in another thread");
            }
            s.owner_ = std::this_thread::get_id();
            s.busy_.store(true);
        }
        ~Busy() { s.busy_.store(false); }
    };

    // Runs `f` with the GIL released; a hook's Python error comes back raised.
    template <class F>
    void engine(F&& f) {
        try {
            py::gil_scoped_release release;
            f();
        } catch (const HookFailed&) {
            raise_pending();
        }
    }

    [[noreturn]] void raise_pending() {
        py::object err = std::move(pending_);
        pending_ = py::object();
        if (!err) throw std::runtime_error("a Python hook failed");
        PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(err.ptr())), err.ptr());
        throw py::error_already_set();
    }

    // Calls one hook with the GIL held; a Python error becomes a HookError
    // naming the hook, kept for raise_pending().
    template <class F>
    void call_hook(const char* kind, const py::object& fn, F&& call) {
        try {
            call();
        } catch (py::error_already_set& e) {
            py::object cause = e.value();
            std::string type = py::str(py::type::handle_of(cause).attr("__name__")).cast<std::string>();
            std::string text = py::str(cause).cast<std::string>();
            std::string name = py::hasattr(fn, "__qualname__") ? py::str(fn.attr("__qualname__")).cast<std::string>()
                                                                : py::repr(fn).cast<std::string>();
            char when[64];
            std::snprintf(when, sizeof when, "%.6g", sim_->time());
            py::object err = g_hook_error(kind, fn,
                                          std::string(kind) + " hook " + name + " raised " + type +
                                              (text.empty() ? "" : ": " + text) + " (at t=" + when + " s, frame " +
                                              std::to_string(sim_->frame()) + ")");
            PyException_SetCause(err.ptr(), cause.release().ptr());  // steals the reference
            pending_ = err;
            throw HookFailed();
        }
    }

    py::object self() { return py::cast(this, py::return_value_policy::reference); }

    void add_emitter(py::object fn) {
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

    void add_on_step(py::object fn) {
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

    void add_exporter(py::object fn) {
        if (!PyCallable_Check(fn.ptr())) throw py::type_error("add_exporter needs a callable(sim, frame)");
        exporters_.push_back(fn);
    }

    bool remove_hook(py::handle fn) {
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

    py::dict hooks() const {
        py::dict d;
        d["emitter"] = py::cast(emitters_);
        d["on_step"] = py::cast(on_step_);
        d["exporter"] = py::cast(exporters_);
        return d;
    }

    void step(int n) {
        Busy busy(*this, "step");
        for (int i = 0; i < n; ++i) {
            engine([&] { sim_->step(); });
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        }
    }

    void step_frame() {
        Busy busy(*this, "step_frame");
        engine([&] { sim_->step_frame(); });
    }

    void run(std::optional<int> frames, py::object out) {
        Busy busy(*this, "run");
        int total = frames ? *frames : std::max(0, sim_->frame_count() - sim_->frame());
        if (total < 0) throw py::value_error("frames must be >= 0");
        std::unique_ptr<fountain::StatsFile> stats;
#if defined(FOUNTAIN_WITH_FRAME_WRITER)
        std::unique_ptr<output::FrameWriter> writer;
#endif
        if (py::isinstance<py::bool_>(out)) out = out.cast<bool>() ? py::object(py::str(sim_->output().dir)) : py::none();
        if (!out.is_none()) {
            fountain::check_output_support(*sim_);  // before the folder or any file is made
            fs::path dir = fspath(out);
            std::error_code ec;
            fs::create_directories(dir, ec);
            if (ec || !fs::is_directory(dir))
                throw output::OutputError("cannot create the output folder " + dir.string() + ": " + ec.message());
#if defined(FOUNTAIN_WITH_FRAME_WRITER)
            writer = std::make_unique<output::FrameWriter>(fountain::effective_output(*sim_), dir,
                                                           run_info_of(*sim_, sim_->frame() + total), snapshot_of(*sim_));
#endif
            // Continuing (after load_state, or a second run()): keep the
            // folder's records of the frames before this one, as the CLI does.
            std::vector<std::string> earlier;
            if (sim_->frame() > 0) earlier = fountain::stats_before(dir, sim_->frame());
            stats = std::make_unique<fountain::StatsFile>(dir);  // after the writer: a refused setting leaves no file
            for (const std::string& line : earlier) stats->write(line);
        }
        for (int f = 0; f < total; ++f) {
            engine([&] {
                sim_->step_frame();
                if (stats) {
                    stats->write(sim_->stats());
#if defined(FOUNTAIN_WITH_FRAME_WRITER)
                    writer->write(snapshot_of(*sim_));
#endif
                }
            });
            if (!exporters_.empty()) {
                std::vector<py::object> hooks = exporters_;
                py::object s = self();
                int frame = sim_->frame();
                try {
                    for (const py::object& h : hooks) call_hook("exporter", h, [&] { h(s, frame); });
                } catch (const HookFailed&) {
                    raise_pending();
                }
            }
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        }
        if (stats) {
            engine([&] {
#if defined(FOUNTAIN_WITH_FRAME_WRITER)
                writer->finish();
#endif
                stats->commit();
            });
        }
    }

    py::object render_preview(py::object path, std::optional<int> width, std::optional<int> height) {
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

    py::object pending_;

private:
    std::unique_ptr<Simulation> sim_;
    std::vector<py::object> emitters_, on_step_, exporters_;
    std::atomic<bool> busy_{false};
    std::thread::id owner_;
#if defined(FOUNTAIN_PY_HAS_PREVIEW)
    std::unique_ptr<preview::Renderer> renderer_;
#endif
};

Options make_options(py::object plugins, std::optional<uint64_t> seed, int threads, py::object overrides) {
    Options opt;
    if (!plugins.is_none()) {
        if (py::isinstance<py::str>(plugins) || py::hasattr(plugins, "__fspath__")) {
            opt.plugin_paths.push_back(fspath(plugins));
        } else {
            for (auto p : plugins) opt.plugin_paths.push_back(fspath(p));
        }
    }
    opt.seed = seed;
    if (threads < 0) throw py::value_error("threads must be >= 0");
    opt.threads = threads;
    if (!overrides.is_none()) {
        if (py::isinstance<py::str>(overrides)) {
            opt.overrides.push_back(overrides.cast<std::string>());
        } else if (py::isinstance<py::dict>(overrides)) {
            for (auto item : overrides.cast<py::dict>())
                opt.overrides.push_back(py::str(item.first).cast<std::string>() + "=" + to_yaml_value(item.second));
        } else {
            for (auto o : overrides) opt.overrides.push_back(o.cast<std::string>());
        }
    }
    return opt;
}

std::unique_ptr<PySimulation> make_simulation(py::object scene, py::object plugins, std::optional<uint64_t> seed,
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
                             py::str(py::type::handle_of(scene).attr("__name__")).cast<std::string>());
    }
    return std::make_unique<PySimulation>(std::move(sim));
}

// --- module views --------------------------------------------------------

py::dict particle_views(PyModule& pm) {
    pm.sim->check_access();
    py::dict d;
    ParticleStore* s = pm.module->particles();
    if (!s) return d;
    const py::ssize_t n = static_cast<py::ssize_t>(s->size());
    for (size_t c = 0; c < s->channel_count(); ++c) {
        const ChannelBuffer& ch = s->channel(c);
        auto* holder = new std::shared_ptr<std::byte[]>(ch.data);
        py::capsule base(holder, [](void* p) { delete static_cast<std::shared_ptr<std::byte[]>*>(p); });
        const py::ssize_t item = static_cast<py::ssize_t>(scalar_size(ch.scalar));
        const py::ssize_t stride = static_cast<py::ssize_t>(ch.stride());
        std::vector<py::ssize_t> shape{n}, strides{stride};
        if (ch.components > 1) {
            shape.push_back(ch.components);
            strides.push_back(item);
        }
        // A store that never held a particle has no buffer yet: an empty array
        // still needs a non-null pointer so numpy does not allocate.
        static double empty_storage[4];
        void* ptr = ch.data ? static_cast<void*>(ch.data.get()) : static_cast<void*>(empty_storage);
        py::array a(dtype_of(ch.scalar), shape, strides, ptr, base);
        if (ch.name == "id" || !ch.data) set_readonly(a);
        d[py::str(ch.name)] = a;
    }
    return d;
}

const ftn_heightfield_api* heightfield_api(const PyModule& pm) {
    auto* api = static_cast<const ftn_heightfield_api*>(pm.module->capability(FTN_CAP_HEIGHTFIELD));
    if (!api || !api->get)
        throw py::attribute_error("module '" + pm.module->name() + "' (" + pm.module->type() + ") has no heightfield");
    return api;
}

ftn_heightfield heightfield(const PyModule& pm) {
    const ftn_heightfield_api* api = heightfield_api(pm);
    ftn_heightfield hf{};
    hf.struct_size = sizeof hf;
    if (api->get(pm.module->instance(), &hf) != FTN_OK)
        throw fountain::PluginError("module '" + pm.module->name() + "': heightfield get failed");
    return hf;
}

template <class T>
py::object grid_view(PyModule& pm, const T* data, const ftn_heightfield& hf) {
    if (!data) return py::none();
    py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(hf.ny), static_cast<py::ssize_t>(hf.nx)},
                {static_cast<py::ssize_t>(hf.nx * sizeof(T)), static_cast<py::ssize_t>(sizeof(T))}, data, pm.owner);
    set_readonly(a);
    return std::move(a);
}

// A film module's thickness field (capability fountain.film/1): a
// read-only (triangles, res, res) view in m, valid until the next step.
py::object film_thickness(PyModule& pm) {
    pm.sim->check_access();
    auto* api = static_cast<const ftn_film_api*>(pm.module->capability(FTN_CAP_FILM));
    if (!api || !api->get)
        throw py::attribute_error("module '" + pm.module->name() + "' (" + pm.module->type() + ") has no film thickness");
    ftn_film_field f{};
    f.struct_size = sizeof f;
    if (api->get(pm.module->instance(), &f) != FTN_OK || !f.thickness)
        throw fountain::PluginError("module '" + pm.module->name() + "': film get failed");
    const auto res = static_cast<py::ssize_t>(f.resolution), d = static_cast<py::ssize_t>(sizeof(double));
    py::array a(py::dtype::of<double>(), {static_cast<py::ssize_t>(f.triangle_count), res, res}, {res * res * d, res * d, d},
                f.thickness, pm.owner);
    set_readonly(a);
    return std::move(a);
}

void set_height(PyModule& pm, py::array_t<double, py::array::c_style | py::array::forcecast> h) {
    pm.sim->check_access();
    const ftn_heightfield_api* api = heightfield_api(pm);
    ftn_heightfield hf = heightfield(pm);
    size_t n = static_cast<size_t>(hf.nx) * hf.ny;
    bool shape_ok = (h.ndim() == 2 && size_t(h.shape(0)) == hf.ny && size_t(h.shape(1)) == hf.nx) || (h.ndim() == 1 && size_t(h.size()) == n);
    if (!shape_ok)
        throw py::value_error("set_height: expected an array of shape (ny, nx) = (" + std::to_string(hf.ny) + ", " +
                              std::to_string(hf.nx) + ")");
    if (!api->set_height) throw py::attribute_error("module '" + pm.module->name() + "' cannot set its height");
    for (size_t i = 0; i < n; ++i)
        if (!std::isfinite(h.data()[i]))
            throw py::value_error("set_height: height[" + std::to_string(i) + "] is not finite");
    // The water this adds or removes is booked as the ledger's `injected` line.
    const double before = pm.module->mass();
    char err[1024] = {0};
    if (api->set_height(pm.module->instance(), h.data(), n, err, sizeof err) != FTN_OK)
        throw py::value_error(std::string("set_height: ") + (*err ? err : "failed"));
    pm.sim->sim().add_injected(pm.module->mass() - before);
}

using EmitArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// ensure() clears the Python error when a value is no array of numbers (a
// string, or one too large to convert): say which argument it was.
EmitArray emit_array(py::handle v, const char* name) {
    EmitArray a = EmitArray::ensure(v);
    if (!a)
        throw py::type_error(std::string("emit: ") + name + " cannot be read as an array of numbers (got " +
                             py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>() + ")");
    return a;
}

void emit(PyModule& pm, py::object position, py::object velocity, py::object mass) {
    pm.sim->check_access();
    using Arr = EmitArray;
    if (position.is_none()) throw py::value_error("emit: position= is required");
    if (mass.is_none()) throw py::value_error("emit: mass= is required (kg per particle; a scalar or one per particle)");
    Arr pos = emit_array(position, "position");
    size_t n;
    if (pos.ndim() == 1 && pos.shape(0) == 3) n = 1;
    else if (pos.ndim() == 2 && pos.shape(1) == 3) n = static_cast<size_t>(pos.shape(0));
    else throw py::value_error("emit: position must have shape (N, 3) or (3,)");
    std::vector<double> zeros;
    const double* vel = nullptr;
    Arr va;
    if (velocity.is_none()) {
        zeros.assign(3 * n, 0.0);
        vel = zeros.data();
    } else {
        va = emit_array(velocity, "velocity");
        if (va.ndim() == 1 && va.shape(0) == 3 && n >= 1) {  // one velocity for all
            zeros.resize(3 * n);
            for (size_t i = 0; i < n; ++i) std::memcpy(&zeros[3 * i], va.data(), 3 * sizeof(double));
            vel = zeros.data();
        } else if (va.ndim() == 2 && va.shape(1) == 3 && size_t(va.shape(0)) == n) {
            vel = va.data();
        } else {
            throw py::value_error("emit: velocity must have shape (N, 3) like position, or (3,)");
        }
    }
    Arr ma = emit_array(mass, "mass");
    std::vector<double> masses;
    const double* m = nullptr;
    if (ma.ndim() == 0 || (ma.ndim() == 1 && ma.shape(0) == 1 && n != 1)) {
        masses.assign(n, *ma.data());
        m = masses.data();
    } else if (ma.ndim() == 1 && size_t(ma.shape(0)) == n) {
        m = ma.data();
    } else {
        throw py::value_error("emit: mass must be a scalar or have shape (N,)");
    }
    if (n == 0) return;
    pm.sim->sim().emit(pm.module->name(), n, pos.data(), vel, m);
}

PyModule get_module(py::object owner, PySimulation& s, const std::string& name) {
    Module* m = s.sim().module(name);
    if (!m) throw py::key_error("no module '" + name + "'");
    return PyModule{owner, &s, m};
}

}  // namespace
}  // namespace fountain::python

using namespace fountain::python;
using fountain::Simulation;

PYBIND11_MODULE(_fountain, m) {
    m.doc() = "Fountain: fountain water from composed fluid modules (the engine's Python bindings)";

    // Log to stderr like the CLI does.
    if (!spdlog::get("fountain")) {
        auto logger = spdlog::stderr_color_mt("fountain");
        spdlog::set_default_logger(logger);
        spdlog::set_pattern("fountain %^%l%$: %v");
        spdlog::set_level(spdlog::level::warn);
    }

    py::dict ns = m.attr("__dict__");
    ns["__builtins__"] = py::module_::import("builtins");
    py::exec(kErrorsSource, ns);
    for (const char* n : {"FountainError", "SceneError", "PluginError", "OutputError", "HookError"})
        m.attr(n).attr("__module__") = "fountain";
    g_scene_error = m.attr("SceneError");
    g_plugin_error = m.attr("PluginError");
    g_hook_error = m.attr("HookError");
    g_output_error = m.attr("OutputError");

    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const fountain::SceneError& e) {
            try {
                raise_scene_error(e);
            } catch (py::error_already_set& err) {
                err.restore();
            }
        } catch (const fountain::PluginError& e) {
            PyErr_SetString(g_plugin_error.ptr(), e.what());
        } catch (const fountain::output::OutputError& e) {
            PyErr_SetString(g_output_error.ptr(), e.what());
        }
    });

    m.attr("__version__") = FOUNTAIN_VERSION;
    m.attr("abi_version") = py::make_tuple(FTN_ABI_MAJOR, FTN_ABI_MINOR, FTN_ABI_PATCH);

    m.def(
        "set_log_level",
        [](const std::string& level) {
            auto l = spdlog::level::from_str(level);
            if (l == spdlog::level::off && level != "off")
                throw py::value_error("log level must be trace, debug, info, warning, error, critical or off");
            spdlog::set_level(l);
        },
        py::arg("level"), "Engine log level on stderr: 'trace', 'debug', 'info', 'warning' (default), 'error', 'off'.");

    m.def(
        "load_plugin",
        [](py::object path) {
            std::string p = fspath(path);
            std::vector<std::string> before;
            for (const auto& t : fountain::list_module_types()) before.push_back(t.type);
            {
                py::gil_scoped_release release;
                fountain::load_plugin_globally(p);
            }
            py::list added;
            for (const auto& t : fountain::list_module_types())
                if (std::find(before.begin(), before.end(), t.type) == before.end()) added.append(t.type);
            return added;
        },
        py::arg("path"),
        "Load a plugin file (or every plugin in a folder) into the process; returns the module types it added. "
        "PluginError if it cannot be loaded.");

    m.def(
        "plugins",
        [](py::object paths) {
            fountain::Options opt = make_options(paths, std::nullopt, 0, py::none());
            return json_to_py(fountain::module_types_json(opt));
        },
        py::arg("paths") = py::none(),
        "The module types loaded (built-ins, FOUNTAIN_PLUGIN_PATH, load_plugin(), and `paths`): a list of dicts "
        "with type, id, version, plugin, path, kind, doc, parameters (path, types, default, unit, doc, range), "
        "ports and channels - what `fountain-engine --list-plugins --json` prints.");

    py::class_<PyModule>(m, "Module", "One module instance of a scene (sim.modules[name]).")
        .def_property_readonly("name", [](const PyModule& pm) { return pm.module->name(); })
        .def_property_readonly("type", [](const PyModule& pm) { return pm.module->type(); })
        .def_property_readonly("id", [](const PyModule& pm) { return std::string(pm.module->desc().id ? pm.module->desc().id : ""); })
        .def_property_readonly("kind", [](const PyModule& pm) { return pm.module->has_particles() ? "particles" : "field"; })
        .def_property_readonly("count", [](const PyModule& pm) {
            return pm.module->particles() ? pm.module->particles()->size() : size_t(0);
        }, "Number of particles now (0 for a field module).")
        .def_property_readonly("mass", [](const PyModule& pm) { pm.sim->check_access(); return pm.module->mass(); },
                               "Mass held now, kg (particles: the sum of their masses; a field: what it holds).")
        .def_property_readonly("particles", &particle_views, R"doc(
The particles now, as a dict of zero-copy numpy views into the engine's
storage: position (N, 3), velocity (N, 3), mass (N,), id (N,) (read-only),
position_prev (N, 3), and the module's own channels by name ((N,) or (N, c),
e.g. a surface module's triangle (N,) uint32 and uv (N, 2)). Empty for a
field module.

View lifetime: each array keeps the storage it points at alive, so it is
always safe to read. It shows the particles as they were when you asked,
and writes through it change the next step - until the particle count
changes (emission, hand-over, removal). After that, an old view still reads
valid memory but may no longer be the engine's storage (writes may be lost)
and its rows may no longer match particles. Take sim.modules[name].particles
again after every step; never keep a view across steps.)doc")
        .def("emit", &emit, py::arg("position"), py::arg("velocity") = py::none(), py::arg("mass") = py::none(),
             R"doc(
Add particles (counted as emitted in the ledger): position (N, 3) or (3,),
velocity (N, 3) or (3,) (default zero), mass a scalar or (N,) in kg. On a
surface module they snap to the nearest point of its mesh. ValueError for
bad shapes, a non-positive mass or non-finite values.)doc")
        .def_property_readonly("thickness", &film_thickness,
                               "Film thickness h (m) of a film module, a read-only (triangles, res, res) view: "
                               "[t, b, a] is the wet-map texel (a, b) of triangle t (fountain.film/1).")
        .def_property_readonly("height", [](PyModule& pm) {
            pm.sim->check_access();
            ftn_heightfield hf = heightfield(pm);
            return grid_view(pm, hf.height, hf);
        }, "Water surface z of a heightfield module, a read-only (ny, nx) view (row j at y = origin[1] + j*dy). "
           "Valid until the next step: read it again after stepping. Change it with set_height().")
        .def_property_readonly("ground", [](PyModule& pm) {
            ftn_heightfield hf = heightfield(pm);
            return grid_view(pm, hf.ground, hf);
        }, "Ground z of a heightfield module, (ny, nx), read-only.")
        .def_property_readonly("mask", [](PyModule& pm) {
            ftn_heightfield hf = heightfield(pm);
            return grid_view(pm, hf.mask, hf);
        }, "1 where water may be, (ny, nx) uint8, read-only.")
        .def_property_readonly("grid", [](PyModule& pm) {
            ftn_heightfield hf = heightfield(pm);
            py::dict d;
            d["nx"] = hf.nx;
            d["ny"] = hf.ny;
            d["origin"] = py::make_tuple(hf.origin[0], hf.origin[1]);
            d["dx"] = hf.dx;
            d["dy"] = hf.dy;
            d["level"] = hf.level;
            return d;
        }, "A heightfield's grid: nx, ny, origin (x, y), dx, dy (m), level (still-water z).")
        .def("set_height", &set_height, py::arg("height"),
             "Set a heightfield's water surface at rest (both time levels) from an (ny, nx) array.")
        .def("__repr__", [](const PyModule& pm) {
            std::string r = "<fountain.Module '" + pm.module->name() + "' (" + pm.module->type() + ")";
            if (pm.module->particles()) r += " " + std::to_string(pm.module->particles()->size()) + " particles";
            return r + ">";
        });

    py::class_<PySimulation>(m, "Simulation", R"doc(
A scene loaded into module instances and stepped at a fixed dt.

Simulation(scene, *, plugins=None, seed=None, threads=0, overrides=None,
           base_dir=None)

scene      a path to a YAML scene, or a dict with the YAML's structure
           (relative paths in a dict resolve against base_dir, default the
           current folder). Same validation and errors either way.
plugins    plugin files or folders to load besides the built-ins
seed       overrides simulation.seed
threads    worker threads (0: all cores)
overrides  {"path.to.key": value} or ["path.to.key=value", ...] like the
           CLI's --set

Raises SceneError (with file, line, column) or PluginError.)doc")
        .def(py::init(&make_simulation), py::arg("scene"), py::kw_only(), py::arg("plugins") = py::none(),
             py::arg("seed") = py::none(), py::arg("threads") = 0, py::arg("overrides") = py::none(),
             py::arg("base_dir") = py::none())
        .def_static(
            "from_yaml",
            [](const std::string& text, py::object base_dir, py::object plugins, std::optional<uint64_t> seed,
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
            fountain::Ledger l = s.sim().ledger();
            py::dict d;
            d["emitted"] = l.emitted;
            d["alive"] = l.alive;
            d["held"] = l.held;
            d["drained"] = l.drained;
            d["culled"] = l.culled;
            d["injected"] = l.injected;
            d["recirculated"] = l.recirculated;
            d["imbalance"] = l.imbalance();
            return d;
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
