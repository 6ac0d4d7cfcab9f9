// Tests of control/trajectory.hpp: the quintic time law, the paper's line task (Sec. 4) and pose
// waypoints with constant-axis rotations: boundary values, derivatives against finite
// differences, the angular velocity against the quaternion rate, the hold after the last
// waypoint, and the checks on bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/expect.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/spatial/quaternion.hpp"

namespace uvms::trajectory_test {
namespace {

using test::expect_rejects;
using test::invalid_argument_message;

// Central differences with h = 1e-6 on O(1)-O(10) signals whose third derivatives are at most
// ~500 (the quintic law on T = 0.5 s): truncation ≤ 500 h²/6 ~ 1e-10, rounding ~eps·10/h ~ 2e-9.
constexpr double kFdStep = 1e-6;
constexpr double kFdTol = 2e-8;

// Evaluations of polynomials and of exp/⊗ on O(1) values: a few ulps.
constexpr double kEvalTol = 1e-13;

/// Rotation angle of R_aᵀ R_b for two unit quaternions (independent of their signs), from
/// a⁻¹ ⊗ b = {cos(θ/2), sin(θ/2) n} by atan2, accurate near 0.
double rotation_distance(const Vector4& a, const Vector4& b) {
  const Vector4 e = quat_multiply(quat_conjugate(a), b);
  return 2.0 * std::atan2(e.tail<3>().norm(), std::abs(e[0]));
}

/// Inertial angular velocity from the quaternion rate: Q̇ = ½ {0, ω} ⊗ Q (ω in the inertial
/// frame) gives {0, ω} = 2 Q̇ ⊗ Q⁻¹ for a unit Q. Returns the 4-vector, whose scalar part must
/// vanish (the norm is preserved).
Vector4 omega_from_rate(const Vector4& Q, const Vector4& Q_dot) {
  return 2.0 * quat_multiply(Q_dot, quat_conjugate(Q));
}

/// Three waypoints with rotations of 1.2 rad and 2.5 rad about non-trivial axes.
WaypointTrajectory rotating_trajectory() {
  std::vector<Pose> wps(3);
  wps[0].p = Vector3(1.0, -2.0, 0.5);
  wps[0].Q = quat_from_axis_angle(Vector3(0.3, -1.0, 0.2), 0.4);
  wps[1].p = Vector3(1.5, -1.0, 0.0);
  wps[1].Q = quat_multiply(wps[0].Q, quat_from_axis_angle(Vector3(1.0, 0.5, -0.4), 1.2));
  wps[2].p = Vector3(0.2, -1.4, 0.9);
  wps[2].Q = quat_multiply(wps[1].Q, quat_from_axis_angle(Vector3(-0.2, 0.1, 1.0), 2.5));
  return WaypointTrajectory(wps, {1.5, 0.8});
}

TEST(Trajectory, QuinticLawKnownValues) {
  // s(τ) = 10τ³ − 15τ⁴ + 6τ⁵: s(0) = 0, s(1) = 1, ṡ = s̈ = 0 at both ends; at τ = ½, s = ½,
  // ṡ = 30 τ²(1 − τ)² / T = 15 / (8 T) and s̈ = 0 (the inflection).
  for (const double T : {0.5, 1.0, 4.0}) {
    const QuinticLaw a = quintic(0.0, T), b = quintic(T, T), m = quintic(0.5 * T, T);
    EXPECT_EQ(a.s, 0.0) << "T " << T;
    EXPECT_EQ(a.s_dot, 0.0) << "T " << T;
    EXPECT_EQ(a.s_ddot, 0.0) << "T " << T;
    EXPECT_EQ(b.s, 1.0) << "T " << T;
    EXPECT_EQ(b.s_dot, 0.0) << "T " << T;
    EXPECT_EQ(b.s_ddot, 0.0) << "T " << T;
    EXPECT_NEAR(m.s, 0.5, kEvalTol) << "T " << T;
    EXPECT_NEAR(m.s_dot, 15.0 / (8.0 * T), kEvalTol) << "T " << T;
    EXPECT_NEAR(m.s_ddot, 0.0, kEvalTol / (T * T)) << "T " << T;
    // just inside the ends the law is continuous with the clamped values
    const QuinticLaw a1 = quintic(1e-9 * T, T), b1 = quintic(T - 1e-9 * T, T);
    EXPECT_NEAR(a1.s, 0.0, 1e-20) << "T " << T;
    EXPECT_NEAR(b1.s, 1.0, 1e-15) << "T " << T;
    EXPECT_NEAR(b1.s_dot, 0.0, 1e-15) << "T " << T;
    // clamped outside [0, T]
    EXPECT_EQ(quintic(-1.0, T).s, 0.0) << "T " << T;
    EXPECT_EQ(quintic(2.0 * T, T).s, 1.0) << "T " << T;
    EXPECT_EQ(quintic(2.0 * T, T).s_dot, 0.0) << "T " << T;
  }
}

TEST(Trajectory, QuinticLawDerivativesMatchFiniteDifferences) {
  int k = 0;
  for (const double T : {0.5, 1.0, 4.0}) {
    for (int j = 1; j < 50; ++j, ++k) {
      const double t = T * j / 50.0;
      const QuinticLaw p = quintic(t + kFdStep, T), m = quintic(t - kFdStep, T), c = quintic(t, T);
      EXPECT_NEAR(c.s_dot, (p.s - m.s) / (2.0 * kFdStep), kFdTol) << "sample " << k;
      EXPECT_NEAR(c.s_ddot, (p.s_dot - m.s_dot) / (2.0 * kFdStep), kFdTol) << "sample " << k;
      EXPECT_GE(c.s_dot, 0.0) << "sample " << k;  // monotone
    }
  }
}

TEST(Trajectory, LineGoesOutAndBack) {
  // The paper's task: out, back, out, back (4 × 4 s) along the displacement, orientation
  // constant; at rest at every waypoint; at mid-travel ṗ = ±15/(8T) · displacement.
  Pose start;
  start.p = Vector3(1.2, -0.3, 2.1);
  start.Q = quat_from_axis_angle(Vector3(1.0, 2.0, -0.5), 0.9);
  const Vector3 disp(0.0, 0.35, 0.0);
  const double T = 4.0;
  const WaypointTrajectory traj = WaypointTrajectory::line(start, disp, 4, T);
  EXPECT_EQ(traj.duration(), 16.0);
  ASSERT_EQ(traj.waypoints().size(), 5u);
  for (int k = 0; k <= 4; ++k) {
    const PoseReference r = traj.evaluate(k * T);
    const Vector3 expected = k % 2 == 1 ? Vector3(start.p + disp) : start.p;
    EXPECT_MATRIX_NEAR(r.p, expected, kEvalTol) << "waypoint " << k;
    EXPECT_MATRIX_NEAR(r.v, Vector3::Zero(), kEvalTol) << "waypoint " << k;
    EXPECT_MATRIX_NEAR(r.a, Vector3::Zero(), kEvalTol) << "waypoint " << k;
  }
  for (int k = 0; k < 4; ++k) {
    const PoseReference r = traj.evaluate((k + 0.5) * T);
    const double sign = k % 2 == 0 ? 1.0 : -1.0;
    EXPECT_MATRIX_NEAR(r.p, Vector3(start.p + 0.5 * disp), kEvalTol) << "travel " << k;
    EXPECT_MATRIX_NEAR(r.v, Vector3(sign * 15.0 / (8.0 * T) * disp), kEvalTol) << "travel " << k;
  }
  for (int j = 0; j <= 200; ++j) {
    const PoseReference r = traj.evaluate(0.1 * j);
    EXPECT_MATRIX_NEAR(r.Q, start.Q, kEvalTol) << "sample " << j;
    EXPECT_MATRIX_NEAR(r.omega, Vector3::Zero(), 0.0) << "sample " << j;
    // the motion stays on the segment [start, start + disp]
    const double along = (r.p - start.p).dot(disp) / disp.squaredNorm();
    EXPECT_GE(along, -kEvalTol) << "sample " << j;
    EXPECT_LE(along, 1.0 + kEvalTol) << "sample " << j;
    EXPECT_NEAR((r.p - start.p - along * disp).norm(), 0.0, kEvalTol) << "sample " << j;
  }
  expect_rejects("n_travels", [&] { (void)WaypointTrajectory::line(start, disp, 0, T); });
}

TEST(Trajectory, WaypointPositionDerivativesMatchFiniteDifferences) {
  const WaypointTrajectory traj = rotating_trajectory();
  for (int k = 1; k < 230; ++k) {
    const double t = 0.01 * k;
    if (std::abs(t - 1.5) < 2.0 * kFdStep) continue;  // the segment switch: s̈ is only C⁰ there
    const PoseReference c = traj.evaluate(t), p = traj.evaluate(t + kFdStep),
                        m = traj.evaluate(t - kFdStep);
    EXPECT_MATRIX_NEAR(c.v, (p.p - m.p) / (2.0 * kFdStep), kFdTol) << "sample " << k;
    EXPECT_MATRIX_NEAR(c.a, (p.v - m.v) / (2.0 * kFdStep), kFdTol) << "sample " << k;
  }
}

TEST(Trajectory, WaypointRotationReachesTheWaypoints) {
  // Q = Q_k ⊗ exp(s φ_k) reaches the attitude of W_{k+1} at the end of segment k.
  const WaypointTrajectory traj = rotating_trajectory();
  const std::vector<Pose>& wps = traj.waypoints();
  const std::vector<double> ends = {0.0, 1.5, 2.3};
  for (std::size_t k = 0; k < wps.size(); ++k) {
    EXPECT_NEAR(rotation_distance(traj.evaluate(ends[k]).Q, wps[k].Q), 0.0, 1e-7)
        << "waypoint " << k;
    EXPECT_MATRIX_NEAR(traj.evaluate(ends[k]).p, wps[k].p, kEvalTol) << "waypoint " << k;
    if (k > 0) {  // approached from inside the segment (s = 1 − O(1e-27))
      const PoseReference r = traj.evaluate(ends[k] - 1e-9);
      EXPECT_NEAR(rotation_distance(r.Q, wps[k].Q), 0.0, 1e-7) << "waypoint " << k;
      EXPECT_NEAR(r.Q.norm(), 1.0, kEvalTol) << "waypoint " << k;
    }
  }
  // the rotation angle grows from 0 to the angle between the waypoints, the short way
  double prev = 0.0;
  for (int j = 1; j <= 100; ++j) {
    const double angle = rotation_distance(traj.evaluate(1.5 * j / 100.0).Q, wps[0].Q);
    EXPECT_GE(angle, prev - 1e-12) << "sample " << j;
    prev = angle;
  }
  EXPECT_NEAR(prev, 1.2, 1e-7);
}

TEST(Trajectory, WaypointAngularVelocityIsTheQuaternionRate) {
  // ω (inertial) from Q̇ = ½ {0, ω} ⊗ Q, i.e. {0, ω} = 2 Q̇ ⊗ Q⁻¹ with Q̇ by central differences;
  // and ω̇ against the central difference of ω.
  const WaypointTrajectory traj = rotating_trajectory();
  for (int k = 1; k < 230; ++k) {
    const double t = 0.01 * k;
    if (std::abs(t - 1.5) < 2.0 * kFdStep) continue;
    const PoseReference c = traj.evaluate(t), p = traj.evaluate(t + kFdStep),
                        m = traj.evaluate(t - kFdStep);
    const Vector4 Q_dot = (p.Q - m.Q) / (2.0 * kFdStep);
    const Vector4 w = omega_from_rate(c.Q, Q_dot);
    EXPECT_NEAR(w[0], 0.0, kFdTol) << "sample " << k;
    EXPECT_MATRIX_NEAR(c.omega, w.tail<3>(), kFdTol) << "sample " << k;
    EXPECT_MATRIX_NEAR(c.omega_dot, (p.omega - m.omega) / (2.0 * kFdStep), kFdTol)
        << "sample " << k;
  }
}

TEST(Trajectory, WaypointQuaternionSignDoesNotMatter) {
  // Q and −Q are the same attitude: a waypoint given with the other sign adds no rotation
  // (a naive interpolation would turn by 2π).
  Pose a, b;
  a.Q = quat_from_axis_angle(Vector3(0.0, 1.0, 1.0), 0.7);
  b.p = Vector3(1.0, 0.0, 0.0);
  b.Q = -a.Q;
  const WaypointTrajectory traj({a, b}, {2.0});
  for (int j = 0; j <= 20; ++j) {
    const PoseReference r = traj.evaluate(0.1 * j);
    EXPECT_NEAR(rotation_distance(r.Q, a.Q), 0.0, 1e-7) << "sample " << j;
    EXPECT_MATRIX_NEAR(r.omega, Vector3::Zero(), kEvalTol) << "sample " << j;
  }
}

TEST(Trajectory, HoldsTheLastWaypointAfterTheDuration) {
  const WaypointTrajectory traj = rotating_trajectory();
  const Pose& last = traj.waypoints().back();
  EXPECT_DOUBLE_EQ(traj.duration(), 2.3);
  for (const double t : {2.3, 2.31, 10.0, 1e6}) {
    const PoseReference r = traj.evaluate(t);
    EXPECT_MATRIX_NEAR(r.p, last.p, 0.0) << "t " << t;
    EXPECT_MATRIX_NEAR(r.Q, last.Q, 0.0) << "t " << t;
    EXPECT_MATRIX_NEAR(r.v, Vector3::Zero(), 0.0) << "t " << t;
    EXPECT_MATRIX_NEAR(r.a, Vector3::Zero(), 0.0) << "t " << t;
    EXPECT_MATRIX_NEAR(r.omega, Vector3::Zero(), 0.0) << "t " << t;
    EXPECT_MATRIX_NEAR(r.omega_dot, Vector3::Zero(), 0.0) << "t " << t;
  }
  // before the start: at rest on the first waypoint
  const PoseReference r0 = traj.evaluate(-1.0);
  EXPECT_MATRIX_NEAR(r0.p, traj.waypoints().front().p, 0.0);
  EXPECT_MATRIX_NEAR(r0.v, Vector3::Zero(), 0.0);
  // a single waypoint is a hold from the start
  const WaypointTrajectory one({last}, {});
  EXPECT_EQ(one.duration(), 0.0);
  EXPECT_MATRIX_NEAR(one.evaluate(3.0).p, last.p, 0.0);
}

TEST(Trajectory, BadInputIsRejectedNamingTheField) {
  Pose a, b;
  b.p = Vector3(1.0, 0.0, 0.0);
  expect_rejects("waypoints", [] { const WaypointTrajectory t({}, {}); });
  expect_rejects("durations", [&] { const WaypointTrajectory t({a, b}, {1.0, 2.0}); });
  expect_rejects("durations", [&] { const WaypointTrajectory t({a, b}, {}); });
  expect_rejects("durations[0]", [&] { const WaypointTrajectory t({a, b}, {0.0}); });
  expect_rejects("durations[1]", [&] { const WaypointTrajectory t({a, b, a}, {1.0, -2.0}); });
  expect_rejects("durations[0]", [&] { const WaypointTrajectory t({a, b}, {std::nan("")}); });
  Pose bad = b;
  bad.Q << 1.0, 0.2, 0.0, 0.0;  // norm 1.0198
  expect_rejects("waypoints[1].Q", [&] { const WaypointTrajectory t({a, bad}, {1.0}); });
  bad = a;
  bad.p[2] = std::nan("");
  expect_rejects("waypoints[0].p", [&] { const WaypointTrajectory t({bad, b}, {1.0}); });
  // a quaternion within 1e-6 of unit norm is accepted and normalised
  bad = b;
  bad.Q = quat_from_axis_angle(Vector3::UnitZ(), 0.3) * (1.0 + 5e-7);
  const WaypointTrajectory ok({a, bad}, {1.0});
  EXPECT_NEAR(ok.waypoints()[1].Q.norm(), 1.0, 1e-15);
}

}  // namespace
}  // namespace uvms::trajectory_test
