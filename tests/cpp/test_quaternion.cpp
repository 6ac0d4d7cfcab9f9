// Tests of spatial/quaternion.hpp: unit quaternions Q = {η, ε}, scalar first (paper Sec. 1),
// against Eigen's AngleAxis/Quaternion as an independent implementation.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "support/expect.hpp"
#include "support/numdiff.hpp"
#include "support/random.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/spatial/skew.hpp"

namespace uvms::quaternion_test {
namespace {

constexpr int kSamples = 100;
constexpr double kPi = 3.14159265358979323846;

// Rotation matrices and quaternion products of unit quaternions: a few ulps of O(1) entries.
constexpr double kRotTol = 1e-12;

// Central differences with h = 1e-6 of a smooth O(1) function (see support/numdiff.hpp).
constexpr double kNumDiffTol = 1e-8;

/// Random unit axis and angle in (-π, π).
void random_axis_angle(std::mt19937& rng, Vector3& axis, double& angle) {
  axis = test::random_vector3(rng);
  while (axis.norm() < 1e-3) axis = test::random_vector3(rng);
  axis.normalize();
  std::uniform_real_distribution<double> dist(-kPi, kPi);
  angle = dist(rng);
}

/// Scalar-first quaternion of a random rotation, written as a Vector4 by hand.
Vector4 random_quat(std::mt19937& rng) {
  const Eigen::Quaterniond q = test::random_unit_quaternion(rng);
  return Vector4(q.w(), q.x(), q.y(), q.z());
}

TEST(Quaternion, ScalarFirstOrderingAtTheBoundary) {
  // [η, ε] = [w, x, y, z]: the four distinct values must land in the named Eigen slots.
  const Vector4 q(0.1, 0.2, 0.3, 0.4);
  const Eigen::Quaterniond e = quat_from_wxyz(q);
  EXPECT_EQ(e.w(), 0.1);
  EXPECT_EQ(e.x(), 0.2);
  EXPECT_EQ(e.y(), 0.3);
  EXPECT_EQ(e.z(), 0.4);
  EXPECT_MATRIX_NEAR(quat_to_wxyz(e), q, 0.0);
  EXPECT_MATRIX_NEAR(quat_identity(), Vector4(1.0, 0.0, 0.0, 0.0), 0.0);
}

TEST(Quaternion, KnownValueQuarterTurnAboutZ) {
  // 90° about z: Q = [cos 45°, 0, 0, sin 45°], R maps x to y and y to −x (worked by hand).
  const double c = std::sqrt(0.5);
  const Vector4 q(c, 0.0, 0.0, c);
  Matrix3 expected;
  expected << 0.0, -1.0, 0.0,  //
      1.0, 0.0, 0.0,           //
      0.0, 0.0, 1.0;
  EXPECT_MATRIX_NEAR(quat_to_rotation(q), expected, kRotTol);
  EXPECT_MATRIX_NEAR(quat_from_axis_angle(Vector3::UnitZ(), 0.5 * kPi), q, kRotTol);
  EXPECT_MATRIX_NEAR(rotation_to_quat(expected), q, kRotTol);
}

TEST(Quaternion, RotationMatchesEigenAngleAxis) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    Vector3 axis;
    double angle = 0.0;
    random_axis_angle(rng, axis, angle);
    // Q = {cos(θ/2), sin(θ/2) axis}, built by hand, scalar first
    Vector4 q;
    q[0] = std::cos(0.5 * angle);
    q.tail<3>() = std::sin(0.5 * angle) * axis;
    const Matrix3 R_ref = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    EXPECT_MATRIX_NEAR(quat_to_rotation(q), R_ref, kRotTol) << "sample " << k;
    EXPECT_MATRIX_NEAR(quat_from_axis_angle(axis, angle), q, kRotTol) << "sample " << k;
    EXPECT_MATRIX_NEAR(quat_exp(angle * axis), q, kRotTol) << "sample " << k;
    // the axis need not be unit for quat_from_axis_angle
    EXPECT_MATRIX_NEAR(quat_from_axis_angle(3.0 * axis, angle), q, kRotTol) << "sample " << k;
  }
}

