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
#ifdef UVMS_HAVE_URDF
#include "uvms/io/urdf.hpp"
#include "uvms/io/urdf_scenario.hpp"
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

/// A pose argument: finite, and R a rotation matrix (as ChainModel checks its mount).
const uvms::Transform& checked_pose(const uvms::Transform& X, const std::string& name) {
  uvms::detail::require_finite(name + ".R", X.R);
  uvms::detail::require_finite(name + ".r", X.r);
  const double orth = (X.R.transpose() * X.R - uvms::Matrix3::Identity()).cwiseAbs().maxCoeff();
  if (orth > 1e-9 || X.R.determinant() < 0.0)
    uvms::detail::fail(name + ".R", "must be a rotation matrix", uvms::detail::format_value(X.R));
  return X;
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

namespace {

/// The URDF importer (io/urdf.hpp): import_urdf and its result UrdfArm.
void bind_urdf(py::module_& m) {
  using namespace uvms;
#ifdef UVMS_HAVE_URDF
  m.attr("HAVE_URDF") = true;
  py::class_<UrdfArm>(m, "UrdfArm",
                      "An arm imported from a URDF file (import_urdf): the ChainParameters pieces "
                      "in standard DH and what the import found. Read-only; attributes are copies.")
      .def_property_readonly(
          "source", [](const UrdfArm& a) { return a.source; }, "The URDF file.")
      .def_property_readonly(
          "joint_names", [](const UrdfArm& a) { return a.joint_names; },
          "URDF names of joints 1..n.")
      .def_property_readonly(
          "joints", [](const UrdfArm& a) { return a.joints; },
          "Standard-DH joints 1..n (friction from <dynamics damping>).")
      .def_property_readonly(
          "links", [](const UrdfArm& a) { return a.links; },
          "Bodies 1..n, each in its DH frame (fixed joints folded, hydrodynamics attached).")
      .def_property_readonly(
          "base_dh0", [](const UrdfArm& a) { return a.base_dh0; },
          "DH frame 0 in base_link's frame (FLU).")
      .def_property_readonly(
          "tool", [](const UrdfArm& a) { return a.tool; }, "tip_link's frame in DH frame n.")
      .def_property_readonly(
          "base_load", [](const UrdfArm& a) { return a.base_load; },
          "The links rigid with base_link as one body in base_link's frame (mass 0: none).")
      .def_property_readonly(
          "link_groups", [](const UrdfArm& a) { return a.link_groups; },
          "URDF links of the base ([0]) and of each body 1..n.")
      .def_property_readonly(
          "dry_links", [](const UrdfArm& a) { return a.dry_links; },
          "Links used without hydrodynamics (dry).")
      .def_property_readonly(
          "ignored_links", [](const UrdfArm& a) { return a.ignored_links; },
          "Links off the chain (branches, and below the tip unless folded).")
      .def_property_readonly(
          "folded_beyond_tip", [](const UrdfArm& a) { return a.folded_beyond_tip; },
          "Links below the tip folded into body n (beyond_tip='fold').")
      .def("report", &UrdfArm::report,
           "The import summary: DH table, base and tool transforms, dry and ignored links.")
      .def("__str__", &UrdfArm::report)
      .def(
          "mount",
          [](const UrdfArm& a, const Transform& base_in_vehicle_flu) {
            return mount_from_flu(a, checked_pose(base_in_vehicle_flu, "base_in_vehicle_flu"));
          },
          py::arg("base_in_vehicle_flu") = Transform{},
          "The engine's mount (DH frame 0 in the NED-style vehicle frame) for base_link at "
          "base_in_vehicle_flu in the vehicle's FLU frame: Rx(pi) * base_in_vehicle_flu * "
          "base_dh0.")
      .def(
          "attach",
          [](const UrdfArm& a, const ChainParameters& p, const Transform& base_in_vehicle_flu,
             bool fold_base) {
            ChainParameters c = p;
            attach_urdf_arm(c, a, checked_pose(base_in_vehicle_flu, "base_in_vehicle_flu"),
                            fold_base);
            return c;
          },
          py::arg("params"), py::arg("base_in_vehicle_flu") = Transform{},
          py::arg("fold_base") = true,
          "A copy of params with this arm: mount (see mount()), joints, links and tool; with "
          "fold_base the base load is added to the vehicle.");
  m.def(
      "import_urdf",
      [](const bind::FsPath& path, const std::string& base_link, const std::string& tip_link,
         const std::optional<bind::FsPath>& hydrodynamics, const std::string& beyond_tip) {
        UrdfOptions opt;
        opt.base_link = checked_name(base_link, "base_link");
        opt.tip_link = checked_name(tip_link, "tip_link");
        if (beyond_tip == "fold") {
          opt.beyond_tip = BeyondTip::Fold;
        } else if (beyond_tip != "ignore") {
          throw std::invalid_argument("beyond_tip: must be 'ignore' or 'fold' (got '" + beyond_tip +
                                      "')");
        }
        if (hydrodynamics) {
          const std::string h = checked_name(hydrodynamics->bytes, "hydrodynamics");
          opt.hydrodynamics = detail::load_hydrodynamics_file<detail::ScenarioReader>(h);
        }
        return import_urdf_file(checked_name(path.bytes, "path"), opt);
      },
      py::arg("path"), py::arg("base_link"), py::arg("tip_link"), py::kw_only(),
      py::arg("hydrodynamics") = py::none(), py::arg("beyond_tip") = "ignore",
      "Import the serial chain base_link -> tip_link of a URDF file as standard DH (exact; "
      "fixed joints folded); hydrodynamics: a YAML file of per-link parameters (None: every link "
      "dry); beyond_tip: 'ignore' or 'fold' the links below tip_link. ValueError naming the file, "
      "the element and the value on a bad file.");
#else
  m.attr("HAVE_URDF") = false;
  m.def("import_urdf", [](const py::args&, const py::kwargs&) {
    throw std::runtime_error("uvms was built without tinyxml2 and yaml-cpp: no URDF import");
  });
#endif
}

}  // namespace

void bind_io(py::module_& m) {
  using namespace uvms;
  bind_urdf(m);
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
