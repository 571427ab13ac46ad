// fountain.Simulation: the engine's Simulation with Python hooks, stepped
// with the GIL released. Its methods are in simulation.cpp (hooks, stepping,
// loading, the bindings) and run.cpp (run() with outputs, render_preview).
#pragma once

#include "convert.hpp"
#include "errors.hpp"
#include "sim/simulation.hpp"

#include <pybind11/pybind11.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace fountain::preview {
class Renderer;
}

namespace fountain::python {

namespace py = pybind11;

class PySimulation {
public:
    // Both in run.cpp, where preview::Renderer is complete.
    explicit PySimulation(std::unique_ptr<Simulation> sim);
    ~PySimulation();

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
            std::string type = type_name(cause);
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

    void add_emitter(py::object fn);
    void add_on_step(py::object fn);
    void add_exporter(py::object fn);
    bool remove_hook(py::handle fn);
    py::dict hooks() const;
    void step(int n);
    void step_frame();
    void run(std::optional<int> frames, py::object out);
    // Where the last run(out=...) spent its time, as a dict (None before
    // one, and after a run without `out` or one that failed).
    py::object run_timings() const { return run_timings_; }
    py::object render_preview(py::object path, std::optional<int> width, std::optional<int> height);

    py::object pending_;

private:
    std::unique_ptr<Simulation> sim_;
    std::vector<py::object> emitters_, on_step_, exporters_;
    std::atomic<bool> busy_{false};
    std::thread::id owner_;
#if defined(FOUNTAIN_PY_HAS_PREVIEW)
    std::unique_ptr<preview::Renderer> renderer_;
    py::object run_timings_ = py::none();
#endif
};

Options make_options(py::object plugins, py::object seed, int threads, py::object overrides);

// Registers fountain.Simulation in `m`.
void bind_simulation(py::module_& m);

}  // namespace fountain::python
