// Tests of model/hydrodynamics.hpp and of the water terms of the body equation (3)
// (model/body.hpp) in closed-loop simulation: energy conservation and dissipation, the work of
// C_A, hydrostatic righting, equilibrium at rest, and the current of the relative velocity.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "support/expect.hpp"
#include "support/random.hpp"
#include "uvms/dynamics/newton_euler.hpp"
#include "uvms/model/body.hpp"
#include "uvms/model/hydrodynamics.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/sim/simulator.hpp"
#include "uvms/spatial/cross.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/spatial/skew.hpp"

namespace uvms::hydrodynamics_test {
namespace {

constexpr int kSamples = 100;
constexpr double kPi = 3.14159265358979323846;

// RK4 at 1 kHz drifts by O(dt⁴) per unit time on this smooth free motion: ~1e-12 per step, so
// 10 000 steps stay orders of magnitude below the required 1e-6 relative bound.
constexpr double kEnergyDriftRelTol = 1e-6;

// A dissipative step may gain at most the RK4 truncation error, far below 1e-12 relative.
constexpr double kEnergyStepRelSlack = 1e-12;

// Power of O(10) twists against O(1e4) inertias: relative round-off on |ν|·|f|.
constexpr double kPowerRelTol = 1e-13;

// Hand-worked restoring and damping values: a few ulps of O(1e4) N, N m.
constexpr double kKnownValueTol = 1e-9;

// At rest in equilibrium the only motion comes from W − B ~ 1 ulp of m g (volume = m/ρ is
// rounded): ~1e-16 m/s² over 1 s moves nothing by more than ~1e-15; 1e-12 is the required bound.
constexpr double kAtRestTol = 1e-12;

/// The paper model in a flow-free, weightless world with its added mass kept: g = 0 (so no
/// restoring wrench), no current, and — unless `keep_damping` — no damping and no joint friction.
ChainParameters weightless_paper(bool keep_damping) {
  ChainParameters p = paper_parameters();
  p.environment.g = 0.0;
  p.environment.current_W.setZero();
  if (!keep_damping) {
    p.vehicle.damping = Damping{};
    for (BodyParameters& b : p.links) b.damping = Damping{};
    for (JointParameters& j : p.joints) j.friction = 0.0;
  }
  return p;
}

/// A moderate random motion of the paper model: |v| ≤ 0.5 m/s, |ω| ≤ 0.3 rad/s, |q̇| ≤ 0.5 rad/s.
State moderate_state(std::mt19937& rng, int n) {
  State x(n);
  x.p0_W = test::random_vector3(rng, -5.0, 5.0);
  x.Q0 = quat_to_wxyz(test::random_unit_quaternion(rng));
  x.nu0.head<3>() = test::random_vector3(rng, -0.5, 0.5);
  x.nu0.tail<3>() = test::random_vector3(rng, -0.3, 0.3);
  x.q = test::random_vector(rng, n, -kPi, kPi);
  x.qdot = test::random_vector(rng, n, -0.5, 0.5);
  return x;
}

/// Rotation Rz(ψ) Ry(θ) Rx(φ) (roll φ, pitch θ, yaw ψ [Fossen1994, Eq. (2.18)]) as a quaternion.
Vector4 rpy_quat(double roll, double pitch, double yaw) {
  const Matrix3 R =
      (Eigen::AngleAxisd(yaw, Vector3::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3::UnitY()) *
       Eigen::AngleAxisd(roll, Vector3::UnitX()))
          .toRotationMatrix();
  return rotation_to_quat(R);
}

/// Angle between the body z axis and the inertial down axis [rad].
double tilt(const Vector4& Q) {
  return std::acos(std::clamp(quat_to_rotation(Q)(2, 2), -1.0, 1.0));
}

double max_abs_diff(const State& a, const State& b) {
  double d = (a.p0_W - b.p0_W).cwiseAbs().maxCoeff();
  d = std::max(d, (a.Q0 - b.Q0).cwiseAbs().maxCoeff());
  d = std::max(d, (a.nu0 - b.nu0).cwiseAbs().maxCoeff());
  if (a.q.size() > 0) {
    d = std::max(d, (a.q - b.q).cwiseAbs().maxCoeff());
    d = std::max(d, (a.qdot - b.qdot).cwiseAbs().maxCoeff());
  }
  return d;
}

// (a) ---------------------------------------------------------------------------------------

TEST(Hydrodynamics, Eq3KineticEnergyWithAddedMassIsConservedWithoutDampingGravityOrCurrent) {
  const ChainModel model(weightless_paper(/*keep_damping=*/false));
  ASSERT_GT(model.body(0).params.M_A.norm(), 0.0) << "the added mass must be kept";
  Simulator sim(model, 1e-3, Integrator::RK4);
  std::mt19937 rng(test::kSeed);
  sim.set_state(moderate_state(rng, model.n_links()));
  const VectorX q0 = sim.state().q;
  const VectorX tau = VectorX::Zero(model.n_links());
  const double T0 = sim.kinetic_energy();
  ASSERT_GT(T0, 1.0);
  double worst = 0.0;
  int worst_step = 0;
  for (int k = 1; k <= 10000; ++k) {  // 10 s at 1 kHz
    sim.step(Vector6::Zero(), tau);
    if (k % 10 != 0) continue;  // sampled every 10 ms: the drift is smooth, and this saves time
    const double drift = std::abs(sim.kinetic_energy() - T0) / T0;
    if (drift > worst) {
      worst = drift;
      worst_step = k;
    }
  }
  EXPECT_NEAR(sim.time(), 10.0, 1e-9);
  EXPECT_LT(worst, kEnergyDriftRelTol) << "worst relative drift at step " << worst_step;
  // the motion is not trivial: the arm moved
  EXPECT_GT((sim.state().q - q0).cwiseAbs().maxCoeff(), 0.1);
}

// (b) ---------------------------------------------------------------------------------------

TEST(Hydrodynamics, Eq3DampingNeverIncreasesKineticEnergy) {
  const ChainModel model(weightless_paper(/*keep_damping=*/true));
  Simulator sim(model, 1e-3, Integrator::RK4);
  std::mt19937 rng(test::kSeed);
  const VectorX tau = VectorX::Zero(model.n_links());
  for (int sample = 0; sample < 2; ++sample) {
    sim.set_state(moderate_state(rng, model.n_links()));
    const double T0 = sim.kinetic_energy();
    double T_prev = T0;
    for (int k = 1; k <= 250; ++k) {  // 0.25 s at 1 kHz (short: Debug+ASan steps cost ~5 ms)
      sim.step(Vector6::Zero(), tau);
      const double T = sim.kinetic_energy();
      ASSERT_LE(T, T_prev * (1.0 + kEnergyStepRelSlack))
          << "sample " << sample << " step " << k << ": T rose from " << T_prev << " to " << T;
      T_prev = T;
    }
    // and it really dissipates
    EXPECT_LT(T_prev, 0.98 * T0) << "sample " << sample;
  }
}

// (c) ---------------------------------------------------------------------------------------

TEST(Hydrodynamics, Eq3AddedMassCoriolisDoesNoWork) {
  // ν_rᵀ (ν_r ×* M_A ν_r) = 0 for every symmetric M_A.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Matrix6 M_A = test::random_spd6(rng, 1.0, 1e4);
    const Vector6 nu_r = test::random_vector6(rng, -2.0, 2.0);
    const Vector6 C_A_nu = force_cross(nu_r, M_A * nu_r);
    EXPECT_NEAR(nu_r.dot(C_A_nu), 0.0, kPowerRelTol * nu_r.norm() * C_A_nu.norm())
        << "sample " << k;
  }
}

TEST(Hydrodynamics, Eq3BodyBiasWithOnlyInertiaHasZeroPowerAtZeroCurrent) {
  // A body with added mass but no damping, gravity or current: νᵀ b(ν) = 0, both for the whole
  // bias and for its added-mass part (the difference with M_A = 0).
  std::mt19937 rng(test::kSeed);
  Environment env;
  env.g = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    BodyParameters p;
    p.mass = 50.0;
    p.r_G = test::random_vector3(rng, -0.5, 0.5);
    p.I_G = test::random_spd3(rng, 1.0, 10.0);
    p.M_A = test::random_spd6(rng, 1.0, 100.0);
    BodyParameters p_dry = p;
    p_dry.M_A.setZero();
    const BodyModel body(p, env, "body"), body_dry(p_dry, env, "body");
    const Vector6 nu = test::random_vector6(rng, -2.0, 2.0);
    const Matrix3 R = test::random_rotation(rng);
    const Vector6 b = body.bias(nu, R, Vector3::Zero());
    const Vector6 b_A = b - body_dry.bias(nu, R, Vector3::Zero());
    EXPECT_GT(b_A.norm(), 1e-3) << "sample " << k;
    EXPECT_NEAR(nu.dot(b_A), 0.0, 1e-12 * nu.norm() * b_A.norm()) << "sample " << k;
    EXPECT_NEAR(nu.dot(b), 0.0, 1e-12 * nu.norm() * b.norm()) << "sample " << k;
  }
}

