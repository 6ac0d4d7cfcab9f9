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
      "C++ ones.\n\n"
      "Attributes of the plain-data classes (ChainParameters, BodyParameters, ControllerConfig, "
      "Scenario, FaultConfig, State, ...) follow one rule, so that no write through an attribute "
      "is lost without a word: a struct attribute is a live view of its owner "
      "(cs.controller.feedforward = True changes cs); a list attribute is a live sequence view "
      "(p.links[0].mass = 2 changes p; assign a whole list to change its length; views of the "
      "elements of a replaced list keep the old values); an array attribute is a read-only copy "
      "(cs.faults.current_step_W[0] = 1 raises ValueError: assign the whole array). Views keep "
      "their owner alive. Engine objects (ChainModel, Simulator, ClosedLoop, ...) hand out "
      "copies: ChainModel.parameters, Simulator.state.";
  m.attr("__version__") = UVMS_VERSION;  // pyproject.toml's, through CMake
  bind_spatial(m);
  bind_model(m);
  bind_dynamics(m);
  bind_sim(m);
  bind_thrusters(m);  // layouts, allocator, ThrusterConfig: before Scenario (bind_control)
  bind_control(m);    // the controller and closed loop use every engine type above
  bind_io(m);         // scenario files: Scenario, from bind_control
}
