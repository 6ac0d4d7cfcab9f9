// Tests of sim/closed_loop.hpp with the controller of Sec. 3 in the loop: station keeping at
// equilibrium (s = 0, nothing moves), the exact feed-forward tracking the paper's task to the
// order of the control period, the paper's case study (Sec. 4) converging with bounded
// estimates, attitude tracking through the Euler-angle singularities (pitch ±90°, a full yaw
// turn there) thanks to the quaternion error of Eq. (11), and the loop's own bookkeeping.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/expect.hpp"
#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/sim/simulator.hpp"
#include "uvms/spatial/quaternion.hpp"

namespace uvms::closed_loop_test {
namespace {

using test::expect_rejects;
using test::invalid_argument_message;
using test::sci;

constexpr double kPi = 3.14159265358979323846;

/// Largest row norm of a logged N × 3 error.
double max_row_norm(const MatrixXr& e, Eigen::Index from = 0, Eigen::Index to = -1) {
  if (to < 0) to = e.rows();
  double m = 0.0;
  for (Eigen::Index r = from; r < to; ++r) m = std::max(m, e.row(r).norm());
  return m;
}

/// The case study with the exact plant model in the controller (current and joint friction
/// included), the nominal feed-forward on, θ̂ = the true restoring parameters and adaptation
/// off. With the exact feed-forward the current's wrench is already in the feed-forward (it
/// uses the model's current), so the current entries of θ̂ are zero.
Scenario exact_feedforward_case(double dt) {
  Scenario cs = paper_scenario();
  cs.nominal = cs.plant;
  cs.controller.feedforward = true;
  cs.controller.theta_hat0 = true_restoring_parameters(ChainModel(cs.plant));
  for (BodyGains& g : cs.controller.bodies) g.adapt = false;
  cs.dt = dt;
  return cs;
}

TEST(ClosedLoop, Eq16StationKeepingAtEquilibriumStaysPut) {
  // No current, θ̂ = the true restoring parameters, the plant at rest and a reference that holds
  // the initial end-effector pose: Y θ̂ cancels g(R) on every body, s = 0, so the plant stays
  // at rest to round-off and θ̂ does not move (Eq. (16) with s = 0).
  Scenario cs = paper_scenario();
  cs.plant.environment.current_W.setZero();
  cs.nominal = cs.plant;
  const ChainModel model(cs.plant);
  cs.controller.theta_hat0 = true_restoring_parameters(model);
  const WaypointTrajectory full = scenario_trajectory(cs);
  const WaypointTrajectory hold({full.waypoints().front()}, {});
  ClosedLoop loop(model, AdaptiveController(model, cs.controller), InverseKinematics(model, cs.ik),
                  hold, cs.dt);
  loop.reset(cs.initial);
  CycleLog log;
  loop.run(2000, log, 10);
  const MatrixXr theta_hat = log.matrix("theta_hat"), e_p = log.matrix("e_p");
  // forces of ~1e4 N cancel to ~1e-11 N: displacements of ~1e-15 m after 2 s
  constexpr double kStillTol = 1e-10;
  const State& x = loop.simulator().state();
  EXPECT_MATRIX_NEAR(x.p0_W, cs.initial.p0_W, kStillTol);
  EXPECT_MATRIX_NEAR(x.Q0, cs.initial.Q0, kStillTol);
  EXPECT_MATRIX_NEAR(x.nu0, Vector6::Zero(), kStillTol);
  EXPECT_MATRIX_NEAR(x.q, cs.initial.q, kStillTol);
  EXPECT_MATRIX_NEAR(x.qdot, VectorX::Zero(6), kStillTol);
  VectorX theta0(kParamsPerBody * model.n_bodies());
  for (int i = 0; i < model.n_bodies(); ++i)
    theta0.segment<kParamsPerBody>(kParamsPerBody * i) = cs.controller.theta_hat0[i];
  ASSERT_EQ(log.size(), 200);
  for (Eigen::Index r = 0; r < log.size(); ++r) {
    EXPECT_MATRIX_NEAR(theta_hat.row(r).transpose(), theta0, 1e-9) << "row " << r;
    EXPECT_LT(e_p.row(r).norm(), kStillTol) << "row " << r;
  }
}

TEST(ClosedLoop, Eq13ExactFeedforwardTracksToTheOrderOfTheControlPeriod) {
  // The exact model in the feed-forward, zero initial error (the plant starts where the IK
  // starts, at rest on the reference): in continuous time the tracking would be exact. The
  // remaining end-effector error comes from the zero-order hold of [h₀; τ] over each control
  // period (the plant's RK4 error is O(dt⁴), the CLIK's O(dt²)): first order in dt. Measured on
  // the first 4 s travel: 1.23e-5 m at 2 ms and 6.17e-6 m at 1 ms (ratio 2.00), against
  // 4.9e-2 m without the feed-forward.
  constexpr double kErrorPerStep = 0.02;  // bound on max |e_p| / dt [m/s], 3x the measured value
  constexpr double kOrientationErrorPerStep = 0.005;  // [rad/s], 3x the measured 1.65e-3
  // first order gives 2; the threshold leaves room for higher-order terms but rejects any
  // order below ~0.7 (an O(1) error, e.g. a wrong ν̇_ref, gives a ratio near 1)
  constexpr double kMinRatio = 1.6;
  double e_max[2];
  int j = 0;
  for (const double dt : {2e-3, 1e-3}) {
    const Scenario cs = exact_feedforward_case(dt);
    ClosedLoop loop = make_closed_loop(cs);
    CycleLog log;
    loop.run(static_cast<Eigen::Index>(std::lround(4.0 / dt)), log);
    e_max[j] = max_row_norm(log.matrix("e_p"));
    EXPECT_LT(e_max[j], kErrorPerStep * dt) << "dt " << dt;
    EXPECT_LT(max_row_norm(log.matrix("e_o")), kOrientationErrorPerStep * dt) << "dt " << dt;
    RecordProperty("max_e_p_dt_" + std::to_string(static_cast<int>(dt * 1e4)), sci(e_max[j]));
    ++j;
  }
  EXPECT_GT(e_max[0] / e_max[1], kMinRatio)
      << "max |e_p| " << e_max[0] << " at 2 ms, " << e_max[1] << " at 1 ms";
}

TEST(ClosedLoop, Sec4CaseStudyConvergesWithBoundedEstimates) {
  // The paper's case study (30 % wrong restoring estimates, unknown current, 30 s): every
  // estimate stays finite and within 10 |θ̂(0)| + 1e4 of zero, and the end-effector error at
  // the end of the final hold is well below its maximum during the motion (Figs. 1-2).
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  CycleLog log;
  const int log_every = 10;
  loop.run(static_cast<Eigen::Index>(std::lround(cs.duration / cs.dt)), log, log_every);
  ASSERT_GT(log.size(), 0);
  const MatrixXr theta_hat = log.matrix("theta_hat"), e_p = log.matrix("e_p");
  const std::vector<double> t_log = log.column<double>(0);
  VectorX theta0(theta_hat.cols());
  for (std::size_t i = 0; i < cs.controller.theta_hat0.size(); ++i)
    theta0.segment<kParamsPerBody>(kParamsPerBody * static_cast<Eigen::Index>(i)) =
        cs.controller.theta_hat0[i];
  const VectorX bound = 10.0 * theta0.cwiseAbs() + VectorX::Constant(theta0.size(), 1e4);
  for (Eigen::Index r = 0; r < log.size(); ++r) {
    const VectorX th = theta_hat.row(r).transpose();
    ASSERT_TRUE(th.allFinite()) << "row " << r;
    ASSERT_TRUE((th.cwiseAbs().array() <= bound.array()).all())
        << "row " << r << " (t = " << t_log[static_cast<std::size_t>(r)] << "): " << th.transpose();
    ASSERT_TRUE(e_p.row(r).allFinite()) << "row " << r;
  }
  const auto row_at = [&](double t) {
    return static_cast<Eigen::Index>(std::lround(t / (cs.dt * log_every)));
  };
  // measured: 0.096 m at most during the motion, 0.064 m at the end of it (16 s), 0.026 m at
  // 30 s (and 0.009 m at 60 s): the estimates converge slowly, but the error decreases steadily
  // (row r: the state read at t = r·log_every·dt)
  const double e_motion = max_row_norm(e_p, 0, row_at(16.0));
  const double e_end_of_motion = e_p.row(row_at(16.0)).norm();
  const double e_final = max_row_norm(e_p, row_at(28.0), log.size());
  RecordProperty("max_e_p_motion", sci(e_motion));
  RecordProperty("max_e_p_last_2s", sci(e_final));
  EXPECT_LT(e_final, 0.5 * e_motion) << "motion " << e_motion << ", last 2 s " << e_final;
  EXPECT_LT(e_final, 0.6 * e_end_of_motion)
      << "end of motion " << e_end_of_motion << ", last 2 s " << e_final;
  for (double t = 18.0; t <= 30.0; t += 2.0) {  // monotone over the hold, sampled every 2 s
    EXPECT_LT(e_p.row(row_at(t)).norm(), e_p.row(row_at(t - 2.0)).norm()) << "t " << t;
  }
}

/// A desired attitude motion of the vehicle alone (position held at the origin, joints held).
struct AttitudeMotion {
  Vector4 Q;          ///< Q_d,0
  Vector3 omega;      ///< ω_d,0 in the desired frame
  Vector3 omega_dot;  ///< its derivative in the desired frame
};

/// A rotation rate ramped up by the quintic law over T_ramp, then constant at `rate`: the
/// angle travelled, the rate and its derivative. ∫₀ᵗ s(τ/T) dτ = T (2.5 u⁴ − 3 u⁵ + u⁶), u = t/T,
/// and t − T/2 after the ramp.
struct Ramp {
  double angle, rate, accel;
};
Ramp ramp(double t, double rate, double T_ramp) {
  const QuinticLaw s = quintic(t, T_ramp);
  double integral;
  if (t >= T_ramp) {
    integral = t - 0.5 * T_ramp;
  } else {
    const double u = t / T_ramp;
    integral = T_ramp * u * u * u * u * (2.5 - 3.0 * u + u * u);
  }
  return {rate * integral, rate * s.s, rate * s.s_dot};
}

/// Runs the vehicle-and-arm plant (paper model, no current) under the controller (paper gains,
/// θ̂ = the true restoring parameters, no adaptation, feed-forward off) along a desired
/// attitude motion, the joints held at the case study's q₀, from rest on the initial desired
/// attitude. Returns ‖ε̃‖ = ‖vec(Q₀⁻¹ ⊗ Q_d,0)‖ at every control period (t = k dt after step k).
template <typename MotionOfT>
std::vector<double> attitude_errors(const MotionOfT& motion, double duration, double dt) {
  ChainParameters p = paper_parameters();
  p.environment.current_W.setZero();
  const ChainModel model(p);
  ControllerConfig cfg = paper_controller_config(model);
  cfg.theta_hat0 = true_restoring_parameters(model);
  for (BodyGains& g : cfg.bodies) g.adapt = false;
  AdaptiveController ctrl(model, cfg);
  Simulator sim(model, dt);
  const Scenario cs = paper_scenario();
  State x = cs.initial;
  x.Q0 = motion(0.0).Q;
  sim.set_state(x);
  Desired d(model.n_links());
  d.q = cs.initial.q;
  std::vector<double> err;
  const auto steps = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k < steps; ++k) {
    const AttitudeMotion m = motion(k * dt);
    d.Q0 = m.Q;
    d.nu0.tail<3>() = m.omega;
    d.nu0_dot.tail<3>() = m.omega_dot;
    ctrl.step(sim.state(), d, dt);
    sim.step(ctrl.h0(), ctrl.tau());
    const AttitudeMotion next = motion((k + 1) * dt);
    err.push_back(quat_error(sim.state().Q0, next.Q).tail<3>().norm());
  }
  return err;
}

/// Largest value of err[k] over the samples k whose time (k + 1) dt satisfies `in`.
template <typename Pred>
double max_where(const std::vector<double>& err, double dt, const Pred& in) {
  double m = 0.0;
  for (std::size_t k = 0; k < err.size(); ++k)
    if (in((static_cast<double>(k) + 1.0) * dt)) m = std::max(m, err[k]);
  return m;
}

bool any_nan(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double e) { return std::isnan(e); });
}

