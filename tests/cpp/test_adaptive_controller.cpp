// Tests of control/adaptive_controller.hpp: the modular adaptive control law of Sec. 3, Eqs.
// (10)-(18). The backward recursion (15), (17), (18) against the explicit Jacobian-transpose sum
// over the bodies; the errors (10)-(12) against hand-worked values and the twist recursion (2);
// the optional feed-forward against Newton-Euler inverse dynamics and against finite differences;
// the update law (16), its projection and its freezing under saturation; the modularity (one
// BodyController for every body); and the configuration checks.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/expect.hpp"
#include "support/random.hpp"
#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/regressor.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/dynamics/newton_euler.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/spatial/transform.hpp"

namespace uvms::adaptive_controller_test {
namespace {

using test::expect_rejects;
using test::invalid_argument_message;

constexpr double kPi = 3.14159265358979323846;

// Σ J_iᵀ h_r,i against the recursion (15): the same products summed in another order, with lever
// arms of a few metres; relative to the largest |h_r,i| (up to ~1e5 on the paper gains).
constexpr double kDualityRelTol = 1e-12;

// ν_i = J_i ζ against the twist recursion (2): O(10) sums of O(1) products.
constexpr double kTwistTol = 1e-12;

// s on the desired motion: the error quaternion Q⁻¹ ⊗ Q has η = ‖Q‖² = 1 ± 2 ulp, so the twists
// agree to a few ulps of O(1) values.
constexpr double kZeroErrorTol = 1e-13;

// Inverse dynamics of the paper model: wrenches up to ~1e5 N and N m, two recursions that sum
// the same terms in a different order; relative to the largest entry.
constexpr double kInverseDynamicsRelTol = 1e-11;

// Central differences with h = 1e-6 of O(1)-O(10) reference twists: truncation ~|ν⃛| h² and
// rounding ~eps·10/h ~ 2e-9.
constexpr double kFdTol = 1e-7;
constexpr double kFdStep = 1e-6;

// Hand-worked values of Eq. (11): one rotation and one product of O(1) numbers.
constexpr double kKnownValueTol = 1e-14;

/// Random body with water terms (added mass, damping), valid for ChainModel.
BodyParameters random_body(std::mt19937& rng, const std::string& name) {
  std::uniform_real_distribution<double> mass(0.5, 10.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  BodyParameters b;
  b.name = name;
  b.mass = mass(rng);
  b.r_G = test::random_vector3(rng, -0.3, 0.3);
  b.I_G = test::random_spd3(rng, 0.05, 1.0) * b.mass;
  b.volume = b.mass / 1000.0 * (0.5 + unit(rng));
  b.r_B = test::random_vector3(rng, -0.3, 0.3);
  b.M_A = test::random_spd6(rng, 0.01, 0.5) * b.mass;
  b.damping.D_lin = test::random_spd6(rng, 0.1, 5.0);
  b.damping.D_quad = test::random_vector6(rng, 0.0, 3.0);
  b.damping.drag_norm = 2.0 * unit(rng);
  b.damping.r_D = test::random_vector3(rng, -0.3, 0.3);
  return b;
}

/// n links with random standard-DH rows (about a third prismatic), joint friction, a random
/// mount and tool, and a random current.
ChainParameters random_chain(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> length(-0.8, 0.8);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  ChainParameters p;
  p.name = "random_" + std::to_string(n);
  p.environment.current_W = test::random_vector3(rng, -0.5, 0.5);
  p.vehicle = random_body(rng, "vehicle");
  p.mount.R = test::random_rotation(rng);
  p.mount.r = test::random_vector3(rng);
  for (int i = 0; i < n; ++i) {
    JointParameters j;
    j.type = unit(rng) < 0.35 ? JointType::Prismatic : JointType::Revolute;
    j.a = length(rng);
    j.alpha = angle(rng);
    j.d = length(rng);
    j.theta = angle(rng);
    j.friction = 2.0 * unit(rng);
    p.joints.push_back(j);
    p.links.push_back(random_body(rng, "link" + std::to_string(i + 1)));
  }
  p.tool.R = test::random_rotation(rng);
  p.tool.r = test::random_vector3(rng, -0.5, 0.5);
  return p;
}

/// Random gains (K_v, K_θ SPD), random estimates, no saturation, feed-forward off.
ControllerConfig random_config(std::mt19937& rng, const ChainModel& model) {
  std::uniform_real_distribution<double> gain(0.2, 2.0);
  const int n = model.n_links();
  ControllerConfig c;
  c.lambda_p0 = gain(rng);
  c.lambda_o0 = gain(rng);
  c.lambda = VectorX(n);
  for (int i = 0; i < n; ++i) c.lambda[i] = gain(rng);
  for (int i = 0; i <= n; ++i) {
    BodyGains g;
    g.K_v = test::random_spd6(rng, 1.0, 100.0);
    g.K_theta = test::random_spd<9>(rng, 0.5, 2.0);
    c.bodies.push_back(g);
    c.theta_hat0.push_back(test::random_vector(rng, 9, -10.0, 10.0));
  }
  return c;
}

/// A random state: position within 5 m, any attitude, joints within ±π (rad or m).
State random_state(std::mt19937& rng, const ChainModel& model) {
  const int n = model.n_links();
  State x(n);
  x.p0_W = test::random_vector3(rng, -5.0, 5.0);
  x.Q0 = quat_to_wxyz(test::random_unit_quaternion(rng));
  x.nu0 = test::random_vector6(rng);
  x.q = test::random_vector(rng, n, -kPi, kPi);
  x.qdot = test::random_vector(rng, n);
  return x;
}

/// A random desired motion of the same kind.
Desired random_desired(std::mt19937& rng, const ChainModel& model) {
  const int n = model.n_links();
  Desired d(n);
  d.p0_W = test::random_vector3(rng, -5.0, 5.0);
  d.Q0 = quat_to_wxyz(test::random_unit_quaternion(rng));
  d.nu0 = test::random_vector6(rng);
  d.nu0_dot = test::random_vector6(rng);
  d.q = test::random_vector(rng, n, -kPi, kPi);
  d.qdot = test::random_vector(rng, n);
  d.qddot = test::random_vector(rng, n);
  return d;
}

/// The state that is exactly on the desired motion: same pose, ν₀ = ν_d,0, q̇ = q̇_d.
State state_on(const Desired& d) {
  State x(static_cast<int>(d.q.size()));
  x.p0_W = d.p0_W;
  x.Q0 = d.Q0;
  x.nu0 = d.nu0;
  x.q = d.q;
  x.qdot = d.qdot;
  return x;
}

/// Jacobian of body i, ν_i = J_i ζ (6 × (6+n)), from the forward-kinematics poses: the vehicle
/// columns transport ν₀ from frame 0 to frame i, column 5+j is joint j's axis seen from frame i
/// (j ≤ i), as jacobian() does for the end effector.
MatrixX body_jacobian(const ChainModel& model, const ChainData& data, int i) {
  MatrixX J = MatrixX::Zero(6, model.nv());
  J.leftCols<6>() = twist_transport_matrix(data.T_W[0].inverse() * data.T_W[i]);
  for (int j = 1; j <= i; ++j)
    J.col(5 + j) = transport_twist(data.T_W[j].inverse() * data.T_W[i], model.joint_axis(j));
  return J;
}

VectorX zeta_of(const State& x) {
  VectorX zeta(6 + x.qdot.size());
  zeta << x.nu0, x.qdot;
  return zeta;
}

VectorX generalized_force(const AdaptiveController& c) {
  VectorX h(6 + c.tau().size());
  h << c.h0(), c.tau();
  return h;
}

/// ChainModel of sample k: the paper model for the first `n_paper` samples, then random chains
/// of 1..12 links.
ChainParameters sample_chain(std::mt19937& rng, int k, int n_paper) {
  return k < n_paper ? paper_parameters() : random_chain(rng, 1 + k % 12);
}

TEST(AdaptiveController, Eq15Eq17Eq18EqualTheJacobianTransposeSum) {
  // The backward recursion h_c,i = h_r,i + U_{i+1} h_c,i+1 (15) with τ_i = z_{i-1}^iᵀ h_c,i (17)
  // and h_c,0 (18) is the kinetostatic dual (9) of ν_i = J_i ζ applied to every body:
  // [h₀; τ] = Σ_i J_iᵀ h_r,i. Feed-forward off (it adds friction outside the sum), no saturation.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 60; ++k) {
    const ChainModel model(sample_chain(rng, k, 20));
    ControllerConfig cfg = k < 20 ? paper_controller_config(model) : random_config(rng, model);
    cfg.feedforward = false;
    AdaptiveController ctrl(model, cfg);
    const State x = random_state(rng, model);
    const Desired d = random_desired(rng, model);
    ctrl.compute(x, d);
    ASSERT_FALSE(ctrl.saturated()) << "sample " << k;

    ChainData data(model);
    forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
    forward_velocity(model, data, x.nu0, x.qdot);
    const VectorX zeta = zeta_of(x);
    VectorX sum = VectorX::Zero(model.nv());
    double scale = 1.0;
    for (int i = 0; i < model.n_bodies(); ++i) {
      const MatrixX J = body_jacobian(model, data, i);
      // the oracle's own check: J_i is the Jacobian of body i
      ASSERT_MATRIX_NEAR(J * zeta, data.nu[i], kTwistTol) << "sample " << k << " body " << i;
      sum.noalias() += J.transpose() * ctrl.h_r()[i];
      scale = std::max(scale, ctrl.h_r()[i].cwiseAbs().maxCoeff());
    }
    EXPECT_MATRIX_NEAR(generalized_force(ctrl), sum, kDualityRelTol * scale) << "sample " << k;
    // h_c,0 is the whole recursion's result, Eq. (18)
    EXPECT_MATRIX_NEAR(ctrl.h0(), ctrl.h_c()[0], 0.0) << "sample " << k;
  }
}

TEST(AdaptiveController, Eq11VehicleErrorKnownValues) {
  // e₀ = [R₀ᵀ p̃₀; ε̃₀] (11). Vehicle yawed by 90°, desired position 1 m north (inertial x) of it:
  // in the body frame that is 1 m to port, [0, −1, 0]. Desired attitude a further rotation by
  // 0.6 rad about the body x axis: Q̃ = Q₀⁻¹ ⊗ Q_d = {cos 0.3, sin 0.3 e_x}.
  const ChainModel model(paper_parameters());
  AdaptiveController ctrl(model, paper_controller_config(model));
  State x(6);
  x.Q0 = quat_from_axis_angle(Vector3::UnitZ(), kPi / 2);
  Desired d(6);
  d.p0_W = Vector3(1.0, 0.0, 0.0);
  d.Q0 = quat_multiply(x.Q0, quat_from_axis_angle(Vector3::UnitX(), 0.6));
  ctrl.compute(x, d);
  Vector6 expected;
  expected << 0.0, -1.0, 0.0, std::sin(0.3), 0.0, 0.0;
  EXPECT_MATRIX_NEAR(ctrl.e0(), expected, kKnownValueTol);
  // the short way round: Q_d and −Q_d are the same attitude and give the same error
  d.Q0 = -d.Q0;
  ctrl.compute(x, d);
  EXPECT_MATRIX_NEAR(ctrl.e0(), expected, kKnownValueTol);
}

TEST(AdaptiveController, Eq10Eq12ReferenceTwistsFollowTheTwistRecursion) {
  // ν_ref,0 = R̃ ν_d,0 + Λ₀ e₀ and q̇_ref,i = q̇_d,i + λ_i q̃_i (10); the link reference twists
  // are the twists (2) of the chain moving with (ν_ref,0, q̇_ref); s_i = ν_ref,i − ν_i and
  // s_q = q̇_ref − q̇ (12).
  std::mt19937 rng(test::kSeed + 1);
  for (int k = 0; k < 40; ++k) {
    const ChainModel model(sample_chain(rng, k, 10));
    const ControllerConfig cfg = random_config(rng, model);
    AdaptiveController ctrl(model, cfg);
    const State x = random_state(rng, model);
    const Desired d = random_desired(rng, model);
    ctrl.compute(x, d);

    const Matrix3 R0 = quat_to_rotation(x.Q0);
    const Matrix3 R_err = R0.transpose() * quat_to_rotation(d.Q0);
    Vector6 nu_ref0;
    nu_ref0.head<3>() = R_err * d.nu0.head<3>() + cfg.lambda_p0 * ctrl.e0().head<3>();
    nu_ref0.tail<3>() = R_err * d.nu0.tail<3>() + cfg.lambda_o0 * ctrl.e0().tail<3>();
    const VectorX qdot_ref = d.qdot + cfg.lambda.cwiseProduct(d.q - x.q);  // Eq. (10), joint part
    ChainData data(model);
    forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
    std::vector<Vector6> nu_ref(model.n_bodies());
    forward_velocity(model, data, nu_ref0, qdot_ref);
    nu_ref = data.nu;
    forward_velocity(model, data, x.nu0, x.qdot);
    for (int i = 0; i < model.n_bodies(); ++i) {
      EXPECT_MATRIX_NEAR(ctrl.nu_ref()[i], nu_ref[i], 1e-12) << "sample " << k << " body " << i;
      EXPECT_MATRIX_NEAR(ctrl.s()[i], nu_ref[i] - data.nu[i], 1e-12)
          << "sample " << k << " body " << i;
    }
    EXPECT_MATRIX_NEAR(ctrl.s_q(), qdot_ref - x.qdot, 1e-13) << "sample " << k;
  }
}

TEST(AdaptiveController, Eq13FeedforwardOnTheDesiredMotionIsTheInverseDynamics) {
  // On the desired motion (s = 0, so ν_ref = ν and ν̇_ref,0 = ν̇_d,0, q̈_ref = q̈_d), with the
  // plant's model, the current, and θ̂ the true restoring parameters, Eq. (13) with the nominal
  // feed-forward is each body's inverse dynamics M ν̇ + b(ν, R), and (15), (17), (18) with the
  // joint friction are the Newton-Euler inverse dynamics of the system at (ν̇_d,0, q̈_d).
  std::mt19937 rng(test::kSeed + 2);
  for (int k = 0; k < 40; ++k) {
    const ChainModel model(sample_chain(rng, k, 10));
    ControllerConfig cfg = random_config(rng, model);
    cfg.feedforward = true;
    cfg.theta_hat0 = true_restoring_parameters(model);
    AdaptiveController ctrl(model, cfg);
    const Desired d = random_desired(rng, model);
    const State x = state_on(d);
    ctrl.compute(x, d);

    ChainData data(model);
    const VectorX& h_id = inverse_dynamics(model, data, x, d.nu0_dot, d.qddot);
    const double scale = std::max(1.0, h_id.cwiseAbs().maxCoeff());
    EXPECT_MATRIX_NEAR(generalized_force(ctrl), h_id, kInverseDynamicsRelTol * scale)
        << "sample " << k;
    for (int i = 0; i < model.n_bodies(); ++i) {
      const Vector6 body_id =
          model.body(i).M * data.nu_dot[i] +
          model.body(i).bias(data.nu[i], data.T_W[i].R, model.environment().current_W);
      EXPECT_MATRIX_NEAR(ctrl.h_r()[i], body_id, kInverseDynamicsRelTol * scale)
          << "sample " << k << " body " << i;
    }
  }
}

TEST(AdaptiveController, Eq10FeedforwardReferenceAccelerationsMatchFiniteDifferences) {
  // The feed-forward needs ν̇_ref,i, the time derivative of the body-frame coordinates of the
  // reference twists of Eq. (10) along the actual motion. It depends on the actual velocities
  // (not the accelerations), so the central difference of ν_ref along any smooth path through
  // the state with that velocity must match it:
  //   actual: p₀ + t R₀ v₀, Q₀ ⊗ exp(t ω₀), q + t q̇;
  //   desired: p_d + t R_d v_d, Q_d ⊗ exp(t ω_d + ½ t² ω̇_d), ν_d + t ν̇_d, q_d + t q̇_d + ½ t² q̈_d.
  std::mt19937 rng(test::kSeed + 3);
  for (int k = 0; k < 40; ++k) {
    const ChainModel model(sample_chain(rng, k, 10));
    ControllerConfig cfg = random_config(rng, model);
    cfg.feedforward = true;
    AdaptiveController ctrl(model, cfg);
    const State x = random_state(rng, model);
    Desired d = random_desired(rng, model);
    // keep the attitude error moderate so that η̃ keeps its sign on the path
    d.Q0 = quat_multiply(x.Q0, quat_exp(test::random_vector3(rng, -0.8, 0.8)));

    const auto at = [&](double t, State& xt, Desired& dt_) {
      xt = x;
      xt.p0_W = x.p0_W + t * (quat_to_rotation(x.Q0) * x.nu0.head<3>());
      xt.Q0 = quat_multiply(x.Q0, quat_exp(t * x.nu0.tail<3>()));
      xt.q = x.q + t * x.qdot;
      dt_ = d;
      dt_.p0_W = d.p0_W + t * (quat_to_rotation(d.Q0) * d.nu0.head<3>());
      dt_.Q0 =
          quat_multiply(d.Q0, quat_exp(t * d.nu0.tail<3>() + 0.5 * t * t * d.nu0_dot.tail<3>()));
      dt_.nu0 = d.nu0 + t * d.nu0_dot;
      dt_.q = d.q + t * d.qdot + 0.5 * t * t * d.qddot;
      dt_.qdot = d.qdot + t * d.qddot;
    };
    State xp, xm;
    Desired dp, dm;
    at(kFdStep, xp, dp);
    at(-kFdStep, xm, dm);
    ctrl.compute(xp, dp);
    const std::vector<Vector6> nu_p = ctrl.nu_ref();
    ctrl.compute(xm, dm);
    const std::vector<Vector6> nu_m = ctrl.nu_ref();
    ctrl.compute(x, d);
    for (int i = 0; i < model.n_bodies(); ++i) {
      const Vector6 fd = (nu_p[i] - nu_m[i]) / (2.0 * kFdStep);
      EXPECT_MATRIX_NEAR(ctrl.nu_ref_dot()[i], fd, kFdTol) << "sample " << k << " body " << i;
    }
  }
}

TEST(AdaptiveController, Eq16EstimatesStopMovingAtZeroError) {
  // On the desired motion with ν = ν_ref, s_i = 0 for every body, so θ̂̇ = K_θ⁻¹ Yᵀ s = 0 (16)
  // and Eq. (13) reduces to h_r = Y θ̂.
  std::mt19937 rng(test::kSeed + 4);
  for (int k = 0; k < 40; ++k) {
    const ChainModel model(sample_chain(rng, k, 10));
    AdaptiveController ctrl(model, random_config(rng, model));
    const Desired d = random_desired(rng, model);
    const State x = state_on(d);
    const MatrixX theta0 = ctrl.theta_hat();
    for (int step = 0; step < 10; ++step) ctrl.step(x, d, 0.01);
    for (int i = 0; i < model.n_bodies(); ++i) {
      EXPECT_MATRIX_NEAR(ctrl.s()[i], Vector6::Zero(), kZeroErrorTol)
          << "sample " << k << " body " << i;
      EXPECT_MATRIX_NEAR(ctrl.h_r()[i], regressor(ctrl.body_rotation(i)) * ctrl.body(i).theta_hat(),
                         1e-12 * (1.0 + ctrl.h_r()[i].norm()))
          << "sample " << k << " body " << i;
    }
    EXPECT_MATRIX_NEAR(ctrl.s_q(), VectorX::Zero(model.n_links()), kZeroErrorTol) << "sample " << k;
    // round-off only: 10 steps of 0.01 K_θ⁻¹ Yᵀ s with |s| ~ 1e-16
    EXPECT_MATRIX_NEAR(ctrl.theta_hat(), theta0, 1e-14) << "sample " << k;
  }
}

TEST(AdaptiveController, Eq16RateIsKThetaInverseTimesRegressorTransposeTimesS) {
  // θ̂(t + dt) = θ̂(t) + dt K_θ⁻¹ Y(R)ᵀ s (16), explicit Euler at the control rate, for every body
  // with adaptation on; a body with adapt = false keeps its estimate.
  std::mt19937 rng(test::kSeed + 5);
  const double dt = 1e-3;
  for (int k = 0; k < 40; ++k) {
    const ChainModel model(sample_chain(rng, k, 10));
    ControllerConfig cfg = random_config(rng, model);
    const int frozen = k % model.n_bodies();
    cfg.bodies[frozen].adapt = false;
    AdaptiveController ctrl(model, cfg);
    const State x = random_state(rng, model);
    const Desired d = random_desired(rng, model);
    ctrl.step(x, d, dt);
    for (int i = 0; i < model.n_bodies(); ++i) {
      const Vector9 grad = regressor(ctrl.body_rotation(i)).transpose() * ctrl.s()[i];
      const Vector9 rate = cfg.bodies[i].K_theta.llt().solve(grad);
      const Vector9 expected = i == frozen ? cfg.theta_hat0[i] : cfg.theta_hat0[i] + dt * rate;
      EXPECT_MATRIX_NEAR(ctrl.body(i).theta_hat(), expected, 1e-12 * (1.0 + rate.norm()))
          << "sample " << k << " body " << i;
    }
  }
}

TEST(AdaptiveController, Eq16ProjectionKeepsEstimatesWithinTheirBounds) {
  // The paper's case study with tight bounds: the restoring entries within ±2 % of their
  // (30 % wrong) initial values, the current entries within ±5 N or N m. Every step, every
  // estimate is inside its box, and the box is hit (the projection is exercised).
  Scenario cs = paper_scenario();
  for (std::size_t i = 0; i < cs.controller.bodies.size(); ++i) {
    const Vector9& th0 = cs.controller.theta_hat0[i];
    const Vector9 width = (0.02 * th0.cwiseAbs()).cwiseMax(Vector9::Constant(5.0));
    cs.controller.bodies[i].theta_min = th0 - width;
    cs.controller.bodies[i].theta_max = th0 + width;
  }
  ClosedLoop loop = make_closed_loop(cs);
  long at_bound = 0;
  for (int step = 0; step < 3000; ++step) {
    loop.step();
    const AdaptiveController& c = loop.controller();
    for (int i = 0; i < c.model().n_bodies(); ++i) {
      const Vector9& th = c.body(i).theta_hat();
      const BodyGains& g = c.body(i).gains();
      ASSERT_TRUE((th.array() >= g.theta_min.array()).all() &&
                  (th.array() <= g.theta_max.array()).all())
          << "step " << step << " body " << i << ": " << th.transpose();
      at_bound +=
          ((th.array() == g.theta_min.array()) || (th.array() == g.theta_max.array())).count();
    }
  }
  EXPECT_GT(at_bound, 0) << "the bounds were never reached: the test does not test";
}

TEST(AdaptiveController, SaturationClipsTheOutputsAndCanFreezeAdaptation) {
  // |h₀| ≤ h0_max and |τ| ≤ tau_max componentwise; the unsaturated outputs are kept; with
  // freeze_adaptation_when_saturated the estimates hold while an output is clipped.
  std::mt19937 rng(test::kSeed + 6);
  const ChainModel model(paper_parameters());
  for (const bool freeze : {false, true}) {
    ControllerConfig cfg = paper_controller_config(model);
    cfg.h0_max = Vector6::Constant(100.0);
    cfg.tau_max = VectorX::Constant(6, 10.0);
    cfg.freeze_adaptation_when_saturated = freeze;
    AdaptiveController ctrl(model, cfg);
    const State x = random_state(rng, model);
    const Desired d = random_desired(rng, model);
    const MatrixX theta0 = ctrl.theta_hat();
    ctrl.step(x, d, 1e-3);
    ASSERT_TRUE(ctrl.saturated()) << "freeze " << freeze;
    EXPECT_MATRIX_NEAR(ctrl.h0(), ctrl.h0_unsaturated().cwiseMax(-100.0).cwiseMin(100.0), 0.0)
        << "freeze " << freeze;
    EXPECT_MATRIX_NEAR(ctrl.tau(), ctrl.tau_unsaturated().cwiseMax(-10.0).cwiseMin(10.0), 0.0)
        << "freeze " << freeze;
    EXPECT_MATRIX_NEAR(ctrl.h0_unsaturated(), ctrl.h_c()[0], 0.0) << "freeze " << freeze;
    if (freeze) {
      EXPECT_MATRIX_NEAR(ctrl.theta_hat(), theta0, 0.0);
    } else {
      EXPECT_GT((ctrl.theta_hat() - theta0).norm(), 0.0);
    }
  }
}

TEST(AdaptiveController, Eq16LimitedVehicleDofsFreezeOrSlowTheirRegressorRowsOnly) {
  // The allocator reports some of h₀'s degrees of freedom limited: the vehicle's update (16)
  // drops (freeze) or scales (slow) the rows of its regressor (14) of those DOFs only, and the
  // links' updates are those of an unmarked step. Hand computation of one update: the sum over
  // the rows k of Y₀ written out with regressor()'s matrix, weights 1 / 0 / the scale.
  std::mt19937 rng(test::kSeed + 11);
  const ChainModel model(paper_parameters());
  const double dt = 1e-3;
  int cases = 0;
  for (const std::uint8_t mask : {0x04, 0x21, 0x3f, 0x12}) {
    for (const double scale : {0.0, 0.1, 1.0}) {
      for (const bool freeze : {false, true}) {
        ControllerConfig cfg = paper_controller_config(model);
        for (BodyGains& g : cfg.bodies)  // a non-uniform K_θ, so that each row's weight shows
          g.K_theta = Vector9(test::random_vector(rng, 9, 0.5, 2.0)).asDiagonal();
        cfg.freeze_adaptation_when_saturated = freeze;
        cfg.adaptation_scale_when_saturated = scale;
        AdaptiveController marked(model, cfg), plain(model, cfg);
        const State x = random_state(rng, model);
        const Desired d = random_desired(rng, model);
        marked.compute(x, d);
        plain.compute(x, d);
        ASSERT_FALSE(marked.saturated());
        marked.mark_vehicle_dofs_limited(mask);
        EXPECT_EQ(marked.vehicle_dofs_limited(), mask);
        const Vector9 th0 = marked.body(0).theta_hat();
        const Vector6 s0 = marked.s()[0];
        const Matrix69 Y = regressor(marked.body_rotation(0));
        marked.adapt(dt);
        plain.adapt(dt);
        const double w = freeze ? 0.0 : scale;
        Vector9 g = Vector9::Zero();
        for (int k = 0; k < 6; ++k)
          g += (((mask >> k) & 1) ? w : 1.0) * Y.row(k).transpose() * s0[k];
        Vector9 expected = th0;
        for (int j = 0; j < 9; ++j) expected[j] += dt * g[j] / cfg.bodies[0].K_theta(j, j);
        EXPECT_MATRIX_NEAR(marked.body(0).theta_hat(), expected,
                           1e-14 * (1.0 + expected.cwiseAbs().maxCoeff()))
            << "mask " << int(mask) << " scale " << scale << " freeze " << freeze;
        for (int i = 1; i < model.n_bodies(); ++i)
          EXPECT_MATRIX_NEAR(marked.body(i).theta_hat(), plain.body(i).theta_hat(), 0.0) << i;
        // a limited row does change the update (unless its weight is 1)
        if (w != 1.0) {
          EXPECT_GT((marked.body(0).theta_hat() - plain.body(0).theta_hat()).norm(), 0.0);
        }
        // compute() clears the mark
        marked.compute(x, d);
        EXPECT_EQ(marked.vehicle_dofs_limited(), 0);
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 24);
}

TEST(AdaptiveController, Eq13OneBodyControllerServesTheVehicleAndEveryLink) {
  // Modularity: every body's required wrench is BodyController::required_wrench with that
  // body's gains, estimate, orientation and s; the same code, bit for bit, for the vehicle and
  // the links. Two BodyControllers with identical gains and inputs give identical outputs.
  std::mt19937 rng(test::kSeed + 7);
  for (int k = 0; k < 20; ++k) {
    const ChainModel model(sample_chain(rng, k, 5));
    const ControllerConfig cfg = random_config(rng, model);
    AdaptiveController ctrl(model, cfg);
    ctrl.step(random_state(rng, model), random_desired(rng, model), 1e-3);
    for (int i = 0; i < model.n_bodies(); ++i) {
      const BodyController alone(cfg.bodies[i], cfg.theta_hat0[i]);
      EXPECT_MATRIX_NEAR(ctrl.h_r()[i], alone.required_wrench(ctrl.body_rotation(i), ctrl.s()[i]),
                         0.0)
          << "sample " << k << " body " << i;
    }
  }
  const BodyGains g{test::random_spd6(rng, 1.0, 10.0), test::random_spd<9>(rng, 0.5, 2.0), true,
                    Vector9::Constant(-50.0), Vector9::Constant(50.0)};
  const Vector9 th0 = test::random_vector(rng, 9, -10.0, 10.0);
  BodyController a(g, th0), b(g, th0);
  for (int k = 0; k < 100; ++k) {
    const Matrix3 R = test::random_rotation(rng);
    const Vector6 s = test::random_vector6(rng, -5.0, 5.0);
    EXPECT_MATRIX_NEAR(a.required_wrench(R, s), b.required_wrench(R, s), 0.0) << "sample " << k;
    a.update(R, s, 0.01);
    b.update(R, s, 0.01);
    EXPECT_MATRIX_NEAR(a.theta_hat(), b.theta_hat(), 0.0) << "sample " << k;
  }
}

TEST(AdaptiveController, ChangingOneBodysKvChangesOnlyWhatDependsOnIt) {
  // K_v,j enters only h_r,j (13). Hence h_r,i and h_c,i for i ≠ j and i > j are unchanged,
  // h_c,i for i ≤ j and h₀ change, τ_i (17) is unchanged for i > j; the errors s and the
  // update (16) do not depend on K_v at all.
  std::mt19937 rng(test::kSeed + 8);
  for (int k = 0; k < 20; ++k) {
    const ChainModel model(sample_chain(rng, k, 7));
    const int n = model.n_links();
    const int j = k % model.n_bodies();
    const ControllerConfig cfg = random_config(rng, model);
    ControllerConfig cfg2 = cfg;
    cfg2.bodies[j].K_v *= 3.0;
    AdaptiveController c1(model, cfg), c2(model, cfg2);
    const State x = random_state(rng, model);
    const Desired d = random_desired(rng, model);
    c1.step(x, d, 1e-2);
    c2.step(x, d, 1e-2);
    const std::string where = "sample " + std::to_string(k) + " changed body " + std::to_string(j);
    for (int i = 0; i <= n; ++i) {
      EXPECT_MATRIX_NEAR(c1.s()[i], c2.s()[i], 0.0) << where << " body " << i;
      EXPECT_MATRIX_NEAR(c1.body(i).theta_hat(), c2.body(i).theta_hat(), 0.0)
          << where << " body " << i;
      if (i != j) {
        EXPECT_MATRIX_NEAR(c1.h_r()[i], c2.h_r()[i], 0.0) << where << " body " << i;
      }
      if (i > j) {
        EXPECT_MATRIX_NEAR(c1.h_c()[i], c2.h_c()[i], 0.0) << where << " body " << i;
        EXPECT_EQ(c1.tau()[i - 1], c2.tau()[i - 1]) << where << " joint " << i;
      } else {
        EXPECT_GT((c1.h_c()[i] - c2.h_c()[i]).norm(), 0.0) << where << " body " << i;
      }
    }
    // the change is exactly 2 K_v,j s_j, transported down to the vehicle
    EXPECT_MATRIX_NEAR(c2.h_r()[j] - c1.h_r()[j], 2.0 * cfg.bodies[j].K_v * c1.s()[j],
                       1e-12 * (1.0 + c2.h_r()[j].norm()))
        << where;
    EXPECT_GT((c1.h0() - c2.h0()).norm(), 0.0) << where;
  }
}

TEST(AdaptiveController, ConfigValidationNamesTheField) {
  const ChainModel model(paper_parameters());
  const ControllerConfig good = paper_controller_config(model);
  EXPECT_NO_THROW(good.validate(6));
  const auto with = [&](auto edit) {
    ControllerConfig c = good;
    edit(c);
    return c;
  };
  expect_rejects("lambda_p0",
                 [&] { with([](ControllerConfig& c) { c.lambda_p0 = 0.0; }).validate(6); });
  expect_rejects("lambda",
                 [&] { with([](ControllerConfig& c) { c.lambda.resize(5); }).validate(6); });
  expect_rejects("lambda[2]",
                 [&] { with([](ControllerConfig& c) { c.lambda[2] = -1.0; }).validate(6); });
  expect_rejects("bodies",
                 [&] { with([](ControllerConfig& c) { c.bodies.pop_back(); }).validate(6); });
  expect_rejects("theta_hat0",
                 [&] { with([](ControllerConfig& c) { c.theta_hat0.pop_back(); }).validate(6); });
  expect_rejects("bodies[3].K_v", [&] {
    with([](ControllerConfig& c) { c.bodies[3].K_v(2, 2) = -1.0; }).validate(6);
  });
  expect_rejects("bodies[0].K_theta", [&] {
    with([](ControllerConfig& c) { c.bodies[0].K_theta.setZero(); }).validate(6);
  });
  expect_rejects("bodies[1].theta_min", [&] {
    with([](ControllerConfig& c) {
      c.bodies[1].theta_min[4] = 1.0;
      c.bodies[1].theta_max[4] = 0.0;
    }).validate(6);
  });
  expect_rejects("theta_hat0[2]", [&] {
    with([](ControllerConfig& c) { c.theta_hat0[2][0] = std::nan(""); }).validate(6);
  });
  expect_rejects("h0_max",
                 [&] { with([](ControllerConfig& c) { c.h0_max[1] = 0.0; }).validate(6); });
  expect_rejects("tau_max",
                 [&] { with([](ControllerConfig& c) { c.tau_max.resize(3); }).validate(6); });
  // the constructor validates
  expect_rejects("lambda", [&] {
    const AdaptiveController c(model, with([](ControllerConfig& cc) { cc.lambda.resize(2); }));
  });
}

TEST(AdaptiveController, DesiredValidationNamesTheField) {
  Desired good(6);
  EXPECT_NO_THROW(validate_desired(6, good));
  Desired d = good;
  d.q.resize(5);
  expect_rejects("desired.q", [&] { validate_desired(6, d); });
  d = good;
  d.qddot[1] = std::numeric_limits<double>::infinity();
  expect_rejects("desired.qddot", [&] { validate_desired(6, d); });
  d = good;
  d.Q0 << 1.0, 0.1, 0.0, 0.0;
  expect_rejects("desired.Q0", [&] { validate_desired(6, d); });
  d = good;
  d.nu0_dot[3] = std::nan("");
  expect_rejects("desired.nu0_dot", [&] { validate_desired(6, d); });
}

}  // namespace
}  // namespace uvms::adaptive_controller_test
