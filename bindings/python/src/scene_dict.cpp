#include "scene_dict.hpp"

#include "convert.hpp"

#include <yaml-cpp/yaml.h>

#include "sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace py = pybind11;

namespace fountain::python {

namespace {

// numpy scalars, numpy arrays and PathLike objects as plain Python values.
py::object normalise(py::handle v) {
    if (v.is_none() || py::isinstance<py::bool_>(v) || py::isinstance<py::int_>(v) ||
        py::isinstance<py::float_>(v) || py::isinstance<py::str>(v) || py::isinstance<py::dict>(v) ||
        py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v))
        return py::reinterpret_borrow<py::object>(v);
    if (py::hasattr(v, "tolist") && py::hasattr(v, "dtype")) return v.attr("tolist")();  // numpy array/scalar
    if (py::hasattr(v, "__fspath__")) return py::module_::import("os").attr("fspath")(v);
    if (py::isinstance<py::bytes>(v)) throw py::type_error("scene values must be str, not bytes");
    // Other mappings and sequences (e.g. collections.OrderedDict subclasses are dicts already).
    py::object abc = py::module_::import("collections.abc");
    if (py::isinstance(v, abc.attr("Mapping"))) return py::dict(py::reinterpret_borrow<py::object>(v));
    if (py::isinstance(v, abc.attr("Sequence"))) return py::list(py::reinterpret_borrow<py::object>(v));
    throw py::type_error("a scene value cannot be of type " + type_name(v) +
                         " (use dict, list, str, int, float, bool or None)");
}

std::string float_text(double d) {
    if (std::isnan(d)) return ".nan";
    if (std::isinf(d)) return d > 0 ? ".inf" : "-.inf";
    std::string s = py::repr(py::float_(d)).cast<std::string>();  // shortest round-trip form
    return s;
}

bool is_scalar(py::handle v) { return !py::isinstance<py::dict>(v) && !py::isinstance<py::list>(v) && !py::isinstance<py::tuple>(v); }

void emit_scalar(YAML::Emitter& out, py::handle v) {
    if (v.is_none()) {
        out << YAML::Null;
    } else if (py::isinstance<py::bool_>(v)) {
        out << YAML::TrueFalseBool << YAML::LowerCase << v.cast<bool>();
    } else if (py::isinstance<py::int_>(v)) {
        out << py::str(v).cast<std::string>();
    } else if (py::isinstance<py::float_>(v)) {
        out << float_text(v.cast<double>());
    } else {
        out << YAML::DoubleQuoted << v.cast<std::string>();
    }
}

// A scene dict is measured before it is written: a dict or list that holds
// itself would recurse forever, and sub-objects shared many times multiply
// (ten lists of ten, nested ten deep, are 10^10 values). Linear in the
// number of distinct objects: each one's size is computed once.
constexpr size_t kMaxDictNodes = 1'000'000;
constexpr size_t kMaxDictDepth = 256;

[[noreturn]] void refuse(const std::string& where, const std::string& what) {
    throw fountain::SceneError("<dict>", 0, 0, (where.empty() ? std::string("the scene") : where) + ": " + what);
}

struct Measure {
    std::vector<PyObject*> open;
    std::map<PyObject*, size_t> done;
};

size_t measure(py::handle v, const std::string& where, Measure& m) {
    const bool dict = py::isinstance<py::dict>(v);
    if (!dict && !py::isinstance<py::list>(v) && !py::isinstance<py::tuple>(v)) {
        if (py::hasattr(v, "dtype") && py::hasattr(v, "size")) return 1 + v.attr("size").cast<size_t>();  // numpy
        return 1;
    }
    if (auto it = m.done.find(v.ptr()); it != m.done.end()) return it->second;
    if (std::find(m.open.begin(), m.open.end(), v.ptr()) != m.open.end()) refuse(where, "the dict or list contains itself");
    if (m.open.size() >= kMaxDictDepth) refuse(where, "nested deeper than " + std::to_string(kMaxDictDepth) + " levels");
    m.open.push_back(v.ptr());
    size_t n = 1;
    auto add = [&](size_t k) {
        n += k;
        if (n > kMaxDictNodes)
            refuse(where, "the scene has more than " + std::to_string(kMaxDictNodes) + " values (a list shared many times?)");
    };
    if (dict) {
        for (auto item : v.cast<py::dict>()) {
            std::string key = py::isinstance<py::str>(item.first) ? item.first.cast<std::string>() : std::string("?");
            add(measure(item.second, where.empty() ? key : where + "." + key, m));
        }
    } else {
        size_t i = 0;
        for (auto item : v.cast<py::sequence>()) add(measure(item, where + "[" + std::to_string(i++) + "]", m));
    }
    m.open.pop_back();
    m.done.emplace(v.ptr(), n);
    return n;
}

void emit(YAML::Emitter& out, py::handle value, const std::string& where, bool flow) {
    py::object v = normalise(value);
    if (py::isinstance<py::dict>(v)) {
        py::dict d = v.cast<py::dict>();
        if (flow) out << YAML::Flow;
        out << YAML::BeginMap;
        for (auto item : d) {
            if (!py::isinstance<py::str>(item.first))
                throw py::type_error("scene keys must be strings; " + (where.empty() ? std::string("the top level") : where) +
                                     " has a key of type " + type_name(item.first));
            std::string key = item.first.cast<std::string>();
            out << YAML::Key << key << YAML::Value;
            emit(out, item.second, where.empty() ? key : where + "." + key, flow);
        }
        out << YAML::EndMap;
    } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
        py::sequence s = v.cast<py::sequence>();
        bool all_scalars = true;
        for (auto item : s)
            if (!is_scalar(item) || !is_scalar(normalise(item))) all_scalars = false;
        if (flow || all_scalars) out << YAML::Flow;
        out << YAML::BeginSeq;
        size_t i = 0;
        for (auto item : s) emit(out, item, where + "[" + std::to_string(i++) + "]", flow || all_scalars);
        out << YAML::EndSeq;
    } else {
        emit_scalar(out, v);
    }
}