// (d) ---------------------------------------------------------------------------------------

/// A neutrally buoyant, bottom-heavy body alone (n = 0): r_G = [0, 0, z_G] below r_B = 0,
/// V = m/ρ, well damped. Restoring stiffness W z_G = 98.1 N m/rad against ~10-13 kg m² of
/// roll and pitch inertia (added mass included): ω_n ≈ 3 rad/s, damping ratio ≈ 0.6.
ChainParameters righting_body(double z_G) {
  ChainParameters p;
  p.name = "righting_body";
  p.environment.rho = 1000.0;
  p.environment.g = 9.81;
  BodyParameters& b = p.vehicle;
  b.mass = 100.0;
  b.r_G = Vector3(0.0, 0.0, z_G);
  b.I_G = Vector3(8.0, 10.0, 12.0).asDiagonal();
  b.volume = b.mass / p.environment.rho;
  b.r_B = Vector3::Zero();
  Vector6 added;
  added << 10.0, 20.0, 30.0, 1.0, 2.0, 3.0;
  b.M_A = added.asDiagonal();
  Vector6 lin;
  lin << 100.0, 100.0, 100.0, 40.0, 40.0, 40.0;
  b.damping.D_lin = lin.asDiagonal();
  return p;
}

constexpr double kRightingDt = 1e-2;  // [s]
constexpr int kRightingSteps = 1500;  // 15 s

