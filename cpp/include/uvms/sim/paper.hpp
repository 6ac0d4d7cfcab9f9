#pragma once
/// @file
/// The paper's builders: its case study (Sec. 4) assembled as a Scenario (sim/scenario.hpp): the
/// plant with the full model, the controller with its 9(n+1) = 63 parameters and the gains of Eq.
/// (20), the current of Eq. (19), initial estimates more than 20 % wrong for the mass and
/// first-moment parameters and zero for the current ones, the inverse kinematics and the task.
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
#include <limits>
#include <vector>

#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/sim/scenario.hpp"
#include "uvms/types.hpp"

namespace uvms {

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

/// The paper's case study (see the ASSUMPTIONS in @file) as a Scenario named "paper".
[[nodiscard]] inline Scenario paper_scenario(
    KThetaReading reading = KThetaReading::AdaptationGain) {
  Scenario cs;
  cs.name = "paper";
  cs.plant = paper_parameters();
  cs.nominal = cs.plant;
  cs.nominal.environment.current_W.setZero();  // the controller does not know the current
  const ChainModel model(cs.plant);
  cs.controller = paper_controller_config(model, 1.3, reading);
  cs.initial = State(6);
  cs.initial.q << 0.0, -0.5, 0.5, 0.0, 0.8, 0.0;
  return cs;
}

}  // namespace uvms
