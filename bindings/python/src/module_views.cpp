#include "module_views.hpp"

#include "convert.hpp"
#include "simulation.hpp"

#include <fountain/ext/film.h>

#include <pybind11/numpy.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

namespace fountain::python {

namespace {

py::dict particle_views(PyModule& pm) {
    pm.sim->check_access();
    py::dict d;
    ParticleStore* s = pm.module->particles();
    if (!s) return d;
    pm.module->mark_edited();  // the views are writable: the next step must not trust what they may change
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
                             type_name(v) + ")");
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

}  // namespace

PyModule get_module(py::object owner, PySimulation& s, const std::string& name) {
    Module* m = s.sim().module(name);
    if (!m) throw py::key_error("no module '" + name + "'");
    return PyModule{owner, &s, m};
}

void bind_module(py::module_& m) {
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
}

}  // namespace fountain::python