TEST(Hydrodynamics, Eq3BottomHeavyBodyReturnsUprightFromRollAndPitch) {
  // Tilted 0.5 rad in roll and pitch (0.69 rad off vertical), at rest: within 15 s the tilt must
  // fall below 1e-4 rad (the linearised decay e^{−ζ ω_n t} predicts ~1e-10 rad). A 100 Hz RK4
  // step resolves the ~2 s period by 200 steps: this is a physics check, not an integrator one.
  const ChainModel model(righting_body(0.1));
  Simulator sim(model, kRightingDt);
  State x(0);
  x.Q0 = rpy_quat(0.5, 0.5, 0.3);
  sim.set_state(x);
  ASSERT_GT(tilt(sim.state().Q0), 0.6);
  const VectorX tau(0);
  for (int k = 0; k < kRightingSteps; ++k) sim.step(Vector6::Zero(), tau);
  EXPECT_LT(tilt(sim.state().Q0), 1e-4);
  EXPECT_LT(sim.state().nu0.norm(), 1e-4);
}

TEST(Hydrodynamics, Eq3TopHeavyBodyCapsizes) {
  // The control case of the test above: with r_G above r_B the same start capsizes.
  const ChainModel model(righting_body(-0.1));
  Simulator sim(model, kRightingDt);
  State x(0);
  x.Q0 = rpy_quat(0.5, 0.5, 0.3);
  sim.set_state(x);
  const VectorX tau(0);
  for (int k = 0; k < kRightingSteps; ++k) sim.step(Vector6::Zero(), tau);
  EXPECT_GT(tilt(sim.state().Q0), kPi - 1e-2);
}

// (e) ---------------------------------------------------------------------------------------

