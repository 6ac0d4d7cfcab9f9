#pragma once
/// @file
/// The paper's case study (Sec. 4) assembled: the plant with the full model, the controller with
/// its 9(n+1) = 63 parameters and the gains of Eq. (20), the current of Eq. (19), initial
/// estimates more than 20 % wrong for the mass and first-moment parameters and zero for the
/// current ones, the inverse kinematics and the task.
///
/// ASSUMPTIONS (ours, the paper does not give them):
///  - starting posture q₀ = [0, −0.5, 0.5, 0, 0.8, 0] rad (σ_min(J_m) ≈ 0.38, away from
///    singularities), vehicle at the origin, level, at rest;
///  - the line: 35 cm along the inertial y axis (starboard) from the initial end-effector
///    position, travelled out, back, out, back (4 × 4 s) with the quintic law, then a 44 s hold
///    (60 s in all) so that convergence can be seen (the estimates' time constant is about 40 s);
///  - initial estimates θ̂(0) = 1.3 θ (30 % wrong) for the restoring (mass and first-moment)
///    entries, 0 for the current-related ones;
///  - CLIK gains K_p = K_o = 20 1/s; control and plant at 1 kHz (RK4);
///  - the reading of K_θ in Eq. (20) (see KThetaReading): by default the numbers of Eq. (20) are
///    taken as the adaptation gain of Eq. (16), K_θ⁻¹ = 100 I₉ (vehicle) and 40 I₉ (links). Read
///    literally (K_θ = 100 I₉, so θ̂̇ = 0.01 Yᵀ s) the estimates' time constant is about
///    K_θ K_v ≈ 10⁶ s for the vehicle: measured on this case study, the run is then identical to
///    the run with adaptation off to three digits (final end-effector error 11 cm), which
///    contradicts the convergence shown in the paper's Figs. 1-2. The literal reading remains
///    available (KThetaReading::Literal; the comparison run `literal_k_theta` of `uvms paper`).

#include <cmath>
#include <vector>

#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/model/case_study.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/faults.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// All the pieces of a closed-loop study, as plain data.
struct CaseStudy {
  ChainParameters plant;    ///< the simulated system (full model, with the current)
  ChainParameters nominal;  ///< the controller's model (kinematics; feed-forward dynamics)
  ControllerConfig controller;
  IkConfig ik;
  State initial;
  Vector3 line_displacement = Vector3(0.0, 0.35, 0.0);
  int n_travels = 4;
  double travel_time = 4.0;
  double dt = 1e-3;  ///< control period [s]
  int plant_substeps = 1;
  double duration = 60.0;    ///< [s]
  FaultConfig faults;        ///< faults injected into the loop (none by default; sim/faults.hpp)
  ThrusterConfig thrusters;  ///< the vehicle's thrusters (ideal by default; sim/thruster_loop.hpp)
};

/// The true θ of Eq. (14) for every body of a model, with no current (case_study_data.md §3).
[[nodiscard]] inline std::vector<Vector9> true_restoring_parameters(const ChainModel& model) {
  std::vector<Vector9> th;
  for (int i = 0; i < model.n_bodies(); ++i) th.push_back(model.body(i).restoring_parameters());
  return th;
}

/// How the numbers given for K_θ in Eq. (20) enter the update law (16), θ̂̇ = K_θ⁻¹ Yᵀ s.
enum class KThetaReading {
  AdaptationGain,  ///< Eq. (20)'s numbers are K_θ⁻¹ (default; see the ASSUMPTIONS above)
  Literal,         ///< Eq. (20)'s numbers are K_θ, as printed
};

/// The gains of Eq. (20) for an n-link chain: Λ₀ = blockdiag(0.4 I₃, 0.6 I₃), λ_i = 0.9,
/// K_v,0 = blockdiag(9100 I₃, 9800 I₃), K_v,i = blockdiag(600 I₃, 800 I₃), K_θ,0 = 100 I₉,
/// K_θ,i = 40 I₉; θ̂(0) = estimate_factor × θ_true (restoring entries), current entries 0.
[[nodiscard]] inline ControllerConfig paper_controller_config(
    const ChainModel& model, double estimate_factor = 1.3,
    KThetaReading reading = KThetaReading::AdaptationGain) {
  const int n = model.n_links();
  ControllerConfig c;
  c.lambda_p0 = 0.4;
  c.lambda_o0 = 0.6;
  c.lambda = VectorX::Constant(n, 0.9);
  c.tau_max = VectorX::Constant(n, std::numeric_limits<double>::infinity());
  const std::vector<Vector9> th = true_restoring_parameters(model);
  for (int i = 0; i <= n; ++i) {
    BodyGains g;
    Vector6 kv;
    if (i == 0) {
      kv << 9100, 9100, 9100, 9800, 9800, 9800;
      g.K_theta = 100.0 * Matrix9::Identity();
    } else {
      kv << 600, 600, 600, 800, 800, 800;
      g.K_theta = 40.0 * Matrix9::Identity();
    }
    if (reading == KThetaReading::AdaptationGain) g.K_theta = g.K_theta.inverse().eval();
    g.K_v = kv.asDiagonal();
    c.bodies.push_back(g);
    Vector9 th0 = Vector9::Zero();
    th0.head<3>() = estimate_factor * th[i].head<3>();
    th0[5] = estimate_factor * th[i][5];
    c.theta_hat0.push_back(th0);
  }
  return c;
}

/// The paper's case study (see the ASSUMPTIONS in @file).
[[nodiscard]] inline CaseStudy paper_case_study(
    KThetaReading reading = KThetaReading::AdaptationGain) {
  CaseStudy cs;
  cs.plant = paper_parameters();
  cs.nominal = cs.plant;
  cs.nominal.environment.current_W.setZero();  // the controller does not know the current
  const ChainModel model(cs.plant);
  cs.controller = paper_controller_config(model, 1.3, reading);
  cs.initial = State(6);
  cs.initial.q << 0.0, -0.5, 0.5, 0.0, 0.8, 0.0;
  return cs;
}

/// The trajectory of a case study: the line from the initial end-effector pose. Throws
/// std::invalid_argument (validate_state) when cs.initial does not fit cs.nominal.
[[nodiscard]] inline WaypointTrajectory case_study_trajectory(const CaseStudy& cs) {
  const ChainModel model(cs.nominal);
  validate_state(model, cs.initial);  // sizes, finiteness, unit Q0: before any kinematics
  ChainData data(model);
  forward_kinematics(model, data, cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
  const Transform& T = data.T_W[model.n_links() + 1];
  const Pose start{T.r, rotation_to_quat(T.R)};
  return WaypointTrajectory::line(start, cs.line_displacement, cs.n_travels, cs.travel_time);
}

/// Build the closed loop of a case study, set to its initial state.
[[nodiscard]] inline ClosedLoop make_closed_loop(const CaseStudy& cs) {
  const ChainModel plant(cs.plant);
  const ChainModel nominal(cs.nominal);
  const AdaptiveController ctrl(nominal, cs.controller);
  const InverseKinematics ik(nominal, cs.ik);
  ClosedLoop loop(plant, ctrl, ik, case_study_trajectory(cs), cs.dt, cs.plant_substeps, cs.faults,
                  cs.thrusters);
  loop.reset(cs.initial);
  return loop;
}

}  // namespace uvms
