/// @file
/// The extension module uvms._core (STYLE.md §6): one bind_<area>() per C++ folder.

#include "bind_util.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "uvms._core: C++ engine of uvms (underwater vehicle-manipulator systems): spatial algebra, "
      "models, Newton-Euler dynamics, the simulator and the adaptive controller. Names equal the "
      "C++ ones.";
  m.attr("__version__") = "0.1.0";
  bind_spatial(m);
  bind_model(m);
  bind_dynamics(m);
  bind_sim(m);
  bind_control(m);  // the controller and closed loop use every engine type above
  bind_io(m);       // scenario files: CaseStudy, from bind_control
}