TEST(Hydrodynamics, Eq3NeutralSystemWithCentresAlignedStaysAtRest) {
  // Every body neutrally buoyant (V = m/ρ) with r_B = r_G, no current: no net restoring wrench
  // in any configuration, so a state at rest is an equilibrium.
  ChainParameters p = paper_parameters();
  p.environment.current_W.setZero();
  auto neutral = [&](BodyParameters& b) {
    b.volume = b.mass / p.environment.rho;
    b.r_B = b.r_G;
  };
  neutral(p.vehicle);
  for (BodyParameters& b : p.links) neutral(b);
  const ChainModel model(p);
  std::mt19937 rng(test::kSeed);
  const VectorX tau = VectorX::Zero(model.n_links());
  Simulator sim(model, 1e-3);
  State x = moderate_state(rng, model.n_links());  // any attitude and arm posture
  x.nu0.setZero();
  x.qdot.setZero();
  sim.set_state(x);
  const State x0 = sim.state();
  for (int k = 0; k < 1000; ++k) sim.step(Vector6::Zero(), tau);
  EXPECT_LT(max_abs_diff(sim.state(), x0), kAtRestTol);
}

TEST(Hydrodynamics, Eq3PaperSystemAtRestMovesUnderItsRestoringWrench) {
  // The control case of the test above: the unmodified paper model (links not neutral) does not
  // stay put, so the 1e-12 bound above is a real check.
  ChainParameters p = paper_parameters();
  p.environment.current_W.setZero();
  const ChainModel model(p);
  Simulator sim(model, 1e-3);
  std::mt19937 rng(test::kSeed);
  State x = moderate_state(rng, model.n_links());
  x.nu0.setZero();
  x.qdot.setZero();
  sim.set_state(x);
  const State x0 = sim.state();
  const VectorX tau = VectorX::Zero(model.n_links());
  for (int k = 0; k < 200; ++k) sim.step(Vector6::Zero(), tau);
  EXPECT_GT(max_abs_diff(sim.state(), x0), 1e-4);
}

// (f) ---------------------------------------------------------------------------------------

TEST(RestoringWrench, KnownValueUprightBottomHeavyGivesZeroMoment) {
  // R = I: z_b = e_z, f = (W − B) e_z, m = (W r_G − B r_B) × e_z = 0 for r_G, r_B on the z axis.
  const double W = 53509.0, B = 53000.0, z_G = 0.061;
  const Vector6 w =
      restoring_wrench(Matrix3::Identity(), W, B, Vector3(0, 0, z_G), Vector3(0, 0, -0.02));
  Vector6 expected;
  expected << 0.0, 0.0, W - B, 0.0, 0.0, 0.0;
  EXPECT_MATRIX_NEAR(w, expected, kKnownValueTol);
}

TEST(RestoringWrench, KnownValueRollGivesRightingMomentWzGSinPhi) {
  // Roll φ: z_b = Rᵀ e_z = [0, sin φ, cos φ]; m = W z_G e_z × z_b = −W z_G sin φ e_x, which opposes
  // the roll. At 90°: m = [−W z_G, 0, 0], the maximal righting moment.
  const double W = 53509.0, z_G = 0.061;
  for (const double phi : {0.5 * kPi, 0.3, -1.0, 2.0}) {
    const Matrix3 R = Eigen::AngleAxisd(phi, Vector3::UnitX()).toRotationMatrix();
    const Vector6 w = restoring_wrench(R, W, W, Vector3(0, 0, z_G), Vector3::Zero());
    Vector6 expected;
    expected << 0.0, 0.0, 0.0, -W * z_G * std::sin(phi), 0.0, 0.0;
    EXPECT_MATRIX_NEAR(w, expected, kKnownValueTol) << "roll " << phi;
  }
  // pitch θ: z_b = [−sin θ, 0, cos θ], m = −W z_G sin θ e_y
  const double theta = 0.4;
  const Matrix3 R = Eigen::AngleAxisd(theta, Vector3::UnitY()).toRotationMatrix();
  const Vector6 w = restoring_wrench(R, W, W, Vector3(0, 0, z_G), Vector3::Zero());
  Vector6 expected;
  expected << 0.0, 0.0, 0.0, 0.0, -W * z_G * std::sin(theta), 0.0;
  EXPECT_MATRIX_NEAR(w, expected, kKnownValueTol);
}

TEST(RestoringWrench, NetForceIsVerticalInTheInertialFrame) {
  // R f = (W − B) e_z for every attitude: weight down, buoyancy up (NED).
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Matrix3 R = test::random_rotation(rng);
    const Vector6 w =
        restoring_wrench(R, 800.0, 1000.0, test::random_vector3(rng), test::random_vector3(rng));
    EXPECT_MATRIX_NEAR(R * w.head<3>(), Vector3(0.0, 0.0, -200.0), kKnownValueTol)
        << "sample " << k;
  }
}

