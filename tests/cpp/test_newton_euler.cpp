// Tests of dynamics/newton_euler.hpp: inverse dynamics by the recursions (1), (2), (5), the mass
// matrix by composite inertias and forward dynamics by the articulated-body algorithm, checked
// against each other, against the kinetic energy and against a one-link case worked by hand.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>

#include "support/expect.hpp"
#include "support/random.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/dynamics/newton_euler.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/spatial/quaternion.hpp"

namespace uvms::newton_euler_test {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ABA ∘ RNEA: the accelerations come back through a solve with the system inertia, whose
// condition number is below ~1e6 here; 1e-9 relative leaves three digits of margin over eps·cond.
constexpr double kRoundTripRelTol = 1e-9;

// H ζ̇ + c against inverse dynamics: the same sums in a different order, relative to |h|.
constexpr double kLinearityRelTol = 1e-11;

// Energies of O(1e2-1e4) J from sums of O(10) products: relative round-off.
constexpr double kEnergyRelTol = 1e-12;

// Hand-worked values against a 6x6 recursion: a few ulps of O(100) N, N m.
constexpr double kKnownValueTol = 1e-10;

/// Random body parameters, with water terms (added mass, damping) when `water`.
BodyParameters random_body(std::mt19937& rng, const std::string& name, bool water, double mass_lo,
                           double mass_hi) {
  std::uniform_real_distribution<double> mass(mass_lo, mass_hi);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  BodyParameters b;
  b.name = name;
  b.mass = mass(rng);
  b.r_G = test::random_vector3(rng, -0.3, 0.3);
  b.I_G = test::random_spd3(rng, 0.05, 1.0) * (b.mass / mass_lo);
  b.volume = b.mass / 1000.0 * (0.5 + unit(rng));
  b.r_B = test::random_vector3(rng, -0.3, 0.3);
  if (water) {
    b.M_A = test::random_spd6(rng, 0.01, 0.5) * (b.mass / mass_lo);
    b.damping.D_lin = test::random_spd6(rng, 0.1, 5.0);
    b.damping.D_quad = test::random_vector6(rng, 0.0, 3.0);
    b.damping.drag_norm = 2.0 * unit(rng);
    b.damping.r_D = test::random_vector3(rng, -0.3, 0.3);
  }
  return b;
}

/// A chain of n links with random DH rows (about a third prismatic), random mount and tool,
/// random inertias and, when `water`, added mass, damping, friction and a current.
ChainParameters random_chain(std::mt19937& rng, int n, bool water) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> length(-0.8, 0.8);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  ChainParameters p;
  p.name = "random_" + std::to_string(n);
  p.environment.rho = water ? 1000.0 : 0.0;
  if (water) p.environment.current_W = test::random_vector3(rng, -0.5, 0.5);
  p.vehicle = random_body(rng, "vehicle", water, 50.0, 200.0);
  p.mount.R = test::random_rotation(rng);
  p.mount.r = test::random_vector3(rng);
  for (int i = 0; i < n; ++i) {
    JointParameters j;
    j.type = unit(rng) < 0.35 ? JointType::Prismatic : JointType::Revolute;
    j.a = length(rng);
    j.alpha = angle(rng);
    j.d = length(rng);
    j.theta = angle(rng);
    j.friction = water ? 2.0 * unit(rng) : 0.0;
    p.joints.push_back(j);
    p.links.push_back(random_body(rng, "link" + std::to_string(i + 1), water, 0.5, 5.0));
  }
  p.tool.R = test::random_rotation(rng);
  p.tool.r = test::random_vector3(rng, -0.5, 0.5);
  return p;
}

/// A random state: any pose, twist and joint rates of O(1), joints within ±π (rad or m).
State random_state(std::mt19937& rng, const ChainModel& model) {
  const int n = model.n_links();
  State x(n);
  x.p0_W = test::random_vector3(rng, -10.0, 10.0);
  x.Q0 = quat_to_wxyz(test::random_unit_quaternion(rng));
  x.nu0 = test::random_vector6(rng);
  x.q = test::random_vector(rng, n, -kPi, kPi);
  x.qdot = test::random_vector(rng, n);
  return x;
}

VectorX zeta_of(const State& x) {
  VectorX zeta(6 + x.qdot.size());
  zeta << x.nu0, x.qdot;
  return zeta;
}

/// |a − b| / max(|b|, 1).
double relative_error(const VectorX& a, const VectorX& b) {
  return (a - b).norm() / std::max(b.norm(), 1.0);
}

