/// @file
/// Bindings of cpp/include/uvms/sim/: the fixed-step integrators and the plant Simulator.
/// run() and run_inputs() convert and check every argument with the GIL held, then release it
/// for the C++ loop (STYLE.md §6), and return the trajectory as a dict of NumPy arrays (copies
/// owned by NumPy). step() keeps the GIL: releasing it would cost more than the step. FaultConfig
/// (sim/faults.hpp) is plain data: ClosedLoop validates it (ValueError naming faults.<field>).
/// A step that meets a non-finite value raises DivergenceError (a RuntimeError) naming the step,
/// the time and the value, with the samples before it in its `rows`.

#include <pybind11/typing.h>

#include <string>
#include <type_traits>
#include <utility>

#include "bind_fields.hpp"
#include "bind_util.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/sim/faults.hpp"
#include "uvms/sim/integrator.hpp"
#include "uvms/sim/simulator.hpp"

using uvms::bind::ArrayD;
using uvms::bind::to_matrixx;
using uvms::bind::to_vector;
using uvms::bind::to_vectorx;
using uvms::bind::view_vectorx;

namespace {

using namespace uvms;

using IntegratorLike = py::typing::Union<Integrator, py::str>;

/// Integrator from the enum or from 'rk4' / 'semi_implicit_euler' (ValueError otherwise).
Integrator integrator_from(const py::handle& h) {
  if (py::isinstance<Integrator>(h)) return h.cast<Integrator>();
  if (py::isinstance<py::str>(h)) return integrator_from_string(h.cast<std::string>());
  throw py::type_error("integrator: must be an Integrator or a str (got " +
                       std::string(py::str(py::type::of(h).attr("__name__"))) + ")");
}

using LogDict = py::typing::Dict<py::str, py::array_t<double>>;

/// The log as {t, p0_W, Q0, nu0, q, qdot}; the arrays are moved into NumPy (no view of C++).
LogDict log_to_dict(SimLog&& log) {
  LogDict d;
  d["t"] = py::cast(std::move(log.t));
  d["p0_W"] = py::cast(std::move(log.p0_W));
  d["Q0"] = py::cast(std::move(log.Q0));
  d["nu0"] = py::cast(std::move(log.nu0));
  d["q"] = py::cast(std::move(log.q));
  d["qdot"] = py::cast(std::move(log.qdot));
  return d;
}

constexpr const char* kRunReturns =
    "Returns\n-------\ndict of NumPy arrays (copies), one row per sample (the initial state, "
    "then one per step): t (N+1,) [s], p0_W (N+1, 3), Q0 (N+1, 4), nu0 (N+1, 6), q (N+1, n), "
    "qdot (N+1, n).\n\nRaises\n------\nDivergenceError at the first step whose new state holds a "
    "non-finite value: its rows are the samples before that step (all finite), and the "
    "Simulator keeps the last finite state and its time.\n\nThe GIL is released during the "
    "loop; do not use this Simulator from another thread meanwhile.";

constexpr const char* kDivergenceDoc =
    "A simulation met a non-finite value (the integrator diverged, or a command was "
    "non-finite) and stopped there; nothing non-finite was handed back.\n\n"
    "Attributes\n----------\nstep : int\n    the step (Simulator) or control period "
    "(ClosedLoop) of the call that met it, counted from 1\ntime : float\n    the time of the "
    "non-finite value [s] (the end of the step for the state)\nquantity : str\n    the first "
    "non-finite value, e.g. 'nu0[0]' (the inputs or commands h0, tau first, then the state's "
    "velocities nu0, qdot and poses p0_W, Q0, q)\nvalue : float\n    its value (nan, inf or "
    "-inf)\nrows : dict of arrays or None\n"
    "    what the run logged before it (all finite; None for a single step); the simulator "
    "keeps the last finite state.";

/// The Python class uvms.DivergenceError, created by bind_sim (the module holds it for the
/// interpreter's lifetime).
py::handle g_divergence_error;

}  // namespace