// (g) ---------------------------------------------------------------------------------------

Damping random_damping(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Damping d;
  d.D_lin = test::random_spd6(rng, 0.1, 100.0);
  d.D_quad = test::random_vector6(rng, 0.0, 100.0);
  d.drag_norm = 50.0 * unit(rng);
  d.r_D = test::random_vector3(rng, -1.0, 1.0);
  return d;
}

TEST(DampingWrench, Eq3OpposesMotion) {
  // ν_rᵀ w = −(ν_Dᵀ D_lin ν_D + Σ D_quad |ν_D| ν_D² + drag ‖v_D‖³) ≤ 0, strictly for ν ≠ 0.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Damping d = random_damping(rng);
    const Vector6 nu = test::random_vector6(rng, -2.0, 2.0);
    const Vector6 w = damping_wrench(d, nu);
    EXPECT_LT(nu.dot(w), 0.0) << "sample " << k;
    // the power equals the one at the reference point: ν_Dᵀ w_D
    Vector6 nu_D = nu;
    nu_D.head<3>() += nu.tail<3>().cross(d.r_D);
    const double P = nu_D.dot(d.D_lin * nu_D) +
                     (d.D_quad.array() * nu_D.array().abs() * nu_D.array().square()).sum() +
                     d.drag_norm * std::pow(nu_D.head<3>().norm(), 3);
    EXPECT_NEAR(nu.dot(w), -P, 1e-12 * P) << "sample " << k;
  }
}

TEST(BodyModel, StructuredPathsEqualTheDenseProducts) {
  // BodyModel::rigid_body_momentum (the double[6] overload that bias() uses, and the returning
  // one, which wraps it: the same numbers) against M_RB ν, for bodies with r_G = 0 and r_G ≠ 0;
  // BodyModel::damping (D_lin's diagonal path when D_lin is diagonal, the dense one otherwise)
  // against damping_wrench with the full D_lin.
  std::mt19937 rng(test::kSeed);
  const Environment env;
  for (int k = 0; k < 2 * kSamples; ++k) {
    BodyParameters p;
    p.mass = 5.0 + 60.0 * (k % 4);
    p.r_G = k % 3 == 0 ? Vector3::Zero() : test::random_vector3(rng, -0.8, 0.8);
    p.I_G = test::random_spd3(rng, 0.5, 20.0);
    p.damping = random_damping(rng);
    if (k % 2 == 0) p.damping.D_lin = Matrix6(p.damping.D_lin.diagonal().asDiagonal());
    const BodyModel body(p, env, "body");
    EXPECT_EQ(body.D_lin_is_diagonal, k % 2 == 0) << "sample " << k;
    const Vector6 nu = test::random_vector6(rng, -3.0, 3.0);
    double h[6];
    body.rigid_body_momentum(nu, h);
    const Vector6 momentum = body.M_RB * nu;
    EXPECT_MATRIX_NEAR(Vector6::Map(h), momentum, 1e-12 * (1.0 + momentum.norm()))
        << "sample " << k;
    EXPECT_MATRIX_NEAR(body.rigid_body_momentum(nu), Vector6::Map(h), 0.0) << "sample " << k;
    const Vector6 dense = damping_wrench(p.damping, nu);
    EXPECT_MATRIX_NEAR(body.damping(nu), dense, 1e-12 * (1.0 + dense.norm())) << "sample " << k;
  }
}

/// The damping law of the Damping doc comment with dense matrices: the twist at r_D is
/// ν_D = X ν_r with X = [I −S(r_D); 0 I], the wrench there
///     w_D = −(D_lin ν_D + diag(D_quad) diag(|ν_D|) ν_D + drag_norm ‖v_D‖ [v_D; 0])
/// and at the origin Xᵀ w_D (the transpose of the twist map moves the wrench back).
Vector6 dense_damping_reference(const Damping& d, const Vector6& nu_rel) {
  Matrix6 X = Matrix6::Identity();
  X.topRightCorner<3, 3>() = -skew(d.r_D);
  const Vector6 nu_D = X * nu_rel;
  Matrix6 Q = Matrix6::Zero();
  for (int i = 0; i < 6; ++i) Q(i, i) = d.D_quad[i] * std::abs(nu_D[i]);
  Vector6 drag = Vector6::Zero();
  drag.head<3>() = d.drag_norm * nu_D.head<3>().norm() * nu_D.head<3>();
  const Vector6 w_D = -(d.D_lin * nu_D + Q * nu_D + drag);
  return X.transpose() * w_D;
}

