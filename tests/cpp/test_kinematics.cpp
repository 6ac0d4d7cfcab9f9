// Tests of dynamics/kinematics.hpp: the standard-DH transforms, the twist recursion (2) and the
// system Jacobian of Eq. (7), against Eigen's elementary transforms and finite differences of the
// forward kinematics, on the paper model and on random chains.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "support/expect.hpp"
#include "support/numdiff.hpp"
#include "support/random.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/spatial/quaternion.hpp"

namespace uvms::kinematics_test {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Products of a handful of rotations with O(1) translations: a few ulps of O(1) entries.
constexpr double kPoseTol = 1e-12;

// Central differences with h = 1e-6 of poses whose positions reach ~20 m: rounding
// eps·20/h ~ 4e-9 and truncation ~|f'''| h² ~ 1e-10 per entry, so 1e-7 has a wide margin.
constexpr double kFdTol = 1e-7;

// J ζ against the recursion: two O(n) sums of O(10) terms, round-off only.
constexpr double kRecursionTol = 1e-11;

/// Random body parameters that pass validation (used here only for their kinematic role).
BodyParameters random_body(std::mt19937& rng, const std::string& name) {
  std::uniform_real_distribution<double> mass(0.5, 10.0);
  BodyParameters b;
  b.name = name;
  b.mass = mass(rng);
  b.r_G = test::random_vector3(rng, -0.3, 0.3);
  b.I_G = test::random_spd3(rng, 0.05, 1.0);
  b.volume = b.mass / 1000.0;
  b.r_B = test::random_vector3(rng, -0.3, 0.3);
  return b;
}

/// A chain of n links with random standard-DH rows (about a third prismatic), random joint
/// offsets and a random mount and tool.
ChainParameters random_chain(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> length(-0.8, 0.8);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  ChainParameters p;
  p.name = "random_" + std::to_string(n);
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
    p.joints.push_back(j);
    p.links.push_back(random_body(rng, "link" + std::to_string(i + 1)));
  }
  p.tool.R = test::random_rotation(rng);
  p.tool.r = test::random_vector3(rng, -0.5, 0.5);
  return p;
}

/// A random state: position within 10 m, any attitude, joints within ±π (rad or m).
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

/// Rotation vector of a rotation matrix (the inverse of exp on SO(3)).
Vector3 log_so3(const Matrix3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

/// The perturbed configuration of Eq. (6)'s ζ direction δ: p += R δv, Q ⊗ exp(δω), q += δq.
void perturb(const State& x, const Eigen::VectorXd& delta, Vector3& p, Vector4& Q, VectorX& q) {
  const Matrix3 R0 = quat_to_rotation(x.Q0);
  p = x.p0_W + R0 * delta.head<3>();
  Q = quat_multiply(x.Q0, quat_exp(delta.segment<3>(3)));
  q = x.q + delta.tail(x.q.size());
}

/// Central-difference Jacobian of frame `frame`'s pose w.r.t. δ, as the body-frame twist
/// [R_fᵀ ṗ_f; ω_f^f] (6 × (6+n)).
Eigen::MatrixXd numerical_body_jacobian(const ChainModel& model, const State& x, int frame) {
  ChainData data(model);
  forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
  const Transform T0 = data.T_W[frame];
  const auto pose = [&](const Eigen::VectorXd& delta) -> Eigen::VectorXd {
    Vector3 p;
    Vector4 Q;
    VectorX q;
    perturb(x, delta, p, Q, q);
    forward_kinematics(model, data, p, Q, q);
    const Transform& T = data.T_W[frame];
    Vector6 out;
    out.head<3>() = T0.R.transpose() * (T.r - T0.r);
    out.tail<3>() = log_so3(T0.R.transpose() * T.R);
    return out;
  };
  return test::central_difference(pose, Eigen::VectorXd::Zero(model.nv()));
}

/// Central-difference Jacobian of the inertial end-effector position and rotation vector,
/// [ṗ_e; ω_e] in the inertial frame (6 × (6+n)).
Eigen::MatrixXd numerical_world_jacobian(const ChainModel& model, const State& x) {
  ChainData data(model);
  const int e = model.n_links() + 1;
  forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
  const Transform T0 = data.T_W[e];
  const auto pose = [&](const Eigen::VectorXd& delta) -> Eigen::VectorXd {
    Vector3 p;
    Vector4 Q;
    VectorX q;
    perturb(x, delta, p, Q, q);
    forward_kinematics(model, data, p, Q, q);
    const Transform& T = data.T_W[e];
    Vector6 out;
    out.head<3>() = T.r - T0.r;
    out.tail<3>() = log_so3(T.R * T0.R.transpose());
    return out;
  };
  return test::central_difference(pose, Eigen::VectorXd::Zero(model.nv()));
}

VectorX zeta_of(const State& x) {
  VectorX zeta(6 + x.qdot.size());
  zeta << x.nu0, x.qdot;
  return zeta;
}

TEST(Kinematics, DhTransformIsRzTzTxRx) {
  // A_i = Rz(θ) Tz(d) Tx(a) Rx(α) with θ or d carrying q, built from Eigen's elementary transforms.
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::uniform_real_distribution<double> length(-2.0, 2.0);
  for (int k = 0; k < 200; ++k) {
    JointParameters j;
    j.type = k % 2 == 0 ? JointType::Revolute : JointType::Prismatic;
    j.a = length(rng);
    j.alpha = angle(rng);
    j.d = length(rng);
    j.theta = angle(rng);
    const double q = j.type == JointType::Revolute ? angle(rng) : length(rng);
    const double theta = j.theta + (j.type == JointType::Revolute ? q : 0.0);
    const double d = j.d + (j.type == JointType::Prismatic ? q : 0.0);
    const Eigen::Isometry3d A = Eigen::Isometry3d(Eigen::AngleAxisd(theta, Vector3::UnitZ())) *
                                Eigen::Translation3d(0.0, 0.0, d) *
                                Eigen::Translation3d(j.a, 0.0, 0.0) *
                                Eigen::AngleAxisd(j.alpha, Vector3::UnitX());
    EXPECT_MATRIX_NEAR(dh_transform(j, q).matrix(), A.matrix(), kPoseTol) << "sample " << k;
  }
}

TEST(Kinematics, ForwardKinematicsComposesMountJointsAndTool) {
  // T_e = T_0 · mount · A_1 ⋯ A_n · tool, with 4x4 homogeneous matrices.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 50; ++k) {
    const ChainModel model(random_chain(rng, 1 + k % 12));
    const State x = random_state(rng, model);
    ChainData data(model);
    forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = quat_from_wxyz(x.Q0).toRotationMatrix();
    T.topRightCorner<3, 1>() = x.p0_W;
    EXPECT_MATRIX_NEAR(data.T_W[0].matrix(), T, kPoseTol) << "sample " << k;
    T = T * model.parameters().mount.matrix();
    for (int i = 1; i <= model.n_links(); ++i) {
      T = T * dh_transform(model.joint(i), x.q[i - 1]).matrix();
      EXPECT_MATRIX_NEAR(data.T_W[i].matrix(), T, 1e-11) << "sample " << k << " body " << i;
    }
    T = T * model.parameters().tool.matrix();
    EXPECT_MATRIX_NEAR(data.T_W[model.n_links() + 1].matrix(), T, 1e-11) << "sample " << k;
  }
}

