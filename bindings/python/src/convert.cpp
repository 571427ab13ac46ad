#include "convert.hpp"

#include <stdexcept>

namespace fountain::python {

namespace {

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

}  // namespace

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

std::string type_name(py::handle h) { return py::str(py::type::handle_of(h).attr("__name__")).cast<std::string>(); }

std::string fspath(py::handle p) { return py::module_::import("os").attr("fspath")(p).cast<std::string>(); }

}  // namespace fountain::python
