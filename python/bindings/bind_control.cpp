/// @file
/// Bindings of cpp/include/uvms/control/ and the closed loop of sim/: the modular adaptive
/// controller of Eqs. (10)-(18), the regressor of Eq. (14), trajectories, inverse kinematics and
/// the paper's case study (Sec. 4). Names equal the C++ ones; results are copies; attributes of
/// the configuration structs follow the rule of bind_fields.hpp (live views, read-only arrays).

#include <pybind11/typing.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "bind_fields.hpp"
#include "bind_util.hpp"
#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/control/regressor.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/cycle_log.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/sim/scenario.hpp"

using namespace uvms;
using uvms::bind::ArrayD;
using uvms::bind::to_matrix;
using uvms::bind::to_vector;

namespace uvms::bind {

void retire_members(ChainParameters& p) {
  retire_views(p.joints);
  retire_views(p.links);
}
void retire_members(ControllerConfig& c) {
  retire_views(c.bodies);
  retire_views(c.theta_hat0);
}
void retire_members(Scenario& cs) {
  retire_members(cs.plant);
  retire_members(cs.nominal);
  retire_members(cs.controller);
  retire_members(cs.thrusters);
}

}  // namespace uvms::bind

namespace {

/// A read-write attribute by the rule of bind_fields.hpp: struct and list attributes are live
/// views of the owner, array attributes read-only copies.
template <typename T, typename M>
void prop(py::class_<T>& cls, const char* name, M T::*pm, const char* doc) {
  uvms::bind::field(cls, name, pm, doc);
}

/// Every field of an end-effector reference finite and Q a unit quaternion (ValueError naming
/// `name`.field): the inverse kinematics would otherwise turn them into NaN desired motion.
void check_reference(const PoseReference& r, const std::string& name) {
  detail::require_finite(name + ".p", r.p);
  detail::require_finite(name + ".v", r.v);
  detail::require_finite(name + ".a", r.a);
  detail::require_finite(name + ".Q", r.Q);
  if (std::abs(r.Q.norm() - 1.0) > 1e-6)
    detail::fail(name + ".Q", "must be a unit quaternion [eta, eps] (norm within 1e-6 of 1)",
                 detail::format_value(r.Q));
  detail::require_finite(name + ".omega", r.omega);
  detail::require_finite(name + ".omega_dot", r.omega_dot);
}

/// The per-cycle log (sim/cycle_log.hpp) as a dict of arrays, one per column of kCycleColumns
/// present in it (the thruster columns with thrusters only): (N,) for a scalar column,
/// (N, width) otherwise, float64 or int64.
py::typing::Dict<py::str, py::array> cycle_log_to_dict(const CycleLog& log) {
  py::typing::Dict<py::str, py::array> out;
  const auto N = static_cast<py::ssize_t>(log.size());
  for (std::size_t c = 0; c < kCycleColumns.size(); ++c) {
    if (!log.present(c)) continue;
    const LogColumn& col = kCycleColumns[c];
    std::vector<py::ssize_t> shape{N};
    if (!col.scalar) shape.push_back(log.width(c));
    if (col.type == LogColumn::kFloat64) {
      py::array_t<double> a(shape);
      log.copy_column(c, a.mutable_data());
      out[col.name] = std::move(a);
    } else {
      py::array_t<std::int64_t> a(shape);
      log.copy_column(c, a.mutable_data());
      out[col.name] = std::move(a);
    }
  }
  return out;
}

}  // namespace