TEST(Kinematics, Eq7JacobianMatchesFiniteDifferencesOnPaperModel) {
  const ChainModel model(paper_parameters());
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 20; ++k) {
    const State x = random_state(rng, model);
    ChainData data(model);
    forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
    const MatrixX J = jacobian(model, data);
    ASSERT_EQ(J.rows(), 6);
    ASSERT_EQ(J.cols(), 12);
    EXPECT_MATRIX_NEAR(J, numerical_body_jacobian(model, x, model.n_links() + 1), kFdTol)
        << "sample " << k;
  }
}

TEST(Kinematics, Eq7JacobianMatchesFiniteDifferencesOnRandomChains) {
  // 1..12 links, revolute and prismatic joints, random DH rows, mount and tool.
  std::mt19937 rng(test::kSeed);
  int n_prismatic = 0;
  for (int k = 0; k < 36; ++k) {
    const int n = 1 + k % 12;
    const ChainModel model(random_chain(rng, n));
    for (int i = 1; i <= n; ++i) n_prismatic += model.joint(i).type == JointType::Prismatic;
    const State x = random_state(rng, model);
    ChainData data(model);
    forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
    const MatrixX J = jacobian(model, data);
    EXPECT_MATRIX_NEAR(J, numerical_body_jacobian(model, x, n + 1), kFdTol)
        << "sample " << k << " (n = " << n << ")";
  }
  EXPECT_GT(n_prismatic, 15) << "the sample must exercise prismatic joints";
}

TEST(Kinematics, Eq2BodyTwistsMatchFiniteDifferencesOfBodyPoses) {
  // ν_i^i from the recursion (2) is the body-frame velocity of frame i along ζ.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 12; ++k) {
    const int n = 1 + k % 12;
    const ChainModel model(random_chain(rng, n));
    const State x = random_state(rng, model);
    const VectorX zeta = zeta_of(x);
    ChainData data(model);
    forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
    forward_velocity(model, data, x.nu0, x.qdot);
    for (int i = 0; i <= n; ++i) {
      const Eigen::MatrixXd Ji = numerical_body_jacobian(model, x, i);
      EXPECT_MATRIX_NEAR(data.nu[i], Ji * zeta, kFdTol * 10.0) << "sample " << k << " body " << i;
    }
  }
}