// Attitude runs: control period 2 ms, the rate ramped up over 4 s then held at 0.3 rad/s.
// The body-frame closed loop does not depend on the attitude (Y θ̂ cancels gravity and
// buoyancy exactly, there is no current, and Eqs. (10)-(18) are written in body frames with the
// quaternion error (11)): two runs whose desired attitudes differ by a constant rotation
// C Q_d(t) have the same errors at the same times. Each comparison pairs a run through an
// Euler-angle singularity with such a run through non-singular (small) angles, over the same
// time window; the ratio of the maxima is 1 up to round-off, the threshold is the required one.
constexpr double kAttitudeDt = 2e-3;
constexpr double kRampTime = 4.0;
constexpr double kRate = 0.3;                   // [rad/s]
constexpr double kWindow = 20.0 * kPi / 180.0;  // ±20° around the angle of interest
constexpr double kMaxRatio = 1.5;
constexpr double kMaxAttitudeError = 0.5;  // no blow-up: measured ≤ 0.27 (ramp)

TEST(ClosedLoop, Eq11AttitudeErrorIsAsSmallThroughNinetyDegreesPitchAsThroughLevel) {
  // A constant-rate rotation about the body y axis, ν_d,0 = [0; 0, ω, 0], ν̇_d,0 from the ramp:
  // pitch θ(t) from −150° through −90°, 0° and +90° to +110°. The same motion offset by ∓90°,
  // Q_d = Ry(θ(t) ∓ 90°), passes level exactly when the first passes ±90°, where the
  // Euler-angle representation is singular but the quaternion error of Eq. (11) is not.
  const double angle0 = -150.0 * kPi / 180.0;
  const auto pitch = [&](double t) { return angle0 + ramp(t, kRate, kRampTime).angle; };
  const auto pitch_motion = [&](double offset) {
    return [&, offset](double t) {
      const Ramp r = ramp(t, kRate, kRampTime);
      return AttitudeMotion{quat_from_axis_angle(Vector3::UnitY(), angle0 + offset + r.angle),
                            r.rate * Vector3::UnitY(), r.accel * Vector3::UnitY()};
    };
  };
  const double duration = 0.5 * kRampTime + (110.0 * kPi / 180.0 - angle0) / kRate;
  const std::vector<double> e = attitude_errors(pitch_motion(0.0), duration, kAttitudeDt);
  ASSERT_FALSE(any_nan(e));
  EXPECT_LT(*std::max_element(e.begin(), e.end()), kMaxAttitudeError);
  for (const double target : {-kPi / 2, kPi / 2}) {
    // the comparison run is level when the first one is at `target`
    const std::vector<double> e_level =
        attitude_errors(pitch_motion(-target), duration, kAttitudeDt);
    ASSERT_FALSE(any_nan(e_level)) << "target " << target;
    const auto window = [&](double t) { return std::abs(pitch(t) - target) < kWindow; };
    const double singular = max_where(e, kAttitudeDt, window);
    const double level = max_where(e_level, kAttitudeDt, window);
    RecordProperty(target > 0 ? "e_plus90" : "e_minus90", sci(singular));
    RecordProperty(target > 0 ? "e_level_plus" : "e_level_minus", sci(level));
    ASSERT_GT(level, 0.0) << "target " << target << ": empty window";
    EXPECT_LT(singular / level, kMaxRatio)
        << "pitch " << target << ": " << singular << " vs level " << level;
  }
}

