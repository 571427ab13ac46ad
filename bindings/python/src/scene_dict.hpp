// Python objects (a dict with the YAML's structure) to YAML text, and back
// from a line of that text to the key path it holds (for error messages).
#pragma once

#include <pybind11/pybind11.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace fountain::python {

struct YamlText {
    std::string text;
    // 1-based line -> (1-based column, key path) of the keys and sequence
    // items that start on it, e.g. (4, "modules.film.rate").
    std::map<int, std::vector<std::pair<int, std::string>>> paths;
    // The key path at a location of `text`: the last key or item starting
    // on that line at or before the column; empty if none.
    std::string path_at(int line, int column) const;
};

// Block-style YAML of a mapping. Strings are double-quoted (they stay
// strings), floats are written with repr() (round-trip exact), None is null;
// tuples/lists become sequences, numpy arrays and scalars go through
// tolist()/item(), os.PathLike through os.fspath. TypeError otherwise.
YamlText to_yaml(pybind11::handle scene);

// A single value in YAML flow syntax (for overrides given as a dict).
std::string to_yaml_value(pybind11::handle value);

}  // namespace fountain::python
