// Tests of control/inverse_kinematics.hpp: the closed-loop inverse kinematics that turns the
// end-effector reference into the desired motion of Sec. 3, by inversion of Eq. (7) with damped
// least squares. Kinematics only (the IK is stepped alone): tracking of the paper's line task,
// consistency of q_d, q̇_d, q̈_d, the commanded task acceleration against a finite-difference
// J̇, the smallest singular value, the damping at the wrist singularity, the vehicle's motion in
// the null space (WholeSystem mode), and the checks on bad input.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/expect.hpp"
#include "support/random.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/detail/small_ldlt.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/model/bluerov2_alpha5.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/spatial/quaternion.hpp"

namespace uvms::inverse_kinematics_test {
namespace {

using test::expect_rejects;
using test::invalid_argument_message;
using test::sci;

constexpr double kPi = 3.14159265358979323846;

constexpr double kDt = 1e-3;  // the case study's control period [s]

// The required bound on the CLIK task error after the initial transient. The position error
// decays as exp(−K_p t), the attitude error as exp(−K_o t / 2) (ε̇̃ = −½ K_o η̃ ε̃), with
// K_p = K_o = 20 1/s: 1 s is 10 time constants of the slower one.
constexpr double kTaskTol = 1e-4;
constexpr double kTransient = 1.0;

// q_{k+1} = q_k + dt q̇_k + ½ dt² q̈_k: its central difference reproduces q̇_k up to
// O(dt³ q⁗) ~ 1e-9 rad/s on this task.
constexpr double kQdotFdTol = 1e-8;

// Central difference of q̇_d against q̈_d: inside a travel O(dt² q⁗) plus the CLIK's O(dt²)
// integration error, measured 1.5e-6 rad/s² at dt = 1 ms (6e-6 at 2 ms: second order).
constexpr double kQddotFdTol = 1e-5;
// At the waypoints the jerk of the quintic law jumps by 120/T³ · 0.35 m ~ 0.66 m/s³, and the
// central difference of q̇ across the jump is off by up to ~|Δq⃛| dt / 4: measured 2.1e-4 rad/s².
constexpr double kQddotFdTolAtWaypoints = 5e-4;

// J̇ ζ by central differences of J_W along the desired motion with h = 1e-6: truncation
// O(h² |J⃛| |ζ|) ~ 1e-12, rounding eps |J| |ζ| / h ~ 1e-10.
constexpr double kTaskAccelerationTol = 1e-7;
constexpr double kFdStep = 1e-6;

// σ_min from the eigenvalues of J Jᵀ (‖J Jᵀ‖ ≲ 10): λ to ~1e-15, hence σ = √λ to ≤ 3e-8.
constexpr double kSigmaTol = 1e-7;

/// Inertial Jacobian J_W of Eq. (7) at a configuration.
MatrixX world_jacobian(const ChainModel& model, const Vector3& p0, const Vector4& Q0,
                       const VectorX& q) {
  ChainData data(model);
  forward_kinematics(model, data, p0, Q0, q);
  MatrixX J(6, model.nv());
  jacobian_world(model, data, J);
  return J;
}

/// End-effector pose at a configuration.
Transform end_effector(const ChainModel& model, const Vector3& p0, const Vector4& Q0,
                       const VectorX& q) {
  ChainData data(model);
  forward_kinematics(model, data, p0, Q0, q);
  return data.T_W[model.n_links() + 1];
}

VectorX zeta_of(const Desired& d) {
  VectorX z(6 + d.qdot.size());
  z << d.nu0, d.qdot;
  return z;
}

/// The CLIK's second-order task command at the desired state d for the reference r:
/// [p̈_d + K_p (ṗ_d − ṗ_e); ω̇_d + K_o ε̇̃], Q̃ = Q_d ⊗ Q_e⁻¹, Q̃̇ = ½ {0, ω_d} ⊗ Q̃ − ½ Q̃ ⊗ {0, ω_e}.
Vector6 task_acceleration_command(const ChainModel& model, const IkConfig& cfg, const Desired& d,
                                  const PoseReference& r) {
  const Vector6 v_e = world_jacobian(model, d.p0_W, d.Q0, d.q) * zeta_of(d);
  const Vector4 Q_e = rotation_to_quat(end_effector(model, d.p0_W, d.Q0, d.q).R);
  Vector4 Q_err = quat_multiply(r.Q, quat_conjugate(Q_e));
  if (Q_err[0] < 0.0) Q_err = -Q_err;
  Vector4 wd, we;
  wd << 0.0, r.omega;
  we << 0.0, v_e.tail<3>();
  const Vector4 Q_err_dot = 0.5 * quat_multiply(wd, Q_err) - 0.5 * quat_multiply(Q_err, we);
  Vector6 a;
  a.head<3>() = r.a + cfg.K_p * (r.v - v_e.head<3>());
  a.tail<3>() = r.omega_dot + cfg.K_o * Q_err_dot.tail<3>();
  return a;
}

/// The end-effector acceleration [p̈_e; ω̇_e] (inertial) of the desired motion d:
/// J_W ζ̇ + J̇_W ζ, with J̇_W ζ by central differences along ζ (p₀ + t R₀ v₀, Q₀ ⊗ exp(t ω₀),
/// q + t q̇).
Vector6 end_effector_acceleration(const ChainModel& model, const Desired& d) {
  const VectorX zeta = zeta_of(d);
  VectorX zeta_dot(zeta.size());
  zeta_dot << d.nu0_dot, d.qddot;
  const Matrix3 R0 = quat_to_rotation(d.Q0);
  const auto J_at = [&](double t) {
    return world_jacobian(model, d.p0_W + t * (R0 * d.nu0.head<3>()),
                          quat_multiply(d.Q0, quat_exp(t * d.nu0.tail<3>())), d.q + t * d.qdot);
  };
  const MatrixX J_dot = (J_at(kFdStep) - J_at(-kFdStep)) / (2.0 * kFdStep);
  return world_jacobian(model, d.p0_W, d.Q0, d.q) * zeta_dot + J_dot * zeta;
}

/// The CLIK command velocity [ṗ_d + K_p e_p; ω_d + K_o e_o] of the last step.
Vector6 velocity_command(const InverseKinematics& ik, const PoseReference& r) {
  Vector6 v;
  v.head<3>() = r.v + ik.config().K_p * ik.task_error().head<3>();
  v.tail<3>() = r.omega + ik.config().K_o * ik.task_error().tail<3>();
  return v;
}

/// One IK run on a trajectory: the outputs, task errors and references of every step.
struct IkRun {
  std::vector<Desired> out;
  std::vector<Vector6> error;
  std::vector<PoseReference> ref;
};

IkRun run(InverseKinematics& ik, const WaypointTrajectory& traj, int steps) {
  IkRun r;
  for (int k = 0; k < steps; ++k) {
    r.ref.push_back(traj.evaluate(k * kDt));
    r.out.push_back(ik.step(r.ref.back(), kDt));
    r.error.push_back(ik.task_error());
  }
  return r;
}

TEST(SmallLdlt, InvertsLikeEigenFromWellToBadlyConditioned) {
  // detail::SmallLdlt<6> (the IK's factorisation of J Jᵀ + μ² I and its inverse factors) against
  // Eigen's inverse and LLT solve, for A = G Gᵀ + δ I with G of rank 6, 4 and 1 (the rank of an
  // arm Jacobian away from, at and far past a singularity) and δ from 1 down to the IK's 1e-12
  std::mt19937 rng(test::kSeed);
  std::normal_distribution<double> gauss;
  for (const int rank : {6, 4, 1}) {
    for (const double delta : {1.0, 1e-4, 1e-8, 1e-12}) {
      for (int k = 0; k < 20; ++k) {
        Eigen::Matrix<double, 6, Eigen::Dynamic> G(6, rank);
        for (Eigen::Index c = 0; c < G.size(); ++c) G.data()[c] = gauss(rng);
        const Matrix6 GGt = G * G.transpose();
        Matrix6 A = GGt;
        A.diagonal().array() += delta;
        Vector6 b;
        for (int c = 0; c < 6; ++c) b[c] = gauss(rng);
        detail::SmallLdlt<6> ldlt;
        ASSERT_TRUE(ldlt.compute(A)) << "rank " << rank << " delta " << delta;
        Matrix6 L_inv, Lt_D_inv;
        ldlt.inverse_factors(L_inv, Lt_D_inv);
        // L⁻¹ is unit lower and L⁻ᵀ D⁻¹ its transpose scaled by columns (both with exact zeros),
        // and their product is A⁻¹ (and A⁻¹ b, the IK's solve) to ε κ(A) relative, κ ≤ ‖A‖ / δ
        for (int i = 0; i < 6; ++i) {
          EXPECT_EQ(L_inv(i, i), 1.0);
          for (int j = i + 1; j < 6; ++j) {
            EXPECT_EQ(L_inv(i, j), 0.0);
            EXPECT_EQ(Lt_D_inv(j, i), 0.0);
          }
        }
        const double kappa = A.norm() / delta;
        const Matrix6 inv = Lt_D_inv * L_inv;
        const Matrix6 inv_eigen = A.inverse();
        const Vector6 x_eigen = Eigen::LLT<Matrix6>(A).solve(b);
        const Vector6 x_factors = Lt_D_inv * (L_inv * b);
        EXPECT_LE((inv - inv.transpose()).norm(), 1e-14 * kappa * inv_eigen.norm());
        EXPECT_LE((inv - inv_eigen).norm(), 1e-14 * kappa * inv_eigen.norm())
            << "rank " << rank << " delta " << delta << " sample " << k;
        EXPECT_LE((x_factors - x_eigen).norm(), 1e-14 * kappa * x_eigen.norm())
            << "rank " << rank << " delta " << delta << " sample " << k;
        EXPECT_LE((A * inv - Matrix6::Identity()).norm(), 1e-14 * kappa)
            << "rank " << rank << " delta " << delta << " sample " << k;
        // solve() by substitution (forward dynamics' base solve): the same accuracy, and the
        // small residual of a backward-stable solve
        const Vector6 x = ldlt.solve(b);
        EXPECT_LE((x - x_eigen).norm(), 1e-14 * kappa * x_eigen.norm())
            << "rank " << rank << " delta " << delta << " sample " << k;
        EXPECT_LE((A * x - b).norm(), 1e-14 * A.norm() * x.norm())
            << "rank " << rank << " delta " << delta << " sample " << k;
        // the damping as a diagonal shift (the IK's form) is the same factorisation
        detail::SmallLdlt<6> shifted;
        ASSERT_TRUE(shifted.compute(GGt, delta));
        Matrix6 L_inv_shifted, Lt_D_inv_shifted;
        shifted.inverse_factors(L_inv_shifted, Lt_D_inv_shifted);
        EXPECT_MATRIX_NEAR(L_inv_shifted, L_inv, 0.0) << "rank " << rank << " delta " << delta;
        EXPECT_MATRIX_NEAR(Lt_D_inv_shifted, Lt_D_inv, 0.0)
            << "rank " << rank << " delta " << delta;
      }
    }
  }
}

TEST(SmallLdlt, ReportsAMatrixThatIsNotPositiveDefinite) {
  // an indefinite matrix, a singular one and a NaN: compute() is false, the solves by the
  // inverse factors and by substitution are NaN (no silent finite garbage); a later good matrix
  // factors again
  Matrix6 indefinite = Matrix6::Identity();
  indefinite(3, 3) = -1.0;
  Matrix6 singular = Matrix6::Identity();
  singular(5, 5) = 0.0;
  Matrix6 nan = Matrix6::Identity();
  nan(2, 1) = nan(1, 2) = std::numeric_limits<double>::quiet_NaN();
  detail::SmallLdlt<6> ldlt;
  Matrix6 L_inv, Lt_D_inv;
  for (const Matrix6* A : {&indefinite, &singular, &nan}) {
    EXPECT_FALSE(ldlt.compute(*A));
    ldlt.inverse_factors(L_inv, Lt_D_inv);
    EXPECT_TRUE((Lt_D_inv * (L_inv * Vector6::Ones())).array().isNaN().any());
    EXPECT_TRUE(ldlt.solve(Vector6::Ones()).array().isNaN().any());
  }
  EXPECT_TRUE(ldlt.compute(2.0 * Matrix6::Identity()));
  ldlt.inverse_factors(L_inv, Lt_D_inv);
  EXPECT_MATRIX_NEAR(L_inv, Matrix6::Identity(), 0.0);
  EXPECT_MATRIX_NEAR(Lt_D_inv, 0.5 * Matrix6::Identity(), 0.0);
}

TEST(InverseKinematics, ResetStartsFromTheActualConfiguration) {
  // After reset the desired state is the actual one; a reference at rest at the current
  // end-effector pose gives q̇_d = q̈_d = 0 and no task error.
  const Scenario cs = paper_scenario();
  const ChainModel model(cs.nominal);
  InverseKinematics ik(model, cs.ik);
  ik.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
  const Transform T = end_effector(model, cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
  const Pose pe = ik.end_effector_pose();
  EXPECT_MATRIX_NEAR(pe.p, T.r, 0.0);
  EXPECT_MATRIX_NEAR(quat_to_rotation(pe.Q), T.R, 1e-15);
  PoseReference r;
  r.p = pe.p;
  r.Q = pe.Q;
  const Desired& d = ik.step(r, kDt);
  EXPECT_MATRIX_NEAR(d.q, cs.initial.q, 0.0);
  EXPECT_MATRIX_NEAR(d.qdot, VectorX::Zero(6), 1e-14);
  EXPECT_MATRIX_NEAR(d.qddot, VectorX::Zero(6), 1e-14);
  EXPECT_MATRIX_NEAR(ik.task_error(), Vector6::Zero(), 1e-15);
}

TEST(InverseKinematics, ArmOnlyTracksThePaperLineTask) {
  // The paper's task (35 cm line, 4 travels of 4 s, then a hold), started 0.05 rad away from
  // the reference on every joint so that there is a transient: after 1 s the CLIK error is
  // below 1e-4 m (and rad); the vehicle's desired pose is held exactly (ArmOnly).
  const Scenario cs = paper_scenario();
  const ChainModel model(cs.nominal);
  const WaypointTrajectory traj = scenario_trajectory(cs);
  InverseKinematics ik(model, cs.ik);
  ik.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q + VectorX::Constant(6, 0.05));
  const IkRun r = run(ik, traj, 18000);
  EXPECT_GT(r.error.front().head<3>().norm(), 0.01) << "no initial transient";
  double worst = 0.0;
  for (std::size_t k = 0; k < r.out.size(); ++k) {
    EXPECT_MATRIX_NEAR(r.out[k].p0_W, cs.initial.p0_W, 0.0) << "step " << k;
    EXPECT_MATRIX_NEAR(r.out[k].Q0, cs.initial.Q0, 0.0) << "step " << k;
    EXPECT_MATRIX_NEAR(r.out[k].nu0, Vector6::Zero(), 0.0) << "step " << k;
    if (k * kDt < kTransient) continue;
    worst = std::max(worst, r.error[k].cwiseAbs().maxCoeff());
    ASSERT_LT(r.error[k].head<3>().norm(), kTaskTol) << "step " << k;
    ASSERT_LT(r.error[k].tail<3>().norm(), kTaskTol) << "step " << k;
  }
  RecordProperty("max_task_error_after_transient", sci(worst));
  // the desired configuration ends on the final waypoint
  const Pose pe = ik.end_effector_pose();
  EXPECT_LT((pe.p - traj.waypoints().back().p).norm(), kTaskTol);
}

TEST(InverseKinematics, ArmOnlyRatesMatchFiniteDifferences) {
  // q̇_d against the central difference of q_d, and q̈_d against that of q̇_d, on the paper task
  // (sample k compares with steps k ± 1).
  const Scenario cs = paper_scenario();
  const ChainModel model(cs.nominal);
  const WaypointTrajectory traj = scenario_trajectory(cs);
  InverseKinematics ik(model, cs.ik);
  ik.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
  const IkRun r = run(ik, traj, 17000);
  for (std::size_t k = 1; k + 1 < r.out.size(); ++k) {
    const VectorX qdot_fd = (r.out[k + 1].q - r.out[k - 1].q) / (2.0 * kDt);
    const VectorX qddot_fd = (r.out[k + 1].qdot - r.out[k - 1].qdot) / (2.0 * kDt);
    // within two steps of a waypoint time (multiples of 4 s, including 0 and 16 s)
    const double t = k * kDt;
    const bool at_waypoint = std::abs(t - 4.0 * std::round(t / 4.0)) < 2.5 * kDt;
    EXPECT_MATRIX_NEAR(r.out[k].qdot, qdot_fd, kQdotFdTol) << "step " << k;
    EXPECT_MATRIX_NEAR(r.out[k].qddot, qddot_fd, at_waypoint ? kQddotFdTolAtWaypoints : kQddotFdTol)
        << "step " << k;
  }
}

TEST(InverseKinematics, ArmOnlyAccelerationsRealizeTheCommandedTaskAcceleration) {
  // q̈_d solves J_m q̈ = a_cmd − J̇ ζ: the end-effector acceleration J_W ζ̇_d + J̇_W ζ_d of the
  // desired motion (J̇ by finite differences) equals the CLIK command
  // [p̈_d + K_p (ṗ_d − ṗ_e); ω̇_d + K_o ε̇̃].
  const Scenario cs = paper_scenario();
  const ChainModel model(cs.nominal);
  const WaypointTrajectory traj = scenario_trajectory(cs);
  InverseKinematics ik(model, cs.ik);
  ik.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
  for (int k = 0; k < 16000; ++k) {
    const PoseReference ref = traj.evaluate(k * kDt);
    const Desired d = ik.step(ref, kDt);
    if (k % 50 != 0) continue;
    EXPECT_MATRIX_NEAR(end_effector_acceleration(model, d),
                       task_acceleration_command(model, cs.ik, d, ref), kTaskAccelerationTol)
        << "step " << k;
  }
}

TEST(InverseKinematics, WholeSystemAccelerationsRealizeTheCommandedTaskAcceleration) {
  // The same property with the vehicle in the inverted Jacobian: ζ̇_d = J⁺ (a_cmd − J̇ ζ_d), so
  // J_W ζ̇_d + J̇_W ζ_d = a_cmd (J J⁺ = I away from singularities; the null-space term of the
  // velocity solution is not differentiated, which changes ζ̇_d only within the null space).
  Scenario cs = paper_scenario();
  cs.ik.mode = IkMode::WholeSystem;
  const ChainModel model(cs.nominal);
  const WaypointTrajectory traj = scenario_trajectory(cs);
  InverseKinematics ik(model, cs.ik);
  ik.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
  int failures = 0;
  for (int k = 0; k < 16000; ++k) {
    const PoseReference ref = traj.evaluate(k * kDt);
    const Desired d = ik.step(ref, kDt);
    if (k % 50 != 0) continue;
    const Vector6 acc = end_effector_acceleration(model, d);
    const Vector6 cmd = task_acceleration_command(model, cs.ik, d, ref);
    if ((acc - cmd).cwiseAbs().maxCoeff() > kTaskAccelerationTol && failures++ < 5) {
      ADD_FAILURE() << "step " << k << ": end-effector acceleration " << acc.transpose()
                    << " differs from the command " << cmd.transpose() << " by "
                    << (acc - cmd).norm() << " (|cmd| = " << cmd.norm() << ")";
    }
  }
  EXPECT_EQ(failures, 0) << "samples off the commanded task acceleration";
}

TEST(InverseKinematics, AccelerationsRealizeTheCommandOnAnArmWithPrismaticJoints) {
  // The case-study arm with joints 2 and 4 made prismatic and a tilted mount, in both modes:
  // exercises the prismatic columns of J_W (jacobian_world_joints) and of J̇_W ζ (the paper's
  // arm is all revolute). The reference is a 5 cm circle about the start pose, reached without
  // DLS damping and rate limits, so J J⁺ = I and J_W ζ̇_d + J̇_W ζ_d = a_cmd must hold.
  Scenario cs = paper_scenario();
  ChainParameters p = cs.nominal;
  for (const int k : {1, 3}) {
    p.joints[k].type = JointType::Prismatic;
    p.joints[k].theta += 0.4;
  }
  p.mount.R = Eigen::AngleAxisd(0.5, Vector3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  const ChainModel model(p);
  const State& x0 = cs.initial;
  const Transform T0 = end_effector(model, x0.p0_W, x0.Q0, x0.q);
  const Vector4 Q_ee = rotation_to_quat(T0.R);
  for (const IkMode mode : {IkMode::ArmOnly, IkMode::WholeSystem}) {
    IkConfig cfg = cs.ik;
    cfg.mode = mode;
    InverseKinematics ik(model, cfg);
    ik.reset(x0.p0_W, x0.Q0, x0.q);
    int checked = 0;
    for (int k = 0; k < 3000; ++k) {
      const double t = k * kDt, w = 2.0;  // [rad/s]
      PoseReference r;
      r.p = T0.r + 0.05 * Vector3(std::sin(w * t), std::cos(w * t) - 1.0, 0.0);
      r.v = 0.05 * w * Vector3(std::cos(w * t), -std::sin(w * t), 0.0);
      r.a = -0.05 * w * w * Vector3(std::sin(w * t), std::cos(w * t), 0.0);
      r.Q = Q_ee;
      const Desired d = ik.step(r, kDt);
      ASSERT_EQ(ik.damping(), 0.0) << "step " << k << ": the test needs the arm away from "
                                   << "singularities (sigma_min " << ik.sigma_min() << ")";
      ASSERT_FALSE(ik.rate_limited()) << "step " << k;
      if (k % 100 != 0) continue;
      EXPECT_MATRIX_NEAR(end_effector_acceleration(model, d),
                         task_acceleration_command(model, cfg, d, r), kTaskAccelerationTol)
          << (mode == IkMode::ArmOnly ? "ArmOnly" : "WholeSystem") << " step " << k;
      ++checked;
    }
    EXPECT_EQ(checked, 30);
  }
}

TEST(InverseKinematics, SigmaMinIsTheSmallestSingularValueOfTheInvertedJacobian) {
  // ArmOnly inverts J_m (the 6 × n joint columns of J_W), WholeSystem the whole 6 × (6+n) J_W;
  // sigma_min() against a JacobiSVD of the same matrix at random configurations.
  const ChainModel model(paper_parameters());
  std::mt19937 rng(test::kSeed);
  for (const IkMode mode : {IkMode::ArmOnly, IkMode::WholeSystem}) {
    IkConfig cfg;
    cfg.mode = mode;
    for (int k = 0; k < 50; ++k) {
      const Vector3 p0 = test::random_vector3(rng, -3.0, 3.0);
      const Vector4 Q0 = quat_to_wxyz(test::random_unit_quaternion(rng));
      const VectorX q = test::random_vector(rng, 6, -kPi, kPi);
      InverseKinematics ik(model, cfg);
      ik.reset(p0, Q0, q);
      const Pose pe = ik.end_effector_pose();
      PoseReference r;
      r.p = pe.p;
      r.Q = pe.Q;
      (void)ik.step(r, kDt);
      const MatrixX J = world_jacobian(model, p0, Q0, q);
      const MatrixX Ji = mode == IkMode::ArmOnly ? MatrixX(J.rightCols(6)) : J;
      const Eigen::JacobiSVD<MatrixX> svd(Ji);
      EXPECT_NEAR(ik.sigma_min(), svd.singularValues()[5], kSigmaTol)
          << "mode " << static_cast<int>(mode) << " sample " << k;
    }
  }
}

TEST(InverseKinematics, TrackedSigmaMinFollowsTheExactOneThroughTheWristSingularity) {
  // The default σ_min is tracked across steps by inverse iteration (two steps per control
  // period from the previous direction while σ_min < 3 σ₀, one above); the reference path
  // computes it exactly. Drive q5
  // through 0 (the wrist singularity) and back at 1 rad/s and compare, every step, with the
  // SVD of the Jacobian at the IK's own configuration. Where the damping depends on it
  // (σ < 2 σ₀, σ₀ = 0.05) the tracked value must equal the exact one to 1e-9; elsewhere it is an
  // upper bound within 1e-6 (it converges slowest when the smallest singular values are close,
  // far from any singularity); the tracked and exact IKs command the same rates to 1e-9.
  const Scenario cs = paper_scenario();
  const ChainModel model(cs.nominal);
  for (const IkMode mode : {IkMode::ArmOnly, IkMode::WholeSystem}) {
    IkConfig tracked = cs.ik, exact = cs.ik;
    tracked.mode = exact.mode = mode;
    exact.exact_sigma_min = true;
    VectorX q = cs.initial.q;
    q[4] = 0.4;
    InverseKinematics ik_t(model, tracked), ik_e(model, exact);
    ik_t.reset(cs.initial.p0_W, cs.initial.Q0, q);
    ik_e.reset(cs.initial.p0_W, cs.initial.Q0, q);
    // the reference: the end-effector motion of q5(t) = 0.4 − t (through 0 at t = 0.4 s)
    const int steps = 800;
    double worst_sigma = 0.0, worst_rate = 0.0, smallest = 1.0;
    for (int k = 0; k < steps; ++k) {
      const double t = k * kDt;
      VectorX qr = cs.initial.q;
      qr[4] = 0.4 - t;
      InverseKinematics probe(model, tracked);
      probe.reset(cs.initial.p0_W, cs.initial.Q0, qr);
      const Pose p_ref = probe.end_effector_pose();
      PoseReference r;
      r.p = p_ref.p;
      r.Q = p_ref.Q;
      const Desired& d_t = ik_t.step(r, kDt);
      const VectorX qdot_t = d_t.qdot;
      const Desired& d_e = ik_e.step(r, kDt);
      // σ_min at the configuration the step linearised at (before its integration)
      const MatrixX J = world_jacobian(model, d_e.p0_W, d_e.Q0, d_e.q);
      const MatrixX Ji = mode == IkMode::ArmOnly ? MatrixX(J.rightCols(6)) : J;
      const double sigma = Eigen::JacobiSVD<MatrixX>(Ji).singularValues()[5];
      smallest = std::min(smallest, sigma);
      const double diff = ik_t.sigma_min() - ik_e.sigma_min();
      if (sigma < 2.0 * tracked.sigma_threshold)
        worst_sigma = std::max(worst_sigma, std::abs(diff));
      ASSERT_GT(diff, -1e-12) << "step " << k << ": the tracked value is an upper bound";
      ASSERT_LT(diff, 1e-6) << "step " << k;
      ASSERT_NEAR(ik_e.sigma_min(), sigma, kSigmaTol) << "step " << k;
      worst_rate = std::max(worst_rate, (qdot_t - d_e.qdot).norm() / (1.0 + d_e.qdot.norm()));
    }
    EXPECT_LT(worst_sigma, 1e-9) << "mode " << static_cast<int>(mode);
    EXPECT_LT(worst_rate, 1e-9) << "mode " << static_cast<int>(mode);
    if (mode == IkMode::ArmOnly) {
      EXPECT_LT(smallest, 0.02) << "the run must reach the singularity";
    }
  }
}

TEST(InverseKinematics, VehicleColumnsBoundSigmaMinOfTheWholeSystemJacobianFromBelow) {
  // J Jᵀ ≥ J_v J_vᵀ, and the singular values of J_v = [R₀, −[r×] R₀; 0, R₀] are
  // (√(‖r‖² + 4) ± ‖r‖)/2 (and 1), r = p_e − p₀: the bound the WholeSystem IK uses to skip
  // the damping. Against a JacobiSVD of J_v (equal) and of J (bounded) at random postures,
  // arms stretched up to 40 m.
  std::mt19937 rng(test::kSeed);
  for (const double scale : {1.0, 10.0, 40.0}) {
    ChainParameters p = paper_parameters();
    for (JointParameters& j : p.joints) {
      j.a *= scale;
      j.d *= scale;
    }
    const ChainModel model(p);
    ChainData data(model);
    for (int k = 0; k < 50; ++k) {
      const Vector3 p0 = test::random_vector3(rng, -3.0, 3.0);
      const Vector4 Q0 = quat_to_wxyz(test::random_unit_quaternion(rng));
      const VectorX q = test::random_vector(rng, 6, -kPi, kPi);
      forward_kinematics(model, data, p0, Q0, q);
      const MatrixX J = world_jacobian(model, p0, Q0, q);
      const double rn = (data.T_W[model.n_links() + 1].r - p0).norm();
      const double sigma_v = 2.0 / (std::sqrt(rn * rn + 4.0) + rn);
      const Eigen::JacobiSVD<MatrixX> svd_v(MatrixX(J.leftCols(6)));
      EXPECT_NEAR(svd_v.singularValues()[5], sigma_v, 1e-12 * (1.0 + rn)) << "sample " << k;
      EXPECT_NEAR(svd_v.singularValues()[0], 1.0 / sigma_v, 1e-12 * (1.0 + rn) * (1.0 + rn));
      EXPECT_GE(Eigen::JacobiSVD<MatrixX>(J).singularValues()[5], sigma_v * (1.0 - 1e-12))
          << "scale " << scale << " sample " << k;
    }
  }
}

TEST(InverseKinematics, WholeSystemSigmaMinAskedRarelyIsExactAndChangesNoOutput) {
  // WholeSystem with σ_min(J) ≥ σ_v ≥ σ₀ (the arm's reach keeps σ_v near 0.5): the step skips
  // σ_min's inverse iteration and sigma_min() does it when asked. Asked every step it gives
  // what the step would have (an upper bound of the exact IK's, within 1e-6 far from
  // singularities); asked every 7th step
  // the exact value (the direction was stale), also after end_effector_pose() between the step
  // and the question; the commanded motion is the same bit for bit whether and when it is asked.
  const Scenario cs = paper_scenario();
  const ChainModel model(cs.nominal);
  const WaypointTrajectory traj = scenario_trajectory(cs);
  IkConfig cfg = cs.ik, exact = cs.ik;
  cfg.mode = exact.mode = IkMode::WholeSystem;
  exact.exact_sigma_min = true;
  InverseKinematics every(model, cfg), rarely(model, cfg), never(model, cfg), ik_e(model, exact);
  for (InverseKinematics* ik : {&every, &rarely, &never, &ik_e})
    ik->reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
  int asked = 0;
  for (int k = 0; k < 3000; ++k) {
    const PoseReference r = traj.evaluate(k * kDt);
    const Desired d = every.step(r, kDt);
    const Desired d_r = rarely.step(r, kDt);
    // (forward kinematics of the next configuration: the deferred σ_min must still be this
    // step's, and the next step's output unchanged)
    static_cast<void>(rarely.end_effector_pose());
    const Desired d_n = never.step(r, kDt);
    const Desired d_e = ik_e.step(r, kDt);
    for (const Desired* o : {&d_r, &d_n}) {
      ASSERT_EQ(o->qdot, d.qdot) << "step " << k;
      ASSERT_EQ(o->qddot, d.qddot) << "step " << k;
      ASSERT_EQ(o->nu0, d.nu0) << "step " << k;
      ASSERT_EQ(o->nu0_dot, d.nu0_dot) << "step " << k;
    }
    ASSERT_EQ(every.damping(), 0.0) << "step " << k;
    ASSERT_GE(every.sigma_min(), cfg.sigma_threshold) << "step " << k;
    ASSERT_NEAR(every.sigma_min(), ik_e.sigma_min(), 1e-6) << "step " << k;
    ASSERT_GT(every.sigma_min() - ik_e.sigma_min(), -1e-12) << "step " << k << ": upper bound";
    if (k % 7 == 6) {
      // σ_min at the configuration the step linearised at
      const MatrixX J = world_jacobian(model, d_r.p0_W, d_r.Q0, d_r.q);
      ASSERT_NEAR(rarely.sigma_min(), Eigen::JacobiSVD<MatrixX>(J).singularValues()[5], 1e-12)
          << "step " << k;
      ++asked;
    }
  }
  EXPECT_EQ(asked, 428);
}

TEST(InverseKinematics, WholeSystemUndampedStepEqualsTheSixBySixFormToRounding) {
  // WholeSystem with σ_v ≥ σ₀ solves J ζ = v by J_v⁻¹ and I_n + Mᵀ M (n ≤ 6) instead of the
  // 6 × 6 J Jᵀ; exact_sigma_min = true keeps the 6 × 6 form (zero damping here too). From
  // random configurations and references (the first step after reset() is the 6 × 6 form in
  // both), the second and third steps' ζ_d = [ν_d,0; q̇_d] agree to 1e-12 of its size plus
  // what the 6 × 6 form's regularisation J Jᵀ + 1e-12 I adds (each singular component of ζ
  // scaled by σ²/(σ² + 1e-12): at most 1e-12/σ_min² relative; measured up to 1.1e-11 at
  // σ_min ≈ 0.3); ζ̇_d to the same relative size of ζ̇_d + K_p κ(J) ζ_d (the CLIK feedback
  // K_p (ṗ_d − ṗ_e) carries J Δζ into the acceleration command, and J⁺ amplifies it by
  // 1/σ_min); and σ_min asked after the n × n path is the tracking's.
  std::mt19937 rng(test::kSeed);
  int compared = 0;
  for (const int which : {0, 1, 2, 3}) {
    const ChainParameters p = which == 0   ? bluerov2_alpha5_parameters()
                              : which == 1 ? paper_parameters()
                              : which == 2 ? nps_auv2_chain_parameters(1)
                                           : nps_auv2_chain_parameters(3);
    const ChainModel model(p);
    const int n = model.n_links();
    IkConfig cfg;
    cfg.mode = IkMode::WholeSystem;
    cfg.qdot_max = which == 0 ? 0.5 : 2.0;  // the scenario's, and the default
    IkConfig six = cfg;
    six.exact_sigma_min = true;
    for (int k = 0; k < 100; ++k) {
      const Vector3 p0 = test::random_vector3(rng, -3.0, 3.0);
      const Vector4 Q0 = quat_to_wxyz(test::random_unit_quaternion(rng));
      const VectorX q = test::random_vector(rng, n, -kPi, kPi);
      InverseKinematics ik(model, cfg), ik6(model, six);
      ik.reset(p0, Q0, q);
      ik6.reset(p0, Q0, q);
      const Pose pe = ik.end_effector_pose();
      PoseReference r;
      r.p = pe.p + test::random_vector3(rng, -0.05, 0.05);
      r.Q = quat_multiply(pe.Q, quat_exp(test::random_vector3(rng, -0.1, 0.1)));
      r.v = test::random_vector3(rng, -0.3, 0.3);
      r.omega = test::random_vector3(rng, -0.3, 0.3);
      r.a = test::random_vector3(rng, -1.0, 1.0);
      r.omega_dot = test::random_vector3(rng, -1.0, 1.0);
      for (int s = 0; s < 3; ++s) {
        const Desired d = ik.step(r, kDt);
        const Desired d6 = ik6.step(r, kDt);
        const double sigma = ik6.sigma_min();  // exact, of this step's J
        const double rel = 1e-12 * (1.0 + 1.0 / (sigma * sigma));
        const auto tol = [&](const VectorX& x) { return rel * std::max(1.0, x.norm()); };
        VectorX zeta_dot(6 + n), zeta_dot6(6 + n);
        zeta_dot << d.nu0_dot, d.qddot;
        zeta_dot6 << d6.nu0_dot, d6.qddot;
        const VectorX zeta6 = zeta_of(d6);
        // κ(J) at the configuration the step linearised at (the output's)
        const Eigen::JacobiSVD<MatrixX> svd(world_jacobian(model, d6.p0_W, d6.Q0, d6.q));
        const double kappa = svd.singularValues()[0] / svd.singularValues()[5];
        ASSERT_MATRIX_NEAR(zeta_of(d), zeta6, tol(zeta6)) << "model " << which << " sample " << k;
        ASSERT_MATRIX_NEAR(zeta_dot, zeta_dot6,
                           rel * std::max(1.0, zeta_dot6.norm() + cfg.K_p * kappa * zeta6.norm()))
            << "sample " << k << " step " << s;
        ASSERT_MATRIX_NEAR(d.q, d6.q, tol(d6.q)) << "sample " << k << " step " << s;
        ASSERT_MATRIX_NEAR(d.p0_W, d6.p0_W, tol(d6.p0_W)) << "sample " << k << " step " << s;
        ASSERT_MATRIX_NEAR(d.Q0, d6.Q0, rel) << "sample " << k << " step " << s;
        ASSERT_EQ(ik.damping(), 0.0);
        ASSERT_EQ(ik6.damping(), 0.0);
        ASSERT_EQ(ik.rate_limited(), ik6.rate_limited()) << "sample " << k << " step " << s;
        if (s > 0) ++compared;
      }
      // σ_min of the last step, built from its J when asked: the tracking's upper bound
      ASSERT_GE(ik.sigma_min() - ik6.sigma_min(), -1e-12) << "sample " << k;
      ASSERT_NEAR(ik.sigma_min(), ik6.sigma_min(), 1e-6 + 0.05 * ik6.sigma_min()) << "sample " << k;
    }
  }
  EXPECT_EQ(compared, 800);
}

TEST(InverseKinematics, DampedLeastSquaresBoundsJointRatesAtTheWristSingularity) {
  // q5 → 0 aligns the axes of joints 4 and 6: σ_min(J_m) ∝ q5. A reference velocity of 0.1
  // (m/s, rad/s) along the lost direction u_min (left singular vector) at the current pose:
  //  - damped (the default μ_max = σ₀ = 0.05): q̇ = J_mᵀ (J_m J_mᵀ + μ² I)⁻¹ v, with
  //    μ² = μ_max² (1 − σ²/σ₀²) below σ₀, has gain σ/(σ² + μ²) = σ/σ₀² ≤ 1/σ₀ on every singular
  //    direction (and 1/σ ≤ 1/σ₀ above σ₀): ‖q̇_d‖ ≤ ‖v_cmd‖ / σ₀ = 2 rad/s;
  //  - undamped (damping_max = 0): ‖q̇_d‖ = 0.1 / σ_min, which blows up as q5 → 0.
  const Scenario cs = paper_scenario();
  const ChainModel model(cs.nominal);
  const double speed = 0.1;
  for (const double q5 : {0.3, 0.1, 0.03, 1e-2, 1e-3, 1e-4, 1e-5}) {
    VectorX q = cs.initial.q;
    q[4] = q5;
    const MatrixX J = world_jacobian(model, cs.initial.p0_W, cs.initial.Q0, q);
    const Eigen::JacobiSVD<MatrixX> svd(J.rightCols(6), Eigen::ComputeFullU);
    const Vector6 u = svd.matrixU().col(5);
    const double sigma = svd.singularValues()[5];
    double qdot_damped = 0.0, qdot_undamped = 0.0;
    for (const double damping_max : {cs.ik.damping_max, 0.0}) {
      IkConfig cfg = cs.ik;
      cfg.damping_max = damping_max;
      // the DLS alone: no rate limits (they are tested apart)
      cfg.qdot_max = cfg.qddot_max = std::numeric_limits<double>::infinity();
      InverseKinematics ik(model, cfg);
      ik.reset(cs.initial.p0_W, cs.initial.Q0, q);
      const Pose pe = ik.end_effector_pose();
      PoseReference r;
      r.p = pe.p;
      r.Q = pe.Q;
      r.v = speed * u.head<3>();
      r.omega = speed * u.tail<3>();
      const double qdot = ik.step(r, kDt).qdot.norm();
      const double v_cmd = velocity_command(ik, r).norm();
      if (damping_max > 0.0) {
        qdot_damped = qdot;
        EXPECT_LE(qdot, v_cmd / cfg.sigma_threshold * (1.0 + 1e-9)) << "q5 " << q5;
        const double ratio = ik.sigma_min() / cfg.sigma_threshold;
        const double mu = ratio < 1.0 ? damping_max * std::sqrt(1.0 - ratio * ratio) : 0.0;
        EXPECT_NEAR(ik.damping(), mu, 1e-12) << "q5 " << q5;
      } else {
        qdot_undamped = qdot;
        EXPECT_EQ(ik.damping(), 0.0) << "q5 " << q5;
        // the exact inverse but for the 1e-12 regularisation of J Jᵀ: gain σ / (σ² + 1e-12)
        const double expected = speed * sigma / (sigma * sigma + 1e-12);
        EXPECT_NEAR(qdot, expected, 1e-3 * expected) << "q5 " << q5;
      }
    }
    if (q5 <= 1e-4) {
      EXPECT_GT(qdot_undamped, 1e3) << "q5 " << q5 << ": the undamped inverse should blow up";
      EXPECT_GT(qdot_undamped, 500.0 * qdot_damped) << "q5 " << q5;
    }
  }
  // q5 = 0 is exactly singular
  VectorX q = cs.initial.q;
  q[4] = 0.0;
  const MatrixX J = world_jacobian(model, cs.initial.p0_W, cs.initial.Q0, q);
  EXPECT_LT(Eigen::JacobiSVD<MatrixX>(J.rightCols(6)).singularValues()[5], 1e-12);
}

TEST(InverseKinematics, ErrorClampAndRateLimitsBoundTheOutputsOutOfTheWorkspace) {
  // A reference 2.5 m away (the arm reaches ~1.5 m): the DLS bounds the gain of the inverse,
  // not the command v_d + K e, so without the clamp and the limits q̇_d grows with the
  // unreachable error (ArmOnly); with them |q̇_d,i| ≤ qdot_max and |q̈_d,i| ≤ qddot_max, and the
  // direction of q̇_d is kept (the same vector, scaled).
  const Scenario cs = paper_scenario();
  const ChainModel model(cs.nominal);
  for (const IkMode mode : {IkMode::ArmOnly, IkMode::WholeSystem}) {
    IkConfig limited = cs.ik, free = cs.ik;
    limited.mode = free.mode = mode;
    free.max_error_p = free.max_error_o = free.qdot_max = free.qddot_max =
        std::numeric_limits<double>::infinity();
    InverseKinematics ik_l(model, limited), ik_f(model, free), ik_clamp_only(model, [&] {
      IkConfig c = free;
      c.max_error_p = limited.max_error_p;
      c.max_error_o = limited.max_error_o;
      return c;
    }());
    for (InverseKinematics* ik : {&ik_l, &ik_f, &ik_clamp_only})
      ik->reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
    PoseReference r;
    const Pose pe = ik_l.end_effector_pose();
    r.p = pe.p + Vector3(2.5, 0.0, 0.0);
    r.Q = pe.Q;
    double worst_qdot = 0.0, worst_qddot = 0.0, free_qdot = 0.0;
    bool was_limited = false;
    for (int k = 0; k < 3000; ++k) {
      const Desired& d = ik_l.step(r, kDt);
      ASSERT_TRUE(d.qdot.allFinite() && d.qddot.allFinite()) << "step " << k;
      worst_qdot = std::max(worst_qdot, d.qdot.cwiseAbs().maxCoeff());
      worst_qddot = std::max(worst_qddot, d.qddot.cwiseAbs().maxCoeff());
      if (mode == IkMode::WholeSystem) {
        worst_qdot = std::max(worst_qdot, d.nu0.cwiseAbs().maxCoeff());
        worst_qddot = std::max(worst_qddot, d.nu0_dot.cwiseAbs().maxCoeff());
      }
      was_limited = was_limited || ik_l.rate_limited();
      free_qdot = std::max(free_qdot, ik_f.step(r, kDt).qdot.cwiseAbs().maxCoeff());
    }
    EXPECT_LE(worst_qdot, limited.qdot_max * (1.0 + 1e-12)) << "mode " << static_cast<int>(mode);
    EXPECT_LE(worst_qddot, limited.qddot_max * (1.0 + 1e-12)) << "mode " << static_cast<int>(mode);
    EXPECT_TRUE(was_limited);
    // ArmOnly: without the clamp and the limits the rates blow up (WholeSystem: the vehicle
    // brings the reference into reach, the free rates stay finite-sized but above the limit)
    EXPECT_GT(free_qdot, (mode == IkMode::ArmOnly ? 10.0 : 2.0) * limited.qdot_max)
        << "mode " << static_cast<int>(mode);
    // one step from one state: the limited q̇_d is the clamp-only one, scaled
    ik_l.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
    ik_clamp_only.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
    const VectorX a = ik_l.step(r, kDt).qdot;
    const VectorX b = ik_clamp_only.step(r, kDt).qdot;
    EXPECT_NEAR(a.normalized().dot(b.normalized()), 1.0, 1e-12);
  }
  // in range (the case study) nothing is limited: the outputs are those of the free IK
  IkConfig free = cs.ik;
  free.max_error_p = free.max_error_o = free.qdot_max = free.qddot_max =
      std::numeric_limits<double>::infinity();
  InverseKinematics ik_l(model, cs.ik), ik_f(model, free);
  ik_l.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
  ik_f.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
  const WaypointTrajectory traj = scenario_trajectory(cs);
  for (int k = 0; k < 8000; k += 1) {
    const PoseReference r = traj.evaluate(k * kDt);
    const VectorX a = ik_l.step(r, kDt).qdot;
    ASSERT_FALSE(ik_l.rate_limited()) << "step " << k;
    ASSERT_EQ(a, ik_f.step(r, kDt).qdot) << "step " << k;
  }
}

TEST(InverseKinematics, WholeSystemTracksTheTaskAndMovesTheVehicleInTheNullSpace) {
  // WholeSystem: ζ_d = J⁺ v_cmd + (I − J⁺ J) ζ₂, ζ₂ the vehicle's pose regulation. The task
  // velocity is met exactly (J_W ζ_d = v_cmd: the vehicle's regulation lives in the null
  // space), the task error stays small, the vehicle helps during the motion, and since the task
  // is feasible by the arm alone it returns to its hold pose in the final hold (K = 10 1/s;
  // the null-space projection slows the return, measured 2e-5 m after 10 s).
  Scenario cs = paper_scenario();
  cs.ik.mode = IkMode::WholeSystem;
  cs.ik.K_vehicle_p = 10.0;
  cs.ik.K_vehicle_o = 10.0;
  const ChainModel model(cs.nominal);
  const WaypointTrajectory traj = scenario_trajectory(cs);
  InverseKinematics ik(model, cs.ik);
  ik.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
  double vehicle_excursion = 0.0;
  for (int k = 0; k < 26000; ++k) {
    const PoseReference ref = traj.evaluate(k * kDt);
    const Desired d = ik.step(ref, kDt);
    const VectorX zeta = zeta_of(d);
    ASSERT_MATRIX_NEAR(world_jacobian(model, d.p0_W, d.Q0, d.q) * zeta, velocity_command(ik, ref),
                       1e-9)
        << "step " << k;
    // first-order integration of the desired vehicle pose: O(dt) error, measured 3e-6 m
    ASSERT_LT(ik.task_error().head<3>().norm(), 1e-5) << "step " << k;
    ASSERT_LT(ik.task_error().tail<3>().norm(), 1e-5) << "step " << k;
    vehicle_excursion = std::max(vehicle_excursion, (d.p0_W - cs.initial.p0_W).norm());
  }
  EXPECT_GT(vehicle_excursion, 0.01) << "the vehicle never moved: WholeSystem not exercised";
  const Desired& d = ik.desired();
  EXPECT_LT((d.p0_W - cs.initial.p0_W).norm(), 1e-4);
  EXPECT_LT(quat_error(cs.initial.Q0, d.Q0).tail<3>().norm(), 1e-4);
}

TEST(InverseKinematics, AdvancedJointSinesAndCosinesStayTheExactOnesToRounding) {
  // Between its exact values every 256 steps, the step advances sin θ_i, cos θ_i of q_d by the
  // angle-addition formulas. The task error it reports, from its forward kinematics of q_d,
  // against the one from forward_kinematics of the same q_d (its output's configuration): equal
  // bit for bit on the steps that take the exact values, within 1e-13 m and 1e-13 (attitude
  // error vector) on all others, over the paper's task in both modes.
  for (const IkMode mode : {IkMode::ArmOnly, IkMode::WholeSystem}) {
    Scenario cs = paper_scenario();
    cs.ik.mode = mode;
    const ChainModel model(cs.nominal);
    ChainData data(model);
    const WaypointTrajectory traj = scenario_trajectory(cs);
    InverseKinematics ik(model, cs.ik);
    ik.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
    const int n = model.n_links();
    double worst_p = 0.0, worst_o = 0.0;
    for (int k = 0; k < 6000; ++k) {
      const PoseReference r = traj.evaluate(k * kDt);
      const Desired d = ik.step(r, kDt);
      forward_kinematics(model, data, d.p0_W, d.Q0, d.q);
      const Transform& Te = data.T_W[n + 1];
      Vector4 Q_err = quat_multiply(r.Q, quat_conjugate(rotation_to_quat(Te.R)));
      if (Q_err[0] < 0.0) Q_err = -Q_err;
      const Vector3 e_p = r.p - Te.r;
      const double dp = (ik.task_error().head<3>() - e_p).cwiseAbs().maxCoeff();
      const double dq = (ik.task_error().tail<3>() - Q_err.tail<3>()).cwiseAbs().maxCoeff();
      if (k % 256 == 0) {
        ASSERT_EQ(dp, 0.0) << "step " << k << ": exact sines and cosines";
        ASSERT_EQ(dq, 0.0) << "step " << k << ": exact sines and cosines";
      }
      ASSERT_LT(dp, 1e-13) << "step " << k;
      ASSERT_LT(dq, 1e-13) << "step " << k;
      worst_p = std::max(worst_p, dp);
      worst_o = std::max(worst_o, dq);
    }
    std::cout << (mode == IkMode::ArmOnly ? "arm only" : "whole system")
              << ": advanced sines and cosines, largest difference " << sci(worst_p) << " m, "
              << sci(worst_o) << " (attitude)\n";
    EXPECT_GT(worst_p, 0.0) << "never advanced: the test checks nothing";
  }
}

TEST(InverseKinematics, BadInputIsRejectedNamingTheField) {
  const ChainModel model(paper_parameters());
  const auto with = [](auto edit) {
    IkConfig c;
    edit(c);
    return c;
  };
  expect_rejects("ik.K_p", [&] {
    const InverseKinematics bad(model, with([](IkConfig& c) { c.K_p = 0.0; }));
  });
  expect_rejects("ik.K_o", [&] {
    const InverseKinematics bad(model, with([](IkConfig& c) { c.K_o = -1.0; }));
  });
  expect_rejects("ik.damping_max", [&] {
    const InverseKinematics bad(model, with([](IkConfig& c) { c.damping_max = -0.1; }));
  });
  for (const char* f : {"ik.max_error_p", "ik.max_error_o", "ik.qdot_max", "ik.qddot_max"}) {
    expect_rejects(f, [&] {
      const InverseKinematics bad(model, with([&](IkConfig& c) {
                                    const std::string name = f;
                                    double& v = name == "ik.max_error_p"   ? c.max_error_p
                                                : name == "ik.max_error_o" ? c.max_error_o
                                                : name == "ik.qdot_max"    ? c.qdot_max
                                                                           : c.qddot_max;
                                    v = 0.0;
                                  }));
    });
  }
  expect_rejects("ik.sigma_threshold", [&] {
    const InverseKinematics bad(model, with([](IkConfig& c) { c.sigma_threshold = std::nan(""); }));
  });
  InverseKinematics ik(model, IkConfig{});
  expect_rejects("q", [&] { ik.reset(Vector3::Zero(), quat_identity(), VectorX::Zero(5)); });
  expect_rejects(
      "q", [&] { ik.reset(Vector3::Zero(), quat_identity(), VectorX::Constant(6, std::nan(""))); });
  expect_rejects("p0_W", [&] {
    ik.reset(Vector3(0.0, std::nan(""), 0.0), quat_identity(), VectorX::Zero(6));
  });
}

}  // namespace
}  // namespace uvms::inverse_kinematics_test