TEST(DampingWrench, BothOverloadsEqualTheDenseReference) {
  // damping_wrench (dense D_lin, and diagonal D_lin through its diagonal) and BodyModel::damping
  // against the dense reference above, with r_D ≠ 0 and drag_norm ≠ 0 (and drag_norm = 0).
  std::mt19937 rng(test::kSeed);
  const Environment env;
  for (int k = 0; k < kSamples; ++k) {
    Damping d = random_damping(rng);
    d.drag_norm = k % 5 == 0 ? 0.0 : 1.0 + d.drag_norm;
    const Vector6 nu = test::random_vector6(rng, -2.0, 2.0);
    // dense D_lin
    const Vector6 ref = dense_damping_reference(d, nu);
    EXPECT_MATRIX_NEAR(damping_wrench(d, nu), ref, 1e-12 * (1.0 + ref.norm())) << "sample " << k;
    // diagonal D_lin: the overload with the diagonal does not read d.D_lin
    Damping diag = d;
    diag.D_lin = Matrix6(d.D_lin.diagonal().asDiagonal());
    const Vector6 ref_diag = dense_damping_reference(diag, nu);
    Damping unread = diag;
    unread.D_lin.setConstant(std::numeric_limits<double>::quiet_NaN());
    EXPECT_MATRIX_NEAR(damping_wrench(unread, nu, d.D_lin.diagonal()), ref_diag,
                       1e-12 * (1.0 + ref_diag.norm()))
        << "sample " << k;
    EXPECT_MATRIX_NEAR(damping_wrench(diag, nu), ref_diag, 1e-12 * (1.0 + ref_diag.norm()))
        << "sample " << k;
    // BodyModel::damping, both of its D_lin paths
    BodyParameters p;
    p.damping = k % 2 == 0 ? diag : d;
    const BodyModel body(p, env, "body");
    const Vector6& ref_body = k % 2 == 0 ? ref_diag : ref;
    EXPECT_MATRIX_NEAR(body.damping(nu), ref_body, 1e-12 * (1.0 + ref_body.norm()))
        << "sample " << k;
  }
}

TEST(BodyModel, Eq3BiasEqualsTheSumOfItsDenseTerms) {
  // BodyModel::bias (one pass, coefficient by coefficient) against its terms formed apart with
  // the dense matrices: C_RB(ν) ν + C_A(ν_r) ν_r + M_A [ω × Rᵀv_c; 0] − w_D(ν_r) − g_w(R), for
  // random bodies (full M_A, damping with both D_lin paths, drag, offset r_D), attitudes and
  // currents
  std::mt19937 rng(test::kSeed);
  Environment env;
  for (int k = 0; k < kSamples; ++k) {
    BodyParameters p;
    p.mass = 10.0 + 40.0 * (k % 3);
    p.r_G = test::random_vector3(rng, -0.5, 0.5);
    p.r_B = test::random_vector3(rng, -0.5, 0.5);
    p.I_G = test::random_spd3(rng, 1.0, 10.0);
    p.volume = 0.01 * (1 + k % 4);
    p.M_A = test::random_spd6(rng, 0.01, 30.0);
    p.damping = random_damping(rng);
    if (k % 2 == 0) p.damping.D_lin = Matrix6(p.damping.D_lin.diagonal().asDiagonal());
    if (k % 5 == 0) p.damping.drag_norm = 0.0;
    const BodyModel body(p, env, "body");
    const Matrix3 R = test::random_rotation(rng);
    const Vector3 v_c = test::random_vector3(rng, -1.0, 1.0);
    const Vector6 nu = test::random_vector6(rng, -2.0, 2.0);
    const Vector6 nu_r = relative_twist(nu, R, v_c);
    Vector6 dnu = Vector6::Zero();
    dnu.head<3>() = nu.tail<3>().cross(R.transpose() * v_c);
    const Vector6 expected = coriolis_matrix(body.M_RB, nu) * nu +
                             coriolis_matrix(p.M_A, nu_r) * nu_r + p.M_A * dnu -
                             damping_wrench(p.damping, nu_r) -
                             restoring_wrench(R, body.weight, body.buoyancy, p.r_G, p.r_B);
    const Vector6 b = body.bias(nu, R, v_c);
    EXPECT_MATRIX_NEAR(b, expected, 1e-12 * (1.0 + expected.norm())) << "sample " << k;
    Vector6 into;
    body.bias(nu, R, v_c, into);
    EXPECT_MATRIX_NEAR(into, b, 0.0) << "sample " << k;
  }
}