TEST(Quaternion, RotationToQuatMatchesEigenOnEveryBranchOfShepperd) {
  // rotation_to_quat picks its pivot from the trace or the largest diagonal entry: rotations by
  // angles near π about axes near x, y and z take each of the four branches (and the trace = −1
  // boundary at exactly π), compared with Eigen's Quaterniond(Matrix3) as the oracle
  const auto oracle = [](const Matrix3& R) {
    Eigen::Quaterniond q(R);
    q.normalize();
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    return Vector4(q.w(), q.x(), q.y(), q.z());
  };
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> tilt(-0.2, 0.2);
  int branches[4] = {0, 0, 0, 0};
  for (int k = 0; k < 400; ++k) {
    const int axis_index = k % 4;  // 3 = a random axis at a random angle (trace branch mostly)
    Vector3 axis;
    double angle;
    if (axis_index == 3) {
      random_axis_angle(rng, axis, angle);
    } else {
      axis = Vector3::Unit(axis_index) + Vector3(tilt(rng), tilt(rng), tilt(rng));
      axis.normalize();
      angle = k < 12 ? kPi : kPi - 0.3 * std::abs(tilt(rng));
    }
    const Matrix3 R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Vector4 q = rotation_to_quat(R);
    const Vector4 expected = oracle(R);
    // at exactly π, η = 0 and the sign of ε is arbitrary: compare the rotation there
    if (std::abs(expected[0]) < 1e-9) {
      EXPECT_MATRIX_NEAR(quat_to_rotation(q), R, kRotTol) << "sample " << k;
    } else {
      EXPECT_MATRIX_NEAR(q, expected, kRotTol) << "sample " << k;
    }
    EXPECT_NEAR(q.norm(), 1.0, 1e-15) << "sample " << k;
    const double t = R.trace();
    const int branch = t > 0.0                                    ? 0
                       : (R(0, 0) > R(1, 1) && R(0, 0) > R(2, 2)) ? 1
                       : R(1, 1) > R(2, 2)                        ? 2
                                                                  : 3;
    ++branches[branch];
  }
  for (int b = 0; b < 4; ++b) EXPECT_GT(branches[b], 50) << "branch " << b;
}

TEST(Quaternion, RotationToQuatRoundTripsWithPositiveScalar) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector4 q = random_quat(rng);
    const Vector4 back = rotation_to_quat(quat_to_rotation(q));
    // same rotation, sign fixed to η ≥ 0
    const Vector4 expected = q[0] >= 0.0 ? q : Vector4(-q);
    EXPECT_GE(back[0], 0.0) << "sample " << k;
    EXPECT_MATRIX_NEAR(back, expected, kRotTol) << "sample " << k;
    const Matrix3 R = test::random_rotation(rng);
    EXPECT_MATRIX_NEAR(quat_to_rotation(rotation_to_quat(R)), R, kRotTol) << "sample " << k;
  }
}

TEST(Quaternion, RotationIsOrthonormal) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Matrix3 R = quat_to_rotation(random_quat(rng));
    EXPECT_MATRIX_NEAR(R.transpose() * R, Matrix3::Identity(), kRotTol) << "sample " << k;
    EXPECT_NEAR(R.determinant(), 1.0, kRotTol) << "sample " << k;
  }
}

TEST(Quaternion, MultiplyComposesRotations) {
  // R(a ⊗ b) = R(a) R(b), and a ⊗ b matches Eigen's product.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector4 a = random_quat(rng);
    const Vector4 b = random_quat(rng);
    const Vector4 ab = quat_multiply(a, b);
    EXPECT_MATRIX_NEAR(quat_to_rotation(ab), quat_to_rotation(a) * quat_to_rotation(b), kRotTol)
        << "sample " << k;
    EXPECT_MATRIX_NEAR(ab, quat_to_wxyz(quat_from_wxyz(a) * quat_from_wxyz(b)), kRotTol)
        << "sample " << k;
    EXPECT_NEAR(ab.norm(), 1.0, kRotTol) << "sample " << k;
  }
}

TEST(Quaternion, ConjugateIsInverse) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector4 q = random_quat(rng);
    EXPECT_MATRIX_NEAR(quat_multiply(q, quat_conjugate(q)), quat_identity(), kRotTol)
        << "sample " << k;
    EXPECT_MATRIX_NEAR(quat_to_rotation(quat_conjugate(q)), quat_to_rotation(q).transpose(),
                       kRotTol)
        << "sample " << k;
  }
}