using Paths = std::map<int, std::vector<std::pair<int, std::string>>>;

void add_path(const YAML::Mark& mark, const std::string& path, Paths& paths) {
    if (mark.line >= 0 && !path.empty()) paths[mark.line + 1].emplace_back(mark.column + 1, path);
}

void record_paths(const YAML::Node& node, const std::string& path, Paths& paths) {
    if (node.IsMap()) {
        for (auto it = node.begin(); it != node.end(); ++it) {
            std::string key = it->first.Scalar();
            std::string p = path.empty() ? key : path + "." + key;
            add_path(it->first.Mark(), p, paths);
            record_paths(it->second, p, paths);
        }
    } else if (node.IsSequence()) {
        size_t i = 0;
        for (auto it = node.begin(); it != node.end(); ++it, ++i) {
            std::string p = path + "[" + std::to_string(i) + "]";
            add_path(it->Mark(), p, paths);
            record_paths(*it, p, paths);
        }
    }
}

}  // namespace

YamlText to_yaml(py::handle scene) {
    py::object v = normalise(scene);
    if (!py::isinstance<py::dict>(v)) throw py::type_error("a scene must be a path or a dict, not " + type_name(scene));
    Measure m;
    measure(v, "", m);
    YAML::Emitter out;
    out.SetIndent(2);
    emit(out, v, "", false);
    if (!out.good()) throw std::runtime_error("cannot write the scene dict as YAML: " + out.GetLastError());
    YamlText y;
    y.text = std::string(out.c_str()) + "\n";
    try {
        record_paths(YAML::Load(y.text), "", y.paths);
    } catch (const YAML::Exception&) {
        // the host reports the problem with its location
    }
    return y;
}

std::string YamlText::path_at(int line, int column) const {
    auto it = paths.find(line);
    if (it == paths.end()) return {};
    const std::string* best = nullptr;
    int best_col = -1;
    for (const auto& [col, p] : it->second)
        if ((col <= column || column <= 0) && col >= best_col) {  // ties: the later, deeper entry
            best_col = col;
            best = &p;
        }
    return best ? *best : std::string();
}

std::string to_yaml_value(py::handle value) {
    Measure m;
    measure(value, "an override", m);
    YAML::Emitter out;
    emit(out, value, "", true);
    if (!out.good()) throw std::runtime_error("cannot write an override as YAML: " + out.GetLastError());
    return out.c_str();
}

}  // namespace fountain::python