TEST(Kinematics, Eq2Eq7RecursionEqualsJacobianTimesZeta) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 100; ++k) {
    const ChainModel model(k == 0 ? paper_parameters() : random_chain(rng, 1 + k % 12));
    const State x = random_state(rng, model);
    ChainData data(model);
    forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
    forward_velocity(model, data, x.nu0, x.qdot);
    const Vector6 nu_e = end_effector_twist(model, data);
    const MatrixX& J = jacobian(model, data);
    EXPECT_MATRIX_NEAR(nu_e, J * zeta_of(x), kRecursionTol) << "sample " << k;
  }
}

TEST(Kinematics, Eq7WorldJacobianIsBlockDiagonalRotationOfJ) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 24; ++k) {
    const ChainModel model(k == 0 ? paper_parameters() : random_chain(rng, 1 + k % 12));
    const State x = random_state(rng, model);
    ChainData data(model);
    forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
    MatrixX J_W(6, model.nv());
    jacobian_world(model, data, J_W);
    const MatrixX J = jacobian(model, data);
    const Matrix3& R_e = data.T_W[model.n_links() + 1].R;
    MatrixX expected(6, model.nv());
    expected.topRows<3>() = R_e * J.topRows<3>();
    expected.bottomRows<3>() = R_e * J.bottomRows<3>();
    EXPECT_MATRIX_NEAR(J_W, expected, kRecursionTol) << "sample " << k;
    // jacobian_world_joints writes the same joint columns, bit for bit, and nothing else
    MatrixX J_joints = MatrixX::Constant(6, model.nv(), std::numeric_limits<double>::quiet_NaN());
    jacobian_world_joints(model, data, J_joints);
    EXPECT_TRUE(J_joints.leftCols<6>().array().isNaN().all()) << "sample " << k;
    EXPECT_EQ(J_joints.rightCols(model.n_links()), J_W.rightCols(model.n_links()))
        << "sample " << k;
    // and, independently, [ṗ_e; ω_e] in the inertial frame by finite differences
    EXPECT_MATRIX_NEAR(J_W, numerical_world_jacobian(model, x), kFdTol) << "sample " << k;
  }
}

TEST(Kinematics, Eq2JointAxisInFrameIHasNoXComponents) {
  // z_{i-1}^i = [z × p; z] (revolute) or [z; 0] (prismatic), z = [0, sin α, cos α] and
  // p = o_{i-1} → o_i = [a, d sin α, d cos α] in frame i: coefficients 0 and 3 are exactly zero
  // (forward_dynamics skips them), the others equal the formula.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 12; ++k) {
    const ChainModel model(random_chain(rng, 1 + k));
    for (int i = 1; i <= model.n_links(); ++i) {
      const JointParameters& j = model.joint(i);
      const Vector3 z(0.0, std::sin(j.alpha), std::cos(j.alpha));
      Vector6 expected = Vector6::Zero();
      if (j.type == JointType::Revolute) {
        expected << z.cross(Vector3(j.a, j.d * z[1], j.d * z[2])), z;
      } else {
        expected.head<3>() = z;
      }
      const Vector6& axis = model.joint_axis(i);
      EXPECT_EQ(axis[0], 0.0) << "chain " << k << " joint " << i;
      EXPECT_EQ(axis[3], 0.0) << "chain " << k << " joint " << i;
      EXPECT_MATRIX_NEAR(axis, expected, 1e-15) << "chain " << k << " joint " << i;
    }
  }
}

TEST(Kinematics, Eq2JointAxisIsTheTwistOfAUnitJointRate) {
  // Column 6+i-1 of J with the vehicle at rest: joint i alone moving at unit rate. For revolute
  // joints the end effector's linear velocity is z × (p_e − o_{i−1}) in the inertial frame.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 30; ++k) {
    const int n = 1 + k % 12;
    const ChainModel model(random_chain(rng, n));
    const State x = random_state(rng, model);
    ChainData data(model);
    forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
    MatrixX J_W(6, model.nv());
    jacobian_world(model, data, J_W);
    const Vector3 p_e = data.T_W[n + 1].r;
    for (int i = 1; i <= n; ++i) {
      const Vector3 z = data.T_W[i - 1].R.col(2);
      const Vector3 o = data.T_W[i - 1].r;
      // frame "0" of the DH chain is the mount, not the vehicle frame
      const Vector3 z_im1 = i == 1 ? Vector3(data.T_W[0].R * model.parameters().mount.R.col(2)) : z;
      const Vector3 o_im1 =
          i == 1 ? Vector3(data.T_W[0].r + data.T_W[0].R * model.parameters().mount.r) : o;
      Vector6 expected;
      if (model.joint(i).type == JointType::Revolute) {
        expected << z_im1.cross(p_e - o_im1), z_im1;
      } else {
        expected << z_im1, Vector3::Zero();
      }
      EXPECT_MATRIX_NEAR(J_W.col(5 + i), expected, 1e-11) << "sample " << k << " joint " << i;
    }
  }
}

}  // namespace
}  // namespace uvms::kinematics_test