TEST(DampingWrench, Eq3QuadraticTermScalesQuadraticallyAndLinearTermLinearly) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Damping full = random_damping(rng);
    Damping quad = full;
    quad.D_lin.setZero();
    Damping lin = full;
    lin.D_quad.setZero();
    lin.drag_norm = 0.0;
    const Vector6 nu = test::random_vector6(rng, -2.0, 2.0);
    const double s = 2.5;
    const Vector6 w_q = damping_wrench(quad, nu);
    EXPECT_MATRIX_NEAR(damping_wrench(quad, s * nu), s * s * w_q, 1e-12 * w_q.norm() * s * s)
        << "sample " << k;
    EXPECT_MATRIX_NEAR(damping_wrench(quad, -nu), -w_q, 0.0) << "sample " << k;
    const Vector6 w_l = damping_wrench(lin, nu);
    EXPECT_MATRIX_NEAR(damping_wrench(lin, s * nu), s * w_l, 1e-12 * w_l.norm() * s)
        << "sample " << k;
    // the parts add up
    EXPECT_MATRIX_NEAR(damping_wrench(full, nu), w_q + w_l, 1e-12 * (w_q.norm() + w_l.norm()))
        << "sample " << k;
  }
}

TEST(DampingWrench, KnownValueQuadraticSurgeDrag) {
  // D_quad = [54.1, ...], ν = [−0.5, 0, ...]: f_x = −54.1 |−0.5| (−0.5) = +13.525 N.
  Damping d;
  d.D_quad << 54.1, 702.0, 843.0, 0.0, 3921.0, 3267.0;
  Vector6 nu = Vector6::Zero();
  nu[0] = -0.5;
  Vector6 expected = Vector6::Zero();
  expected[0] = 13.525;
  EXPECT_MATRIX_NEAR(damping_wrench(d, nu), expected, kKnownValueTol);
}

// (h) ---------------------------------------------------------------------------------------

TEST(Current, SecTwoRelativeTwistKnownValue) {
  // ν = [1, 2, 3; 0.1, 0.2, 0.3], R = Rz(90°), v_c = [1, 0, 0] (inertial): Rᵀ v_c = [0, −1, 0],
  // so ν_r = [1, 3, 3; 0.1, 0.2, 0.3] (the angular part is untouched).
  Vector6 nu;
  nu << 1.0, 2.0, 3.0, 0.1, 0.2, 0.3;
  const Matrix3 R = Eigen::AngleAxisd(0.5 * kPi, Vector3::UnitZ()).toRotationMatrix();
  Vector6 expected;
  expected << 1.0, 3.0, 3.0, 0.1, 0.2, 0.3;
  EXPECT_MATRIX_NEAR(relative_twist(nu, R, Vector3(1.0, 0.0, 0.0)), expected, test::kExact);
}

TEST(Current, BodyAtRestFeelsDragAlongTheCurrent) {
  // A paper link (isotropic translational drag at its CoG) at rest in a current, weightless:
  // the force of the water on it, −b (force part), points along v_c in the inertial frame.
  std::mt19937 rng(test::kSeed);
  Environment env;
  env.g = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    const BodyModel link(smart3s_link_body(k % 6, env.rho), env, "link");
    const Matrix3 R = test::random_rotation(rng);
    const Vector3 v_c = test::random_vector3(rng, -0.5, 0.5);
    const Vector6 b = link.bias(Vector6::Zero(), R, v_c);
    const Vector3 f_W = -(R * b.head<3>());
    EXPECT_GT(f_W.dot(v_c), 0.0) << "sample " << k;
    EXPECT_LT(f_W.cross(v_c).norm(), 1e-12 * f_W.norm() * v_c.norm()) << "sample " << k;
    // magnitude: D_s |v_c| + ½ ρ C_D A |v_c|² (case_study_data.md §2)
    const double speed = v_c.norm();
    EXPECT_NEAR(f_W.norm(), 0.4 * speed + 0.5 * 1000.0 * 0.6 * 1.0 * speed * speed, 1e-10)
        << "sample " << k;
  }
}

