/// @file
/// The extension module uvms._core (STYLE.md §6): one bind_<area>() per C++ folder.

#include "bind_util.hpp"

#ifndef UVMS_VERSION
#error "UVMS_VERSION (pyproject.toml's version) is defined by python/CMakeLists.txt"
#endif

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "uvms._core: C++ engine of uvms (underwater vehicle-manipulator systems): spatial algebra, "
      "models, Newton-Euler dynamics, the simulator and the adaptive controller. Names equal the "
      "C++ ones.";
  m.attr("__version__") = UVMS_VERSION;  // pyproject.toml's, through CMake
  bind_spatial(m);
  bind_model(m);
  bind_dynamics(m);
  bind_sim(m);
  bind_control(m);  // the controller and closed loop use every engine type above
  bind_io(m);       // scenario files: CaseStudy, from bind_control
}
