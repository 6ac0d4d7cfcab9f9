#pragma once
/// @file
/// A Scenario: one closed-loop study as plain data — the plant, the controller's model and
/// gains, the inverse kinematics, the task, the initial state, the faults and the rate — and the
/// closed loop built from it, with the vehicle's thrusters when it has some. The paper's case study
/// is one Scenario (sim/paper.hpp); scenario files hold one each (io/scenario_reader.hpp,
/// io/scenario_writer.hpp).

#include <string>

#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/fields.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/faults.hpp"
#include "uvms/sim/thruster_loop.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// All the pieces of a closed-loop study, as plain data.
struct Scenario {
  std::string name = "scenario";  ///< a label (not part of equality)
  ChainParameters plant;          ///< the simulated system (full model, with the current)
  ChainParameters nominal;        ///< the controller's model (kinematics; feed-forward dynamics)
  ControllerConfig controller;
  IkConfig ik;
  State initial;
  Vector3 line_displacement = Vector3(0.0, 0.35, 0.0);  ///< the task: a line, inertial [m]
  int n_travels = 4;                                    ///< travels along it, out and back
  double travel_time = 4.0;                             ///< [s] each
  double dt = 1e-3;                                     ///< control period [s]
  int plant_substeps = 1;                               ///< plant steps per control period
  double duration = 60.0;                               ///< [s]
  std::string mode = "realtime";  ///< default mode of uvms-rt: realtime or lockstep (a label)
  FaultConfig faults;             ///< faults injected into the loop (none by default)
  ThrusterConfig thrusters;  ///< the vehicle's thrusters (ideal by default; sim/thruster_loop.hpp)
};

/// Accepted ranges of the run options [s] (checked by the scenario reader).
inline constexpr double kScenarioDtMin = 1e-5;       ///< control period: at most 100 kHz
inline constexpr double kScenarioDtMax = 1.0;        ///< at least 1 Hz
inline constexpr double kScenarioPlantDtMin = 1e-6;  ///< plant step dt / plant_substeps
inline constexpr int kScenarioSubstepsMax = 1000;
inline constexpr double kScenarioDurationMax = 1e6;

/// The fields of a Scenario (see uvms/fields.hpp), in the order of a scenario file; the task
/// and the run options are grouped under `task:` and `run:`.
constexpr auto fields(Tag<Scenario>) {
  using S = Scenario;
  return std::make_tuple(
      field("name", &S::name, "the scenario's name").label(),
      field("plant", &S::plant, "the simulated system"),
      field("nominal", &S::nominal, "the controller's model (kinematics and feed-forward dynamics)")
          .custom(),
      field("controller", &S::controller, "the modular adaptive controller, Eqs. (10)-(18)"),
      field("ik", &S::ik, "closed-loop inverse kinematics"),
      field("displacement", &S::line_displacement, "inertial [m]")
          .in_section("task")
          .as_attribute("line_displacement"),
      field("n_travels", &S::n_travels, "out and back").range(1, 1000000).in_section("task"),
      field("travel_time", &S::travel_time, "[s] each, quintic time law").in_section("task"),
      field("initial", &S::initial, "initial state"),
      field("dt", &S::dt, "control period [s], in [1e-5, 1]").in_section("run"),
      field("plant_substeps", &S::plant_substeps, "plant RK4 steps per period")
          .range(1, kScenarioSubstepsMax)
          .in_section("run"),
      field("duration", &S::duration, "[s]").in_section("run"),
      field("mode", &S::mode, "uvms-rt default: realtime or lockstep").label().in_section("run"),
      field("faults", &S::faults,
            "faults injected into the loop (sim/faults.hpp); times: .inf = never")
          .optional(),
      field("thrusters", &S::thrusters,
            "the vehicle's thrusters (sim/thruster_loop.hpp): body frame x forward, z down "
            "[m, N, s]; absent = the ideal 6-DOF actuator")
          .optional()
          .custom());
}

/// Exact equality of two scenarios: every field but the labels (name, mode), every number
/// compared with ==.
[[nodiscard]] inline bool same_scenario(const Scenario& a, const Scenario& b) {
  return same_fields(a, b);
}

/// Exact equality of two chains (every number compared with ==).
[[nodiscard]] inline bool same_chain(const ChainParameters& a, const ChainParameters& b) {
  return same_fields(a, b);
}

/// The trajectory of a scenario: the line from the initial end-effector pose. Throws
/// std::invalid_argument (validate_state) when sc.initial does not fit sc.nominal.
[[nodiscard]] inline WaypointTrajectory scenario_trajectory(const Scenario& sc) {
  const ChainModel model(sc.nominal);
  validate_state(model, sc.initial);  // sizes, finiteness, unit Q0: before any kinematics
  ChainData data(model);
  forward_kinematics(model, data, sc.initial.p0_W, sc.initial.Q0, sc.initial.q);
  const Transform& T = data.T_W[model.n_links() + 1];
  const Pose start{T.r, rotation_to_quat(T.R)};
  return WaypointTrajectory::line(start, sc.line_displacement, sc.n_travels, sc.travel_time);
}

/// Build the closed loop of a scenario, set to its initial state.
[[nodiscard]] inline ClosedLoop make_closed_loop(const Scenario& sc) {
  const ChainModel plant(sc.plant);
  const ChainModel nominal(sc.nominal);
  const AdaptiveController ctrl(nominal, sc.controller);
  const InverseKinematics ik(nominal, sc.ik);
  ClosedLoop loop(plant, ctrl, ik, scenario_trajectory(sc), sc.dt, sc.plant_substeps, sc.faults,
                  sc.thrusters);
  loop.reset(sc.initial);
  return loop;
}

}  // namespace uvms