TEST(ClosedLoop, Eq11FullYawTurnAtNinetyDegreesPitchTracksLikeARollThroughLevel) {
  // Q_d(t) = Rz(ψ(t)) Ry(90°): a full 360° turn about the inertial z axis with the vehicle
  // pitched at 90°, where yaw and roll are the same Euler direction (gimbal lock), for the whole
  // turn. Since Ry(90°)ᵀ z = −x, Rz(ψ) Ry(90°) = Ry(90°) Rx(−ψ): the body-frame motion is a roll
  // at −ψ̇, ω_d = −ψ̇ e_x, ω̇_d = −ψ̈ e_x. The comparison run Q_d(t) = Rx(−ψ(t)) rolls the same way
  // from level (Euler pitch 0 throughout: never singular). Compared over the whole turn, and
  // over the window where the comparison run is within 20° of level.
  const Vector4 pitched = quat_from_axis_angle(Vector3::UnitY(), kPi / 2);
  const auto psi = [&](double t) { return ramp(t, kRate, kRampTime).angle; };
  const auto yaw_turn = [&](double t) {
    const Ramp r = ramp(t, kRate, kRampTime);
    return AttitudeMotion{quat_multiply(quat_from_axis_angle(Vector3::UnitZ(), r.angle), pitched),
                          -r.rate * Vector3::UnitX(), -r.accel * Vector3::UnitX()};
  };
  const auto roll = [&](double t) {
    const Ramp r = ramp(t, kRate, kRampTime);
    return AttitudeMotion{quat_from_axis_angle(Vector3::UnitX(), -r.angle),
                          -r.rate * Vector3::UnitX(), -r.accel * Vector3::UnitX()};
  };
  // the motion is consistent: Q̇_d = ½ Q_d ⊗ {0, ω_d} (central difference, h = 1e-6)
  for (const double t : {1.0, 3.0, 10.0}) {
    const double h = 1e-6;
    const Vector4 Q_dot = (yaw_turn(t + h).Q - yaw_turn(t - h).Q) / (2.0 * h);
    EXPECT_MATRIX_NEAR(Q_dot, quat_derivative(yaw_turn(t).Q, yaw_turn(t).omega), 1e-8) << "t " << t;
  }
  // the turn: 360° after the ramp, ψ from ψ(T_ramp) to ψ(T_ramp) + 2π
  const double duration = kRampTime + 2.0 * kPi / kRate;
  const std::vector<double> e_turn = attitude_errors(yaw_turn, duration, kAttitudeDt);
  const std::vector<double> e_roll = attitude_errors(roll, duration, kAttitudeDt);
  ASSERT_FALSE(any_nan(e_turn));
  ASSERT_FALSE(any_nan(e_roll));
  EXPECT_LT(*std::max_element(e_turn.begin(), e_turn.end()), kMaxAttitudeError);
  const auto turn = [&](double t) { return t >= kRampTime; };
  const auto near_level = [&](double t) {
    return t >= kRampTime && std::abs(psi(t) - 2.0 * kPi) < kWindow;  // roll −ψ ≡ 0
  };
  const double turn_singular = max_where(e_turn, kAttitudeDt, turn);
  const double turn_regular = max_where(e_roll, kAttitudeDt, turn);
  const double level_singular = max_where(e_turn, kAttitudeDt, near_level);
  const double level_regular = max_where(e_roll, kAttitudeDt, near_level);
  RecordProperty("e_turn", sci(turn_singular));
  RecordProperty("e_roll", sci(turn_regular));
  ASSERT_GT(turn_regular, 0.0);
  ASSERT_GT(level_regular, 0.0) << "empty window";
  EXPECT_LT(turn_singular / turn_regular, kMaxRatio) << turn_singular << " vs " << turn_regular;
  EXPECT_LT(level_singular / level_regular, kMaxRatio) << level_singular << " vs " << level_regular;
}

