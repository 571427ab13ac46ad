// The module-level functions: the log level and the plugins (loading and
// listing module types, as --list-plugins does).
#include "listing.hpp"

#include "convert.hpp"
#include "simulation.hpp"
#include "sim/simulation.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <string>
#include <vector>

namespace fountain::python {

void bind_listing(py::module_& m) {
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
            fountain::Options opt = make_options(paths, py::none(), 0, py::none());
            return json_to_py(fountain::module_types_json(opt));
        },
        py::arg("paths") = py::none(),
        "The module types loaded (built-ins, FOUNTAIN_PLUGIN_PATH, load_plugin(), and `paths`): a list of dicts "
        "with type, id, version, plugin, path, kind, doc, parameters (path, types, default, unit, doc, range), "
        "ports and channels - what `fountain-engine --list-plugins --json` prints.");
}

}  // namespace fountain::python
