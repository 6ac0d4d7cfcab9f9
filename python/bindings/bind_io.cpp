/// @file
/// Bindings of cpp/include/uvms/io/: scenario files. The ONE loader (io/scenario_reader.hpp) serves
/// Python and the uvms-rt executable, so the two cannot disagree. Errors arrive as ValueError
/// naming the file, the key path and the value.

#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "bind_util.hpp"
#include "uvms/sim/scenario.hpp"
#ifdef UVMS_HAVE_YAML
#include "uvms/io/scenario.hpp"
#endif

namespace {

/// A file name or source name without NUL bytes: the C++ messages start with it, and Python
/// would cut them at the first NUL (an empty message for "\0...").
const std::string& checked_name(const std::string& s, const char* what) {
  if (s.find('\0') != std::string::npos)
    throw std::invalid_argument(std::string(what) + ": must not contain a NUL byte (got " +
                                std::to_string(s.size()) + " bytes)");
  return s;
}

}  // namespace

namespace uvms::bind {
/// A file-system path argument, as open() takes one: str, bytes or os.PathLike (os.fspath), as
/// bytes of the file-system encoding. Not std::filesystem::path: pybind11's caster refuses a
/// NUL byte as an "incompatible argument" (TypeError), checked_name names it (ValueError).
struct FsPath {
  std::string bytes;
};
}  // namespace uvms::bind

namespace pybind11::detail {
template <>
struct type_caster<uvms::bind::FsPath> {
  PYBIND11_TYPE_CASTER(uvms::bind::FsPath, const_name("os.PathLike | str | bytes"));

  bool load(handle src, bool /*convert*/) {
    auto fs = reinterpret_steal<object>(PyOS_FSPath(src.ptr()));  // str or bytes
    if (!fs) {
      PyErr_Clear();
      return false;
    }
    if (PyUnicode_Check(fs.ptr()))
      fs = reinterpret_steal<object>(PyUnicode_EncodeFSDefault(fs.ptr()));
    char* data = nullptr;
    Py_ssize_t size = 0;
    if (!fs || PyBytes_AsStringAndSize(fs.ptr(), &data, &size) != 0) {
      PyErr_Clear();
      return false;
    }
    value.bytes.assign(data, static_cast<std::size_t>(size));
    return true;
  }
};
}  // namespace pybind11::detail

void bind_io(py::module_& m) {
  using namespace uvms;
#ifdef UVMS_HAVE_YAML
  m.attr("HAVE_YAML") = true;
  m.def(
      "load_scenario_file",
      [](const bind::FsPath& path) { return load_scenario_file(checked_name(path.bytes, "path")); },
      py::arg("path"),
      "Load a YAML scenario file (its base: files merged in) as a Scenario; ValueError naming "
      "file, key path and value on a bad one.");
  m.def(
      "load_scenario",
      [](const bind::FsPath& path) { return load_scenario_file(checked_name(path.bytes, "path")); },
      py::arg("path"), "The Scenario of a YAML scenario file (as load_scenario_file).");
  m.def(
      "load_scenario_string",
      [](const std::string& text, const std::string& source) {
        return load_scenario_string(text, checked_name(source, "source"));
      },
      py::arg("text"), py::arg("source") = "<string>",
      "Parse a scenario from YAML text; `source` names it in error messages (and a base: is "
      "resolved relative to its directory).");
  m.def(
      "scenario_to_yaml",
      [](const Scenario& sc, const std::optional<std::string>& name,
         const std::optional<std::string>& mode, const std::optional<Scenario>& base,
         const std::string& base_path) {
        Scenario s = sc;
        if (name) s.name = *name;
        if (mode) s.mode = *mode;
        if (base) return scenario_to_yaml(s, *base, base_path);
        return scenario_to_yaml(s);
      },
      py::arg("cs"), py::arg("name") = py::none(), py::arg("mode") = py::none(), py::kw_only(),
      py::arg("base") = py::none(), py::arg("base_path") = "",
      "The scenario as commented YAML text (name, mode: None keeps the scenario's own); loading "
      "it gives back cs exactly. With base (the Scenario of the file base_path): only the keys "
      "that differ, after `base: base_path`.");
  m.def(
      "dump_scenario",
      [](const Scenario& sc, const bind::FsPath& path, const std::optional<std::string>& name,
         const std::optional<std::string>& mode) {
        Scenario s = sc;
        if (name) s.name = *name;
        if (mode) s.mode = *mode;
        dump_scenario_file(s, checked_name(path.bytes, "path"));
      },
      py::arg("cs"), py::arg("path"), py::arg("name") = py::none(), py::arg("mode") = py::none(),
      "Write a Scenario as a YAML scenario file (exact round trip).");
  m.def("same_case_study", &same_scenario, py::arg("a"), py::arg("b"),
        "Exact equality of two scenarios (every number compared with ==; name and mode, labels, "
        "not compared).");
#else
  m.attr("HAVE_YAML") = false;
  auto missing = [](const py::args&, const py::kwargs&) {
    throw std::runtime_error("uvms was built without yaml-cpp: scenario files are unavailable");
  };
  for (const char* name : {"load_scenario_file", "load_scenario", "load_scenario_string",
                           "scenario_to_yaml", "dump_scenario", "same_case_study"})
    m.def(name, missing);
#endif
}