namespace uvms::bind {

void raise_divergence(const DivergenceError& e, py::object rows) {
  const StepStatus& s = e.status();
  py::object exc = g_divergence_error(py::str(e.what()));
  exc.attr("step") = e.step();
  exc.attr("time") = s.time;
  exc.attr("quantity") =
      std::string(quantity_name(s.quantity)) + "[" + std::to_string(s.index) + "]";
  exc.attr("value") = s.value;
  exc.attr("rows") = std::move(rows);
  PyErr_SetObject(g_divergence_error.ptr(), exc.ptr());
  throw py::error_already_set();
}

}  // namespace uvms::bind

void bind_sim(py::module_& m) {
  using namespace uvms;

  PyObject* div = PyErr_NewExceptionWithDoc("uvms._core.DivergenceError", kDivergenceDoc,
                                            PyExc_RuntimeError, nullptr);
  if (div == nullptr) throw py::error_already_set();
  g_divergence_error = div;  // the new reference, kept
  for (const char* attr : {"step", "time", "quantity", "value", "rows"})
    py::setattr(g_divergence_error, attr, py::none());
  m.add_object("DivergenceError", g_divergence_error);

  py::enum_<Integrator>(m, "Integrator", "Fixed-step integration scheme.")
      .value("RK4", Integrator::RK4, "Classical 4th-order Runge-Kutta (default), 'rk4'.")
      .value("SemiImplicitEuler", Integrator::SemiImplicitEuler,
             "Semi-implicit Euler (1st order), 'semi_implicit_euler'.");
  py::class_<FaultConfig> fc(
      m, "FaultConfig",
      "Faults injected into a ClosedLoop (sim/faults.hpp): sensor noise and delay, actuator "
      "limits, a lost vehicle direction or joint, a payload, a current step, a buoyancy error. "
      "All off by default; a timed fault is active iff its time is finite (inf = never). Plain "
      "data: ClosedLoop validates it. Array attributes are read-only copies: assign a whole "
      "array (cs.faults.current_step_W = [0.2, 0, 0]); cs.faults is a live view.");
  fc.def(py::init<>());
  uvms::bind::def_copy(fc);
  uvms::bind::bind_fields(fc);
  fc.def("any", &FaultConfig::any, "True if any fault is set.");
  fc.def(
      "validate", [](const FaultConfig& f, int n) { f.validate(n); }, py::arg("n"),
      "Raise ValueError naming faults.<field> and the value for a bad configuration.");
  fc.def_property_readonly_static(
      "kNever", [](const py::object&) { return FaultConfig::kNever; }, "inf: a time for never.");

  m.def("integrator_from_string", &integrator_from_string, py::arg("s"),
        "Parse 'rk4' / 'semi_implicit_euler'; ValueError otherwise.");

  static const std::string run_doc =
      std::string(
          "Run n_steps with constant inputs, in C++ without the GIL.\n\n"
          "Parameters\n----------\nn_steps : int >= 0\n"
          "h0 : (6,) vehicle generalized force, body frame [N, N m]\n"
          "tau : (n,) joint torques [N m or N]\n\n") +
      kRunReturns;
  static const std::string run_inputs_doc =
      std::string(
          "Run N steps with per-step inputs, in C++ without the GIL.\n\n"
          "Parameters\n----------\nh0 : (N, 6) vehicle generalized force per step, "
          "body frame [N, N m]\ntau : (N, n) joint torques per step [N m or N]\n\n") +
      kRunReturns;

  py::class_<Simulator>(m, "Simulator",
                        "Fixed-step UVMS plant simulator (paper Sec. 2 dynamics, Eq. (3) per body) "
                        "with inputs h0 (6,) [N, N m] on the vehicle and tau (n,) on the joints.")
      .def(py::init([](const ChainModel& model, double dt, const IntegratorLike& integrator) {
             return Simulator(model, dt, integrator_from(integrator));
           }),
           py::arg("model"), py::arg("dt") = 1e-3, py::arg("integrator") = "rk4",
           "Simulator with its own copy of model, step dt in (0, 1] [s] and integrator "
           "(Integrator or 'rk4' / 'semi_implicit_euler'); starts at rest at the origin.")
      .def_property_readonly("model", &Simulator::model,
                             py::return_value_policy::reference_internal,
                             "The (immutable) model simulated.")
      .def_property_readonly(
          "state", [](const Simulator& s) { return s.state(); }, "The current state. A copy.")
      .def_property_readonly("time", &Simulator::time, "Simulated time [s].")
      .def_property_readonly("dt", &Simulator::dt, "Integration step [s].")
      .def_property_readonly("integrator", &Simulator::integrator, "Integration scheme.")
      .def("set_state", &Simulator::set_state, py::arg("state"),
           "Replace the state (validated like validate_state(); Q0 renormalised).")
      .def("set_dt", &Simulator::set_dt, py::arg("dt"), "Set the step dt in (0, 1] [s].")
      .def("set_time", &Simulator::set_time, py::arg("t"), "Set the simulated time [s].")
      .def(
          "step",
          [](Simulator& s, const ArrayD& h0, const ArrayD& tau) {
            const Vector6 h0v = to_vector<6>(h0, "h0");
            const StepStatus st =
                s.step(h0v, view_vectorx(tau, "tau", s.model().n_links()));  // both checked
            if (!st.ok()) uvms::bind::raise_divergence(s.divergence_error(st, 1), py::none());
          },
          py::arg("h0"), py::arg("tau"),
          "One step of dt with h0 (6,) [N, N m] (vehicle body frame) and tau (n,) [N m or N] "
          "held over the step. Raises DivergenceError (step 1, rows None) if the new state "
          "would hold a non-finite value: the state and time then stay those before the step.")
      .def(
          "run",
          [](Simulator& s, Eigen::Index n_steps, const ArrayD& h0, const ArrayD& tau) {
            if (n_steps < 0)
              throw std::invalid_argument("n_steps: must be >= 0 (got " + std::to_string(n_steps) +
                                          ")");
            const Vector6 h0v = to_vector<6>(h0, "h0");
            const VectorX tauv = to_vectorx(tau, "tau", s.model().n_links());
            // t, p0_W, Q0, nu0, q, qdot per sample, in C++ then in NumPy
            uvms::bind::check_log_size("n_steps", n_steps + 1,
                                       2LL * (14 + 2 * s.model().n_links()));
            SimLog log;
            try {
              py::gil_scoped_release release;
              s.run(n_steps, h0v, tauv, log);
            } catch (const DivergenceError& e) {
              uvms::bind::raise_divergence(e, log_to_dict(std::move(log)));
            }
            return log_to_dict(std::move(log));
          },
          py::arg("n_steps"), py::arg("h0"), py::arg("tau"), run_doc.c_str())
      .def(
          "run_inputs",
          [](Simulator& s, const ArrayD& h0, const ArrayD& tau) {
            const MatrixX h0m = to_matrixx(h0, "h0", -1, 6);
            const MatrixX taum = to_matrixx(tau, "tau", h0m.rows(), s.model().n_links());
            SimLog log;
            try {
              py::gil_scoped_release release;
              s.run(h0m, taum, log);
            } catch (const DivergenceError& e) {
              uvms::bind::raise_divergence(e, log_to_dict(std::move(log)));
            }
            return log_to_dict(std::move(log));
          },
          py::arg("h0"), py::arg("tau"), run_inputs_doc.c_str())
      .def("kinetic_energy", &Simulator::kinetic_energy,
           "Kinetic energy of the bodies and their added fluid in the current state [J].")
      .def("stable_speed_limits", &Simulator::stable_speed_limits,
           "The largest speed of each body axis for which a step of dt is stable against the "
           "body's own damping, (n+1, 6): row i body i (0 the vehicle), columns the axes of its "
           "twist relative to the water [m/s, rad/s]. Per axis k, s_max = (c m_k / dt - d_k) / "
           "(2 q_k), with m_k the diagonal of M_RB + M_A, d_k of D_lin, q_k = D_quad,k (+ "
           "drag_norm on the linear axes) and c the real-axis stability bound of the scheme "
           "(2.785 for RK4, 2 for semi-implicit Euler); inf without quadratic damping.")
      .def(
          "speed_ratio",
          [](Simulator& s) {
            const SpeedRatio r = s.speed_ratio();
            py::dict d;
            d["ratio"] = r.ratio;
            d["body"] = r.body;
            d["axis"] = r.axis;
            d["speed"] = r.speed;
            d["limit"] = r.limit;
            return d;
          },
          "How close the current state is to stable_speed_limits(): {ratio, body, axis, speed, "
          "limit} of the body axis with the largest |nu_rel| / limit (ratio < 1: every body "
          "slower than the step is stable for).");
}