/// Checks forward_dynamics(inverse_dynamics(ζ̇)) = ζ̇ for `samples` random states.
void expect_aba_inverts_rnea(const ChainModel& model, std::mt19937& rng, int samples,
                             const std::string& label) {
  ChainData data(model);
  const int n = model.n_links();
  for (int k = 0; k < samples; ++k) {
    const State x = random_state(rng, model);
    const Vector6 nu0_dot = test::random_vector6(rng);
    const VectorX qddot = test::random_vector(rng, n);
    const VectorX h = inverse_dynamics(model, data, x, nu0_dot, qddot);
    const Vector6 h0 = h.head<6>();
    const VectorX tau = h.tail(n);
    forward_dynamics(model, data, x, h0, tau);
    VectorX expected(6 + n), got(6 + n);
    expected << nu0_dot, qddot;
    got << data.nu0_dot, data.qddot;
    EXPECT_LT(relative_error(got, expected), kRoundTripRelTol)
        << label << " sample " << k << "\n expected " << expected.transpose() << "\n got      "
        << got.transpose();
  }
}

TEST(NewtonEuler, Eq1Eq5AbaInvertsRneaOnPaperModel) {
  // the case study with water, added mass, damping, friction and the current of Eq. (19)
  const ChainModel model(paper_parameters());
  ASSERT_GT(model.environment().current_W.norm(), 0.0);
  std::mt19937 rng(test::kSeed);
  expect_aba_inverts_rnea(model, rng, 100, "paper");
}

TEST(NewtonEuler, Eq1Eq5AbaInvertsRneaOnRandomChains) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 48; ++k) {
    const int n = 1 + k % 12;
    const bool water = k % 4 != 3;
    const ChainModel model(random_chain(rng, n, water));
    expect_aba_inverts_rnea(model, rng, 3,
                            "chain " + std::to_string(k) + " (n = " + std::to_string(n) +
                                (water ? ", wet)" : ", dry)"));
  }
}

TEST(NewtonEuler, Eq1Eq5AbaInvertsRneaOnVehicleAlone) {
  // n = 0: the vehicle's own equation (3), M ν̇ + b = h₀
  std::mt19937 rng(test::kSeed);
  const ChainModel model(random_chain(rng, 0, true));
  expect_aba_inverts_rnea(model, rng, 20, "vehicle only");
  ChainData data(model);
  const State x = random_state(rng, model);
  const Vector6 nu0_dot = test::random_vector6(rng);
  const VectorX h = inverse_dynamics(model, data, x, nu0_dot, VectorX(0));
  const Vector6 expected =
      model.body(0).M * nu0_dot +
      model.body(0).bias(x.nu0, quat_to_rotation(x.Q0), model.environment().current_W);
  EXPECT_MATRIX_NEAR(h, expected, kKnownValueTol);
}

TEST(NewtonEuler, MassMatrixIsSymmetricPositiveDefinite) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 40; ++k) {
    const ChainModel model(k == 0 ? paper_parameters() : random_chain(rng, 1 + k % 12, k % 2 == 1));
    ChainData data(model);
    const State x = random_state(rng, model);
    const MatrixX H = mass_matrix(model, data, x);
    ASSERT_EQ(H.rows(), model.nv());
    ASSERT_EQ(H.cols(), model.nv());
    EXPECT_MATRIX_NEAR(H, H.transpose(), 1e-12 * H.norm()) << "sample " << k;
    const Eigen::SelfAdjointEigenSolver<MatrixX> es(0.5 * (H + H.transpose()));
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "sample " << k;
  }
}

TEST(NewtonEuler, Eq8MassMatrixTimesAccelerationPlusBiasIsInverseDynamics) {
  // h = H ζ̇ + c with c = inverse dynamics at zero acceleration
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 25; ++k) {
    const ChainModel model(k == 0 ? paper_parameters() : random_chain(rng, 1 + k % 12, true));
    const int n = model.n_links();
    ChainData data(model);
    const State x = random_state(rng, model);
    const VectorX c = inverse_dynamics(model, data, x, Vector6::Zero(), VectorX::Zero(n));
    const Vector6 nu0_dot = test::random_vector6(rng);
    const VectorX qddot = test::random_vector(rng, n);
    const VectorX h = inverse_dynamics(model, data, x, nu0_dot, qddot);
    VectorX zeta_dot(6 + n);
    zeta_dot << nu0_dot, qddot;
    const MatrixX H = mass_matrix(model, data, x);
    EXPECT_LT(relative_error(H * zeta_dot + c, h), kLinearityRelTol) << "sample " << k;
  }
}