TEST(QuatError, Eq11IsIdentityIffAttitudesCoincide) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector4 q = random_quat(rng);
    EXPECT_MATRIX_NEAR(quat_error(q, q), quat_identity(), kRotTol) << "sample " << k;
    // −q is the same attitude: still the identity (short way round, η̃ ≥ 0)
    EXPECT_MATRIX_NEAR(quat_error(q, Vector4(-q)), quat_identity(), kRotTol) << "sample " << k;
    // a different attitude gives a non-zero vector part, |ε̃| = sin(θ/2) for the angle θ between
    Vector3 axis;
    double angle = 0.0;
    random_axis_angle(rng, axis, angle);
    const Vector4 q_d = quat_multiply(q, quat_exp(angle * axis));
    const Vector4 e = quat_error(q, q_d);
    EXPECT_GE(e[0], 0.0) << "sample " << k;
    EXPECT_NEAR(e.tail<3>().norm(), std::sin(0.5 * std::abs(angle)), kRotTol) << "sample " << k;
  }
}

TEST(QuatError, Eq11IsTheRotationFromActualToDesiredInTheBodyFrame) {
  // R(Q̃) = Rᵀ R_d: the error rotation expressed in the actual frame.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector4 q = random_quat(rng);
    const Vector4 q_d = random_quat(rng);
    EXPECT_MATRIX_NEAR(quat_to_rotation(quat_error(q, q_d)),
                       quat_to_rotation(q).transpose() * quat_to_rotation(q_d), kRotTol)
        << "sample " << k;
  }
}

TEST(QuatError, Eq11VectorPartIsHalfTheBodyRotationVectorForSmallErrors) {
  // Q_d = Q ⊗ exp(φ) with φ in the body frame: ε̃ = sin(|φ|/2) φ/|φ| = φ/2 − |φ|² φ/48 + ...
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector4 q = random_quat(rng);
    const Vector3 phi = 1e-3 * test::random_vector3(rng);
    const Vector4 e = quat_error(q, quat_multiply(q, quat_exp(phi)));
    // the cubic remainder |φ|³/48 bounds the difference; factor 2 and 1e-15 for rounding
    const double tol = 2.0 * std::pow(phi.norm(), 3) / 48.0 + 1e-15;
    EXPECT_MATRIX_NEAR(e.tail<3>(), 0.5 * phi, tol) << "sample " << k;
    // and not the inertial-frame vector R φ (different unless φ is along an invariant axis)
    const Vector3 phi_W = quat_to_rotation(q) * phi;
    EXPECT_GT((e.tail<3>() - 0.5 * phi_W).norm(), 10.0 * tol) << "sample " << k;
  }
}

TEST(QuatDerivative, MatchesFiniteDifferenceOfQuatExp) {
  // d/dt [Q ⊗ exp(ω t)] at t = 0 is ½ Q ⊗ {0, ω} with ω in the body frame.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector4 q = random_quat(rng);
    const Vector3 omega = test::random_vector3(rng, -2.0, 2.0);
    const auto path = [&](const Eigen::VectorXd& t) -> Eigen::VectorXd {
      return quat_multiply(q, quat_exp(t[0] * omega));
    };
    const Eigen::MatrixXd fd = test::central_difference(path, Eigen::VectorXd::Zero(1));
    EXPECT_MATRIX_NEAR(quat_derivative(q, omega), fd, kNumDiffTol) << "sample " << k;
    // the derivative is tangent to the unit sphere: Qᵀ Q̇ = 0
    EXPECT_NEAR(q.dot(quat_derivative(q, omega)), 0.0, kRotTol) << "sample " << k;
  }
}

TEST(QuatExp, IsUnitAndContinuousThroughTheSmallAngleBranch) {
  // half turn about x: [0, 1, 0, 0] (worked by hand)
  EXPECT_MATRIX_NEAR(quat_exp(kPi * Vector3::UnitX()), Vector4(0.0, 1.0, 0.0, 0.0), kRotTol);
  EXPECT_MATRIX_NEAR(quat_exp(Vector3::Zero()), quat_identity(), 0.0);
  // either side of the 1e-12 switch the result is {1, φ/2} to O(|φ|³)
  const Vector3 dir = Vector3(1.0, -2.0, 0.5).normalized();
  for (const double angle : {1e-13, 0.99e-12, 1.01e-12, 1e-11}) {
    const Vector4 q = quat_exp(angle * dir);
    Vector4 expected;
    expected << 1.0, 0.5 * angle * dir;
    EXPECT_MATRIX_NEAR(q, expected, 1e-16) << "angle " << angle;
    EXPECT_NEAR(q.norm(), 1.0, 1e-15) << "angle " << angle;
  }
}

}  // namespace
}  // namespace uvms::quaternion_test