TEST(ClosedLoop, LogRecordsTheRun) {
  // A row for periods 0, log_every, 2 log_every, ...: the state read at the start of the
  // period and its time; e_p = p_ref − p_e with the reference at that time and p_e, Q_e the
  // plant's end effector of that state; the last row's estimates are those after its update.
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  CycleLog log;
  loop.run(99, log, 7);  // periods 0, 7, ..., 98
  ASSERT_EQ(log.size(), 15);
  const std::vector<double> t = log.column<double>(0);
  const MatrixXr p_ref = log.matrix("p_ref"), Q_ref = log.matrix("Q_ref");
  const MatrixXr p_e = log.matrix("p_e"), Q_e = log.matrix("Q_e");
  const MatrixXr e_p = log.matrix("e_p"), e_o = log.matrix("e_o");
  const MatrixXr p0 = log.matrix("p0_W"), Q0 = log.matrix("Q0"), q = log.matrix("q");
  EXPECT_EQ(t[0], 0.0);
  EXPECT_NEAR(t[14], 98 * cs.dt, 1e-14);
  EXPECT_NEAR(loop.time(), 99 * cs.dt, 1e-14);
  const ChainModel plant(cs.plant);
  ChainData data(plant);
  for (Eigen::Index r = 0; r < log.size(); ++r) {
    EXPECT_NEAR(t[static_cast<std::size_t>(r)], 7.0 * static_cast<double>(r) * cs.dt, 1e-14);
    const PoseReference ref = loop.trajectory().evaluate(t[static_cast<std::size_t>(r)]);
    EXPECT_MATRIX_NEAR(p_ref.row(r).transpose(), ref.p, 0.0) << "row " << r;
    EXPECT_MATRIX_NEAR(Q_ref.row(r).transpose(), ref.Q, 0.0) << "row " << r;
    // independently: the tool frame of the logged state by the forward kinematics
    forward_kinematics(plant, data, p0.row(r).transpose(), Q0.row(r).transpose(),
                       q.row(r).transpose());
    const Transform& T = data.T_W[plant.n_links() + 1];
    EXPECT_MATRIX_NEAR(p_e.row(r).transpose(), T.r, 1e-12) << "row " << r;
    EXPECT_MATRIX_NEAR(quat_to_rotation(Q_e.row(r).transpose()), T.R, 1e-12) << "row " << r;
    EXPECT_NEAR(Q_e.row(r).norm(), 1.0, 1e-14) << "row " << r;
    EXPECT_MATRIX_NEAR(e_p.row(r), p_ref.row(r) - p_e.row(r), 0.0) << "row " << r;
    // e_o = ε of Q_e⁻¹ ⊗ Q_ref, written out
    const Vector4 qe = Q_e.row(r).transpose(), qd = Q_ref.row(r).transpose();
    const double eta = qe[0] * qd[0] + qe.tail<3>().dot(qd.tail<3>());
    const Vector3 eps =
        qe[0] * qd.tail<3>() - qd[0] * qe.tail<3>() - qe.tail<3>().cross(qd.tail<3>());
    EXPECT_MATRIX_NEAR(e_o.row(r).transpose(), eta < 0.0 ? Vector3(-eps) : eps, 1e-15)
        << "row " << r;
  }
  const MatrixX th = loop.controller().theta_hat();  // (n+1) × 9, one row per body
  const MatrixXr theta_hat = log.matrix("theta_hat");
  CycleLog every;  // the same run, every period: its rows 0, 7, ... are the decimated log's
  ClosedLoop again = make_closed_loop(cs);
  again.run(99, every);
  ASSERT_EQ(every.size(), 99);
  for (std::size_t c = 0; c < kCycleColumns.size(); ++c) {
    if (kCycleColumns[c].type != LogColumn::kFloat64 || log.width(c) == 0) continue;
    for (Eigen::Index r = 0; r < log.size(); ++r)
      for (int j = 0; j < log.width(c); ++j)
        ASSERT_EQ(log.at(c, r, j), every.at(c, 7 * r, j)) << kCycleColumns[c].name << " row " << r;
  }
  // the last row (period 98, the last one) holds θ̂ after its update: the controller's now
  for (Eigen::Index i = 0; i < th.rows(); ++i) {
    EXPECT_MATRIX_NEAR(theta_hat.block(14, kParamsPerBody * i, 1, kParamsPerBody), th.row(i), 0.0)
        << "body " << i;
  }
  // the state after the last period is no row: end_effector_error() gives its errors
  Vector3 ep_end, eo_end;
  loop.end_effector_error(ep_end, eo_end);
  const Pose pe = loop.end_effector_pose();
  EXPECT_MATRIX_NEAR(ep_end, loop.trajectory().evaluate(loop.time()).p - pe.p, 1e-15);
}