TEST(NewtonEuler, MassMatrixColumnsAreUnitAccelerationInverseDynamics) {
  // H e_k = ID(x, e_k) − ID(x, 0)
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 13; ++k) {
    const ChainModel model(k == 0 ? paper_parameters() : random_chain(rng, k, true));
    const int n = model.n_links();
    ChainData data(model);
    const State x = random_state(rng, model);
    const VectorX c = inverse_dynamics(model, data, x, Vector6::Zero(), VectorX::Zero(n));
    const MatrixX H = mass_matrix(model, data, x);
    for (int col = 0; col < 6 + n; ++col) {
      VectorX e = VectorX::Zero(6 + n);
      e[col] = 1.0;
      const Vector6 nu0_dot = e.head<6>();
      const VectorX qddot = e.tail(n);
      const VectorX column = inverse_dynamics(model, data, x, nu0_dot, qddot) - c;
      EXPECT_MATRIX_NEAR(H.col(col), column, 1e-10 * std::max(1.0, c.norm()))
          << "sample " << k << " column " << col;
    }
  }
}

TEST(NewtonEuler, KineticEnergyOfMassMatrixEqualsBodySumOnDryModel) {
  // ½ ζᵀ H ζ = Σ_i ½ ν_iᵀ M_RB,i ν_i (rigid-body part, make_dry: no added mass).
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 20; ++k) {
    const ChainModel model(k == 0 ? make_dry(paper_parameters())
                                  : make_dry(random_chain(rng, 1 + k % 12, true)));
    ChainData data(model);
    const State x = random_state(rng, model);
    const MatrixX H = mass_matrix(model, data, x);
    const VectorX zeta = zeta_of(x);
    update_state_terms(model, data, x);
    const double T = kinetic_energy(model, data);
    EXPECT_GT(T, 0.0) << "sample " << k;
    EXPECT_NEAR(0.5 * zeta.dot(H * zeta), T, kEnergyRelTol * T) << "sample " << k;
  }
}

TEST(NewtonEuler, KineticEnergyOfMassMatrixIncludesAddedMassAtZeroCurrent) {
  // With water and no current, ν_r = ν and H carries M_RB + M_A.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 20; ++k) {
    ChainParameters p = k == 0 ? paper_parameters() : random_chain(rng, 1 + k % 12, true);
    p.environment.current_W.setZero();
    const ChainModel model(p);
    const ChainModel dry(make_dry(p));
    ChainData data(model), data_dry(dry);
    const State x = random_state(rng, model);
    const MatrixX H = mass_matrix(model, data, x);
    const VectorX zeta = zeta_of(x);
    update_state_terms(model, data, x);
    update_state_terms(dry, data_dry, x);
    const double T = kinetic_energy(model, data);
    EXPECT_NEAR(0.5 * zeta.dot(H * zeta), T, kEnergyRelTol * T) << "sample " << k;
    // the added fluid carries energy: the wet value exceeds the dry one
    EXPECT_GT(T, kinetic_energy(dry, data_dry) * (1.0 + 1e-6)) << "sample " << k;
  }
}

/// One revolute link on a vehicle: the base frame "0" is mounted so that its z axis (the joint
/// axis) is the vehicle's y axis (horizontal for an upright vehicle), x_0 forward, y_0 up (−z).
/// The link frame sits a along x_1; the centre of gravity is r_G in frame 1.
struct Pendulum {
  double m = 12.0;                         // [kg]
  double a = 0.8;                          // [m]
  Vector3 r_G = Vector3(-0.3, 0.1, 0.05);  // [m], frame 1
  Vector3 r_B = Vector3(0.2, -0.05, 0.0);  // [m], frame 1
  double volume = 4e-3;                    // [m³]
  Matrix3 I_G = Vector3(0.3, 0.4, 0.5).asDiagonal();

  ChainParameters parameters(double rho, double g) const {
    ChainParameters p;
    p.environment.rho = rho;
    p.environment.g = g;
    p.vehicle.mass = 50.0;
    p.vehicle.volume = 0.05;
    p.mount.R = Eigen::AngleAxisd(-0.5 * kPi, Vector3::UnitX()).toRotationMatrix();
    p.mount.r = Vector3(0.4, -0.2, 0.6);
    JointParameters j;
    j.a = a;
    p.joints.push_back(j);
    BodyParameters b;
    b.mass = m;
    b.r_G = r_G;
    b.r_B = r_B;
    b.volume = volume;
    b.I_G = I_G;
    p.links.push_back(b);
    return p;
  }
};

