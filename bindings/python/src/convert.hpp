// Conversions between the engine's values and Python's: JSON to Python
// objects, channel scalar types to numpy dtypes, paths, the ledger.
#pragma once

#include "sim/simulation.hpp"

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>

namespace fountain::python {

namespace py = pybind11;

py::object json_to_py(const nlohmann::ordered_json& j);
py::object json_to_py(const nlohmann::json& j);

// The numpy dtype of a channel's scalar type (FTN_F32, ...).
py::dtype dtype_of(uint32_t scalar);
void set_readonly(py::array& a);
// os.fspath(p) as a string.
std::string fspath(py::handle p);
// The name of an object's type ("int", "ndarray"), for error messages.
std::string type_name(py::handle h);


}  // namespace fountain::python