/// The end-effector tracking of state x on `plant` by the forward kinematics (1).
EndEffectorTracking tracked_by_forward_kinematics(const ChainModel& plant, const State& x,
                                                  const PoseReference& ref) {
  ChainData data(plant);
  EndEffectorTracking ee;
  ee.track(plant, data, x, ref);
  return ee;
}

void expect_same_tracking(const EndEffectorTracking& a, const EndEffectorTracking& b,
                          const std::string& what) {
  EXPECT_MATRIX_NEAR(a.p, b.p, 0.0) << what;
  EXPECT_MATRIX_NEAR(a.Q, b.Q, 0.0) << what;
  EXPECT_MATRIX_NEAR(a.e_p, b.e_p, 0.0) << what;
  EXPECT_MATRIX_NEAR(a.e_o, b.e_o, 0.0) << what;
}

TEST(ClosedLoop, EndEffectorOfTheStateReadReusesTheControllersJointTransforms) {
  // With the plant's kinematics in the controller (the case study: only the water and the
  // hydrodynamic estimates differ), the end effector of the state read is composed from the
  // controller's joint transforms of that state: bit for bit the forward kinematics (1) of it.
  // A state other than the controller's (changed after control(), or seen through sensor noise)
  // and a nominal model with other kinematics take the forward kinematics.
  const Scenario cs = paper_scenario();
  const ChainModel plant(cs.plant);
  ClosedLoop loop = make_closed_loop(cs);
  EXPECT_TRUE(loop.same_kinematics());
  for (int k = 0; k < 50; ++k) {
    const State x = loop.simulator().state();
    loop.control(x, loop.time());
    const EndEffectorTracking fk = tracked_by_forward_kinematics(plant, x, loop.reference());
    expect_same_tracking(loop.track_end_effector(x), fk, "period " + std::to_string(k));
    // the controller's own overload, called directly
    ChainData data(plant);
    EndEffectorTracking composed;
    composed.track(plant, data, x, loop.controller(), loop.reference());
    expect_same_tracking(composed, fk, "composed, period " + std::to_string(k));
    ASSERT_TRUE(loop.actuate(loop.h0_command(), loop.tau_command()).ok());
  }
  // a state the controller did not see: not its joint transforms
  {
    State x = loop.simulator().state();
    loop.control(x, loop.time());
    x.q[2] += 1e-3;
    const EndEffectorTracking fk = tracked_by_forward_kinematics(plant, x, loop.reference());
    expect_same_tracking(loop.track_end_effector(x), fk, "changed q");
    x.q[2] -= 1e-3;
    x.Q0 = quat_multiply(x.Q0, quat_exp(Vector3(1e-3, 0.0, 0.0)));
    expect_same_tracking(loop.track_end_effector(x),
                         tracked_by_forward_kinematics(plant, x, loop.reference()), "changed Q0");
  }
  // sensor noise: the controller sees another q than the state read
  {
    Scenario noisy = cs;
    noisy.faults.noise_q = VectorX::Constant(plant.n_links(), 1e-3);
    ClosedLoop nl = make_closed_loop(noisy);
    EXPECT_TRUE(nl.same_kinematics());
    for (int k = 0; k < 5; ++k) {
      const State x = nl.simulator().state();
      nl.control(x, nl.time());
      expect_same_tracking(nl.track_end_effector(x),
                           tracked_by_forward_kinematics(plant, x, nl.reference()),
                           "noisy, period " + std::to_string(k));
      ASSERT_TRUE(nl.actuate(nl.h0_command(), nl.tau_command()).ok());
    }
  }
  // other kinematics in the nominal model: each field counts
  const auto differs = [&](const std::function<void(ChainParameters&)>& change) {
    ChainParameters nominal = cs.nominal;
    change(nominal);
    return !ClosedLoop::same_kinematics(cs.plant, nominal);
  };
  EXPECT_TRUE(ClosedLoop::same_kinematics(cs.plant, cs.nominal));
  EXPECT_TRUE(differs([](ChainParameters& p) { p.joints[1].a += 1e-9; }));
  EXPECT_TRUE(differs([](ChainParameters& p) { p.joints[2].alpha += 1e-9; }));
  EXPECT_TRUE(differs([](ChainParameters& p) { p.joints[3].d += 1e-9; }));
  EXPECT_TRUE(differs([](ChainParameters& p) { p.joints[4].theta += 1e-9; }));
  EXPECT_TRUE(differs([](ChainParameters& p) { p.joints[5].type = JointType::Prismatic; }));
  EXPECT_TRUE(differs([](ChainParameters& p) { p.mount.r[0] += 1e-9; }));
  EXPECT_TRUE(differs([](ChainParameters& p) { p.tool.r[2] += 1e-9; }));
  EXPECT_FALSE(differs([](ChainParameters& p) { p.joints[0].friction += 1.0; }));  // dynamics
  {
    Scenario other = cs;
    other.nominal.joints[1].a += 1e-3;
    ClosedLoop ol = make_closed_loop(other);
    EXPECT_FALSE(ol.same_kinematics());
    const State x = ol.simulator().state();
    ol.control(x, ol.time());
    expect_same_tracking(ol.track_end_effector(x),
                         tracked_by_forward_kinematics(plant, x, ol.reference()),
                         "other kinematics");
  }
}

TEST(ClosedLoop, BadArgumentsAreRejectedNamingTheField) {
  const Scenario cs = paper_scenario();
  const ChainModel plant(cs.plant);
  const ChainModel nominal(cs.nominal);
  const AdaptiveController ctrl(nominal, cs.controller);
  const InverseKinematics ik(nominal, cs.ik);
  const WaypointTrajectory traj = scenario_trajectory(cs);
  expect_rejects("plant_substeps", [&] { const ClosedLoop l(plant, ctrl, ik, traj, 1e-3, 0); });
  expect_rejects("dt_control", [&] { const ClosedLoop l(plant, ctrl, ik, traj, 0.0); });
  const ChainModel short_plant(nps_auv2_chain_parameters(5));
  expect_rejects("controller", [&] { const ClosedLoop l(short_plant, ctrl, ik, traj, 1e-3); });
  ClosedLoop loop = make_closed_loop(cs);
  CycleLog log;
  expect_rejects("n_steps", [&] { loop.run(-1, log); });
  expect_rejects("log_every", [&] { loop.run(10, log, 0); });
}

}  // namespace
}  // namespace uvms::closed_loop_test