TEST(NewtonEuler, Eq5KnownValueTorqueHoldingAPendulumAgainstGravityAndBuoyancy) {
  // At rest with zero accelerations the joint must cancel the moment of weight and buoyancy about
  // the horizontal axis. A point at (a + r_x) x_1 + r_y y_1 from the axis has the forward
  // (horizontal) offset (a + r_x) cos q − r_y sin q; weight m g down at it makes the moment
  // −m g · offset about +y, so τ = W ((a + r_Gx) cos q − r_Gy sin q) − B ((a + r_Bx) cos q −
  // r_By sin q), with W = m g, B = ρ V g. The vehicle must supply −(total weight − buoyancy) ez
  // and the opposite of the moment of the link's weight and buoyancy about its origin.
  const Pendulum pend;
  for (const double rho : {0.0, 1000.0}) {
    const double g = 9.81;
    const ChainModel model(pend.parameters(rho, g));
    ChainData data(model);
    const double W = pend.m * g, B = rho * pend.volume * g;
    const double W0 = 50.0 * g, B0 = rho * 0.05 * g;
    for (const double q : {-2.5, -1.0, 0.0, 0.3, 1.2, 3.0}) {
      State x(1);
      x.p0_W = Vector3(3.0, -1.0, 20.0);
      x.q[0] = q;
      const VectorX h = inverse_dynamics(model, data, x, Vector6::Zero(), VectorX::Zero(1));
      const double c = std::cos(q), s = std::sin(q);
      const double tau = W * ((pend.a + pend.r_G.x()) * c - pend.r_G.y() * s) -
                         B * ((pend.a + pend.r_B.x()) * c - pend.r_B.y() * s);
      EXPECT_NEAR(h[6], tau, kKnownValueTol) << "rho " << rho << " q " << q;
      // positions of CoG and CoB in the vehicle frame, built with Eigen's elementary rotations
      const Matrix3 R01 =
          model.parameters().mount.R * Eigen::AngleAxisd(q, Vector3::UnitZ()).toRotationMatrix();
      const Vector3 p_G = model.parameters().mount.r + R01 * (Vector3(pend.a, 0, 0) + pend.r_G);
      const Vector3 p_B = model.parameters().mount.r + R01 * (Vector3(pend.a, 0, 0) + pend.r_B);
      Vector6 h0;
      h0 << -(W + W0 - B - B0) * kZ, -(p_G.cross(W * kZ) - p_B.cross(B * kZ));
      EXPECT_MATRIX_NEAR(h.head<6>(), h0, kKnownValueTol) << "rho " << rho << " q " << q;
    }
  }
}

TEST(NewtonEuler, Eq5KnownValueTorqueToAccelerateAPendulumIsAxisInertiaTimesQddot) {
  // g = 0, dry, vehicle held still: τ = (I_G,zz + m ((a + r_Gx)² + r_Gy²)) q̈ (parallel axes).
  const Pendulum pend;
  const ChainModel model(pend.parameters(0.0, 0.0));
  ChainData data(model);
  const double I_axis =
      pend.I_G(2, 2) + pend.m * (std::pow(pend.a + pend.r_G.x(), 2) + std::pow(pend.r_G.y(), 2));
  for (const double q : {-1.0, 0.0, 2.0}) {
    State x(1);
    x.q[0] = q;
    const VectorX qddot = VectorX::Constant(1, 1.7);
    const VectorX h = inverse_dynamics(model, data, x, Vector6::Zero(), qddot);
    EXPECT_NEAR(h[6], I_axis * 1.7, kKnownValueTol) << "q " << q;
    // and forward dynamics with the vehicle free: the vehicle recoils, so q̈ exceeds τ / I_axis
    forward_dynamics(model, data, x, Vector6::Zero(), VectorX::Constant(1, I_axis));
    EXPECT_GT(data.qddot[0], 1.0) << "q " << q;
  }
}

TEST(NewtonEuler, Eq1KnownValueVehicleSuppliesTheCentripetalForceOfASpinningLink) {
  // g = 0, dry, vehicle still, q̇ = ω constant: no torque is needed about the fixed axis, and the
  // vehicle must supply the link's centripetal force m a_G, a_G = −ω² (CoG offset ⊥ the axis).
  const Pendulum pend;
  const ChainModel model(pend.parameters(0.0, 0.0));
  ChainData data(model);
  const double omega = 1.3;
  for (const double q : {-1.0, 0.0, 2.0}) {
    State x(1);
    x.q[0] = q;
    x.qdot[0] = omega;
    const VectorX h = inverse_dynamics(model, data, x, Vector6::Zero(), VectorX::Zero(1));
    EXPECT_NEAR(h[6], 0.0, kKnownValueTol) << "q " << q;
    const Matrix3 R01 =
        model.parameters().mount.R * Eigen::AngleAxisd(q, Vector3::UnitZ()).toRotationMatrix();
    Vector3 offset = R01 * (Vector3(pend.a, 0, 0) + pend.r_G);  // from o_0, vehicle frame
    const Vector3 axis = model.parameters().mount.R.col(2);
    offset -= axis.dot(offset) * axis;
    EXPECT_MATRIX_NEAR(h.head<3>(), -pend.m * omega * omega * offset, kKnownValueTol) << "q " << q;
  }
}

}  // namespace
}  // namespace uvms::newton_euler_test