void bind_control(py::module_& m) {
  m.def(
      "cycle_log_schema",
      [](int n_links, int n_thrusters) {
        if (n_links < 0) detail::fail("n_links", "must be >= 0", std::to_string(n_links));
        if (n_thrusters < 0 || n_thrusters > kMaxThrusters)
          detail::fail("n_thrusters", "must be in 0.." + std::to_string(kMaxThrusters),
                       std::to_string(n_thrusters));
        return cycle_log_schema_json(n_links, n_thrusters);
      },
      py::arg("n_links"), py::arg("n_thrusters") = 0,
      "The columns of the per-cycle log (sim/cycle_log.hpp) for a chain of n_links and "
      "n_thrusters thrusters (0: the ideal actuator, no allocator columns), as JSON: "
      "[{name, shape ([] or [width]), unit, dtype, timing, doc}, ...] in file order.");
  // regressor, Eq. (14)
  m.def(
      "regressor", [](const ArrayD& R_W) { return regressor(to_matrix<3, 3>(R_W, "R_W")); },
      py::arg("R_W"),
      "Minimum regressor Y(R) of Eq. (14), body-frame form (uses R^T), R_W (3, 3) -> (6, 9).");
  m.def(
      "regressor_times",
      [](const ArrayD& R_W, const ArrayD& theta) {
        return regressor_times(to_matrix<3, 3>(R_W, "R_W"), to_vector<9>(theta, "theta"));
      },
      py::arg("R_W"), py::arg("theta"), "Y(R) theta of Eq. (14); R_W (3, 3), theta (9,) -> (6,).");
  m.def(
      "regressor_transpose_times",
      [](const ArrayD& R_W, const ArrayD& s) {
        return regressor_transpose_times(to_matrix<3, 3>(R_W, "R_W"), to_vector<6>(s, "s"));
      },
      py::arg("R_W"), py::arg("s"),
      "Y(R)^T s, the direction of the update law (16); R_W (3, 3), s (6,) -> (9,).");

  // gains and configuration
  py::class_<BodyGains> bg(m, "BodyGains", "Gains of one body's controller, Eqs. (13), (16).");
  bg.def(py::init<>());
  uvms::bind::def_copy(bg);
  uvms::bind::bind_list_view<BodyGains>(m, "BodyGainsList", "BodyGains");
  uvms::bind::bind_list_view<Vector9>(m, "ArrayList", "arrays");
  uvms::bind::bind_fields(bg);

  py::class_<ControllerConfig> cc(m, "ControllerConfig",
                                  "Configuration of the adaptive controller, Eqs. (10)-(18).");
  cc.def(py::init<>());
  uvms::bind::def_copy(cc);
  uvms::bind::bind_fields(cc);
  cc.def(
      "validate", [](const ControllerConfig& c, int n) { c.validate(n); }, py::arg("n"),
      "Raise ValueError naming the field if the configuration does not fit n links.");

  py::class_<Desired> des(m, "Desired", "Desired vehicle and joint motion (IK output).");
  des.def(py::init<>())
      .def(py::init([](int n) { return Desired(uvms::bind::check_links("n", n)); }), py::arg("n"),
           "Desired motion at rest for n joints, n in [0, 9999].");
  uvms::bind::def_copy(des);
  prop(des, "p0_W", &Desired::p0_W, "p_d,0 (3,) [m], inertial.");
  prop(des, "Q0", &Desired::Q0, "Q_d,0 = [eta, eps] (4,).");
  prop(des, "nu0", &Desired::nu0, "nu_d,0 in the desired vehicle frame (6,).");
  prop(des, "nu0_dot", &Desired::nu0_dot, "Its derivative (6,).");
  prop(des, "q", &Desired::q, "q_d (n,).");
  prop(des, "qdot", &Desired::qdot, "qdot_d (n,).");
  prop(des, "qddot", &Desired::qddot, "qddot_d (n,).");

  py::class_<AdaptiveController>(m, "AdaptiveController",
                                 "The modular adaptive controller of Sec. 3, Eqs. (10)-(18).")
      .def(py::init<const ChainModel&, const ControllerConfig&>(), py::arg("model"),
           py::arg("config"))
      .def(
          "compute",
          [](AdaptiveController& c, const State& x, const Desired& d) {
            validate_state(c.model(), x);
            validate_desired(c.model().n_links(), d);
            c.compute(x, d);
          },
          py::arg("x"), py::arg("d"), "Eqs. (10)-(15), (17), (18) without updating theta_hat.")
      .def(
          "adapt",
          [](AdaptiveController& c, double dt) {
            detail::require_positive("dt", dt);
            c.adapt(dt);
          },
          py::arg("dt"), "The update law (16) over dt with the last compute()'s s and R.")
      .def(
          "step",
          [](AdaptiveController& c, const State& x, const Desired& d, double dt) {
            validate_state(c.model(), x);
            validate_desired(c.model().n_links(), d);
            detail::require_nonnegative("dt", dt);
            c.step(x, d, dt);
            return py::typing::Tuple<py::array_t<double>, py::array_t<double>>(
                py::make_tuple(uvms::bind::to_numpy(c.h0()), uvms::bind::to_numpy(c.tau())));
          },
          py::arg("x"), py::arg("d"), py::arg("dt"),
          "compute() then adapt(dt); returns (h0 (6,), tau (n,)), Eqs. (17)-(18).")
      .def_property_readonly(
          "h0", [](const AdaptiveController& c) { return Vector6(c.h0()); },
          "Vehicle generalized force, Eq. (18), saturated (6,).")
      .def_property_readonly(
          "tau", [](const AdaptiveController& c) { return VectorX(c.tau()); },
          "Joint torques, Eq. (17), saturated (n,).")
      .def_property_readonly(
          "h0_unsaturated", [](const AdaptiveController& c) { return Vector6(c.h0_unsaturated()); },
          "h0 before saturation (6,).")
      .def_property_readonly(
          "tau_unsaturated",
          [](const AdaptiveController& c) { return VectorX(c.tau_unsaturated()); },
          "tau before saturation (n,).")
      .def_property_readonly("saturated", &AdaptiveController::saturated,
                             "Whether the last compute() clipped an output.")
      .def_property_readonly(
          "e0", [](const AdaptiveController& c) { return Vector6(c.e0()); },
          "Vehicle error e_0 of Eq. (11) (6,).")
      .def_property_readonly(
          "s", [](const AdaptiveController& c) { return c.s(); }, "s_i of Eq. (12), n+1 (6,).")
      .def_property_readonly(
          "nu_ref", [](const AdaptiveController& c) { return c.nu_ref(); },
          "Reference twists nu_ref,i of Eq. (10) (the paper's nu_r), n+1 arrays (6,).")
      .def_property_readonly(
          "nu_ref_dot", [](const AdaptiveController& c) { return c.nu_ref_dot(); },
          "Their analytic derivatives (feed-forward only), n+1 arrays (6,).")
      .def_property_readonly(
          "h_r", [](const AdaptiveController& c) { return c.h_r(); }, "h_r,i of Eq. (13).")
      .def_property_readonly(
          "h_c", [](const AdaptiveController& c) { return c.h_c(); }, "h_c,i of Eq. (15).")
      .def(
          "body_rotation",
          [](const AdaptiveController& c, int i) {
            if (i < 0 || i >= c.model().n_bodies())
              detail::fail("i", "must be a body index in [0, n]", std::to_string(i));
            return Matrix3(c.body_rotation(i));
          },
          py::arg("i"), "R_i of body i at the last compute() (3, 3).")
      .def_property_readonly("theta_hat", &AdaptiveController::theta_hat,
                             "theta_hat of every body, (n+1, 9), Eq. (16). A copy.")
      .def(
          "set_theta_hat",
          [](AdaptiveController& c, const MatrixX& th) {
            if (th.rows() != c.model().n_bodies() || th.cols() != kParamsPerBody)
              detail::fail(
                  "theta_hat", "must have shape (" + std::to_string(c.model().n_bodies()) + ", 9)",
                  "(" + std::to_string(th.rows()) + ", " + std::to_string(th.cols()) + ")");
            detail::require_finite("theta_hat", th);
            for (int i = 0; i < c.model().n_bodies(); ++i)
              c.body(i).set_theta_hat(th.row(i).transpose());
          },
          py::arg("theta_hat"), "Replace the estimates, (n+1, 9).");

  // trajectories
  py::class_<QuinticLaw>(m, "QuinticLaw", "s, s_dot, s_ddot of the quintic time law.")
      .def_readonly("s", &QuinticLaw::s)
      .def_readonly("s_dot", &QuinticLaw::s_dot)
      .def_readonly("s_ddot", &QuinticLaw::s_ddot);
  m.def(
      "quintic",
      [](double t, double T) {
        detail::require_finite("t", t);
        detail::require_positive("T", T);
        return quintic(t, T);
      },
      py::arg("t"), py::arg("T"), "Quintic time law 10u^3 - 15u^4 + 6u^5, u = t/T (Sec. 4).");
  py::class_<Pose> pose(m, "Pose", "A pose in the inertial frame: p (3,), Q = [eta, eps] (4,).");
  pose.def(py::init<>())
      .def(py::init([](const Vector3& p, const Vector4& Q) {
             return Pose{p, Q};
           }),
           py::arg("p"), py::arg("Q"));
  uvms::bind::def_copy(pose);
  prop(pose, "p", &Pose::p, "Position (3,) [m].");
  prop(pose, "Q", &Pose::Q, "Attitude [eta, eps] (4,).");
  py::class_<PoseReference> pr(m, "PoseReference", "End-effector reference (inertial frame).");
  pr.def(py::init<>());
  uvms::bind::def_copy(pr);
  prop(pr, "p", &PoseReference::p, "p_d,e (3,) [m].");
  prop(pr, "v", &PoseReference::v, "pdot_d,e (3,) [m/s].");
  prop(pr, "a", &PoseReference::a, "pddot_d,e (3,) [m/s^2].");
  prop(pr, "Q", &PoseReference::Q, "Q_d,e (4,).");
  prop(pr, "omega", &PoseReference::omega, "omega_d,e (3,) [rad/s].");
  prop(pr, "omega_dot", &PoseReference::omega_dot, "omegadot_d,e (3,) [rad/s^2].");
  py::class_<WaypointTrajectory>(m, "WaypointTrajectory",
                                 "Pose waypoints joined with the quintic law, then held.")
      .def(py::init<std::vector<Pose>, std::vector<double>>(), py::arg("waypoints"),
           py::arg("durations"))
      .def_static(
          "line",
          [](const Pose& start, const ArrayD& displacement, int n_travels, double travel_time) {
            // the scenario loader's limit: beyond it the waypoints would take the memory
            if (n_travels > 1000000)
              detail::fail("n_travels", "must be in [1, 1000000]", std::to_string(n_travels));
            return WaypointTrajectory::line(start, to_vector<3>(displacement, "displacement"),
                                            n_travels, travel_time);
          },
          py::arg("start"), py::arg("displacement"), py::arg("n_travels"), py::arg("travel_time"),
          "The paper's task: a line travelled n_travels times, alternating direction.")
      .def_property_readonly("duration", &WaypointTrajectory::duration, "[s]")
      .def_property_readonly("waypoints", &WaypointTrajectory::waypoints, "A copy.")
      .def(
          "evaluate",
          [](const WaypointTrajectory& w, double t) {
            detail::require_finite("t", t);
            return w.evaluate(t);
          },
          py::arg("t"), "The reference at time t [s].");

  // inverse kinematics
  py::enum_<IkMode>(m, "IkMode", "Which Jacobian the inverse kinematics inverts.")
      .value("ArmOnly", IkMode::ArmOnly)
      .value("WholeSystem", IkMode::WholeSystem);
  py::class_<IkConfig> ikc(m, "IkConfig", "Gains of the closed-loop inverse kinematics.");
  ikc.def(py::init<>());
  uvms::bind::def_copy(ikc);
  uvms::bind::bind_fields(ikc);
  py::class_<InverseKinematics>(m, "InverseKinematics",
                                "Closed-loop inverse kinematics of Eq. (7) with DLS.")
      .def(py::init<const ChainModel&, const IkConfig&>(), py::arg("model"), py::arg("config"))
      .def(
          "reset",
          [](InverseKinematics& ik, const ArrayD& p0_W, const ArrayD& Q0, const ArrayD& q) {
            const int n = static_cast<int>(ik.desired().q.size());
            ik.reset(to_vector<3>(p0_W, "p0_W"), uvms::bind::to_unit_quat(Q0, "Q0"),
                     uvms::bind::to_vectorx(q, "q", n));
          },
          py::arg("p0_W"), py::arg("Q0"), py::arg("q"),
          "Start from the actual configuration (the vehicle pose to hold is this one); p0_W "
          "(3,) [m], Q0 (4,) unit, q (n,).")
      .def(
          "step",
          [](InverseKinematics& ik, const PoseReference& r, double dt) {
            check_reference(r, "r");
            detail::require_nonnegative("dt", dt);
            return Desired(ik.step(r, dt));
          },
          py::arg("r"), py::arg("dt"), "One CLIK step; returns the Desired at this instant.")
      .def("end_effector_pose", &InverseKinematics::end_effector_pose,
           "End-effector pose of the desired configuration.")
      .def_property_readonly(
          "task_error", [](const InverseKinematics& ik) { return Vector6(ik.task_error()); },
          "[p_d - p_e; eps of Q_d Q_e^-1] of the last step (6,).")
      .def_property_readonly("sigma_min", &InverseKinematics::sigma_min,
                             "Smallest singular value of the inverted Jacobian.")
      .def_property_readonly("damping", &InverseKinematics::damping, "DLS damping used.")
      .def_property_readonly("rate_limited", &InverseKinematics::rate_limited,
                             "Whether the last step scaled qdot_d or qddot_d to the limits.");

  // the closed loop and the case study
  py::enum_<KThetaReading>(m, "KThetaReading", "How Eq. (20)'s K_theta enters Eq. (16).")
      .value("AdaptationGain", KThetaReading::AdaptationGain)
      .value("Literal", KThetaReading::Literal);
  py::class_<Scenario> cs(m, "Scenario",
                          "One closed-loop study (sim/scenario.hpp): plant, controller's model "
                          "and gains, inverse kinematics, task, initial state, faults, rate. "
                          "uvms.CaseStudy is the same class (its former name).");
  cs.def(py::init<>());
  uvms::bind::def_copy(cs);
  uvms::bind::bind_fields(cs);
  // Scenario.cs (the scenario itself, for code of the CaseStudy days): python/uvms/__init__.py
  m.def("paper_case_study", &paper_scenario, py::arg("reading") = KThetaReading::AdaptationGain,
        "The paper's case study (Sec. 4), with the gains of Eq. (20).");
  m.def(
      "paper_controller_config",
      [](const ChainModel& model, double estimate_factor, KThetaReading reading) {
        return paper_controller_config(
            model, uvms::bind::to_finite(estimate_factor, "estimate_factor"), reading);
      },
      py::arg("model"), py::arg("estimate_factor") = 1.3,
      py::arg("reading") = KThetaReading::AdaptationGain,
      "The gains of Eq. (20) and initial estimates for a model.");
  m.def("true_restoring_parameters", &true_restoring_parameters, py::arg("model"),
        "True theta of Eq. (14) of every body with no current, n+1 arrays (9,).");
  m.def("case_study_trajectory", &scenario_trajectory, py::arg("cs"),
        "The line task of a case study, from its initial end-effector pose.");

  py::class_<ClosedLoop>(m, "ClosedLoop", "Trajectory, IK, controller and plant, stepped together.")
      .def(py::init<const ChainModel&, const AdaptiveController&, const InverseKinematics&,
                    const WaypointTrajectory&, double, int, const FaultConfig&>(),
           py::arg("plant"), py::arg("controller"), py::arg("ik"), py::arg("trajectory"),
           py::arg("dt_control"), py::arg("plant_substeps") = 1, py::arg("faults") = FaultConfig())
      .def(py::init([](const Scenario& c) { return make_closed_loop(c); }), py::arg("cs"),
           "The closed loop of a case study, set to its initial state.")
      .def("reset", &ClosedLoop::reset, py::arg("x"), "Set the plant state; restart the IK.")
      .def(
          "step",
          [](ClosedLoop& loop) {
            const StepStatus st = loop.step();
            if (!st.ok())
              uvms::bind::raise_divergence(
                  loop.simulator().divergence_error(st, 1, "closed loop", "control period"),
                  py::none());
          },
          "One control period (reference, IK, control, plant). Raises DivergenceError (step 1, "
          "rows None) for a non-finite command or plant state; the plant keeps its last finite "
          "state.")
      .def(
          "run",
          [](ClosedLoop& loop, Eigen::Index n_steps, int log_every) {
            if (n_steps < 0) detail::fail("n_steps", "must be >= 0", std::to_string(n_steps));
            if (log_every < 1) detail::fail("log_every", "must be >= 1", std::to_string(log_every));
            const int n = loop.simulator().model().n_links();
            const int nt = loop.thrusters().active() ? loop.thrusters().size() : 0;
            long long width = 0;
            for (const LogColumn& c : kCycleColumns)
              if (c.present(nt)) width += c.width(n, nt);
            const long long rows = n_steps / log_every + (n_steps % log_every != 0 ? 1 : 0);
            uvms::bind::check_log_size("n_steps", rows, 2 * width);  // the log and its copies
            CycleLog log;
            try {
              py::gil_scoped_release release;
              loop.run(n_steps, log, log_every);
            } catch (const DivergenceError& e) {
              uvms::bind::raise_divergence(e, cycle_log_to_dict(log));
            }
            return cycle_log_to_dict(log);
          },
          py::arg("n_steps"), py::arg("log_every") = 1,
          "Run n_steps control periods in C++ without the GIL; returns the per-cycle log (the "
          "columns of uvms-rt's log, uvms.cycle_log_schema) of every log_every-th period "
          "(periods 0, log_every, ...): row k is that period's state read at its start (t, p0_W, "
          "Q0, nu0, q, qdot), the reference at t (p_ref, Q_ref), the end-effector pose of the "
          "state and its errors (p_e, Q_e, e_p, e_o), the IK output (q_d, qdot_d), the command "
          "sent (h0, tau) and theta_hat after the update, with thrusters the allocator's report "
          "(thrust, h0_achieved, h0_unallocated, thrusters_limited, dofs_limited, "
          "alloc_iterations, alloc_converged); timing columns zero. With log_every 1 equals "
          "uvms-rt --mode lockstep bit for bit. The state after the last period is no row: "
          "end_effector_error() gives its errors. Raises DivergenceError at the first period "
          "with a non-finite command or plant state (its step is that period, counted from 1): "
          "its rows are the rows of the periods before it, all finite, and the plant keeps its "
          "last finite state.")
      .def(
          "end_effector_error",
          [](ClosedLoop& l) {
            Vector3 e_p, e_o;
            l.end_effector_error(e_p, e_o);
            return py::make_tuple(e_p, e_o);
          },
          "(e_p, e_o) of the plant's current state against the reference at the current time, "
          "as run() logs them: e_p = p_d,e - p_e (3,), e_o = eps of Q_e^-1 * Q_d,e (3,).")
      .def_property_readonly(
          "state", [](ClosedLoop& l) { return State(l.simulator().state()); }, "Plant state.")
      .def_property_readonly("time", &ClosedLoop::time, "[s]")
      .def_property_readonly("dt", &ClosedLoop::dt, "Control period [s].")
      .def_property_readonly(
          "theta_hat", [](ClosedLoop& l) { return l.controller().theta_hat(); },
          "theta_hat (n+1, 9). A copy.")
      .def_property_readonly(
          "h0", [](ClosedLoop& l) { return Vector6(l.controller().h0()); }, "Last h0 (6,).")
      .def_property_readonly(
          "tau", [](ClosedLoop& l) { return VectorX(l.controller().tau()); }, "Last tau (n,).")
      .def_property_readonly(
          "h0_command", [](ClosedLoop& l) { return Vector6(l.h0_command()); },
          "Last h0 applied to the plant (after the actuator faults) (6,).")
      .def_property_readonly(
          "tau_command", [](ClosedLoop& l) { return VectorX(l.tau_command()); },
          "Last tau applied to the plant (after the actuator faults) (n,).")
      .def_property_readonly(
          "faults", [](ClosedLoop& l) { return FaultConfig(l.faults().config()); },
          "The FaultConfig in use (a copy; sizes filled in).")
      .def_property_readonly(
          "plant_faults_applied", [](ClosedLoop& l) { return l.faults().plant_events_applied(); },
          "Number of plant faults (payload, current step, buoyancy error) applied so far.")
      .def("end_effector_pose", &ClosedLoop::end_effector_pose, "Plant end-effector pose.");
}