TEST(Current, BodyMovingWithTheCurrentFeelsNoDrag) {
  // ν = [Rᵀ v_c; 0]: the relative velocity is zero, so damping and C_A vanish; with g = 0 only
  // C_RB(ν) ν = 0 (no rotation) remains.
  std::mt19937 rng(test::kSeed);
  Environment env;
  env.g = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    const BodyModel link(smart3s_link_body(k % 6, env.rho), env, "link");
    const Matrix3 R = test::random_rotation(rng);
    const Vector3 v_c = test::random_vector3(rng, -0.5, 0.5);
    Vector6 nu = Vector6::Zero();
    nu.head<3>() = R.transpose() * v_c;
    EXPECT_MATRIX_NEAR(relative_twist(nu, R, v_c), Vector6::Zero(), test::kExact) << "sample " << k;
    EXPECT_MATRIX_NEAR(link.bias(nu, R, v_c), Vector6::Zero(), 1e-12) << "sample " << k;
  }
}

TEST(Current, SecTwoDynamicsInAUniformCurrentAreGalileanInvariant) {
  // Every water force depends on ν_r = ν − [Rᵀ v_c; 0] only, and gravity not on velocity: seen
  // from a frame drifting with the current the motion is the still-water one. Starting from
  // ν₀ = ν_r + [R₀ᵀ v_c; 0] the run with current must give p(t) = p_still(t) + v_c t, the same
  // attitude and joints, and ν₀(t) − [R₀(t)ᵀ v_c; 0] = ν_still(t). This checks the relative
  // velocity in C_A(ν_r), in D(ν_r) and the M_A [ω × Rᵀ v_c; 0] term of the rotating body.
  // Tolerance: the two RK4 runs differ by their O(dt⁴) truncation errors only (~1e-12 per step).
  constexpr double kGalileanTol = 1e-9;
  ChainParameters p = paper_parameters();
  const Vector3 v_c = p.environment.current_W;
  ASSERT_GT(v_c.norm(), 0.1);
  const ChainModel with_current(p);
  p.environment.current_W.setZero();
  const ChainModel still(p);
  std::mt19937 rng(test::kSeed);
  const VectorX tau = VectorX::Zero(still.n_links());
  const State x_still = moderate_state(rng, still.n_links());
  State x_cur = x_still;
  x_cur.nu0.head<3>() += quat_to_rotation(x_still.Q0).transpose() * v_c;
  Simulator a(still), b(with_current), c(with_current);
  a.set_state(x_still);
  b.set_state(x_cur);
  c.set_state(x_still);
  for (int k = 0; k < 300; ++k) {
    a.step(Vector6::Zero(), tau);
    b.step(Vector6::Zero(), tau);
    c.step(Vector6::Zero(), tau);
  }
  const State& sa = a.state();
  const State& sb = b.state();
  EXPECT_MATRIX_NEAR(sb.p0_W, sa.p0_W + v_c * a.time(), kGalileanTol);
  EXPECT_MATRIX_NEAR(sb.Q0, sa.Q0, kGalileanTol);
  Vector6 nu_rel = sb.nu0;
  nu_rel.head<3>() -= quat_to_rotation(sb.Q0).transpose() * v_c;
  EXPECT_MATRIX_NEAR(nu_rel, sa.nu0, kGalileanTol);
  EXPECT_MATRIX_NEAR(sb.q, sa.q, kGalileanTol);
  EXPECT_MATRIX_NEAR(sb.qdot, sa.qdot, kGalileanTol);
  // the current matters: the still-water initial twist in the current moves differently
  EXPECT_GT(max_abs_diff(c.state(), sa), 1e-4);
}

}  // namespace
}  // namespace uvms::hydrodynamics_test
