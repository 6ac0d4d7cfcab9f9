// Tests of the test helpers themselves (support/*.hpp), so that a failing physics test can be
// trusted to point at the library and not at its checks.

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "support/expect.hpp"
#include "support/numdiff.hpp"
#include "support/random.hpp"

namespace uvms::test::support_test {
namespace {

constexpr int kSamples = 100;

// Orthonormality of a unit-quaternion rotation holds to a few ulps of O(1) entries.
constexpr double kOrthonormalTol = 1e-12;

// Central differences with h = 1e-6 on O(1) smooth functions: truncation ~ h² = 1e-12 and
// rounding ~ eps / h ~ 2e-10, so 1e-8 leaves a wide margin (see numdiff.hpp).
constexpr double kNumDiffTol = 1e-8;

TEST(RandomRotation, IsOrthonormalWithUnitDeterminant) {
  std::mt19937 rng(kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Eigen::Matrix3d r = random_rotation(rng);
    EXPECT_MATRIX_NEAR(r.transpose() * r, Eigen::Matrix3d::Identity(), kOrthonormalTol)
        << "sample " << k;
    EXPECT_NEAR(r.determinant(), 1.0, kOrthonormalTol) << "sample " << k;
  }
}

TEST(RandomUnitQuaternion, HasUnitNorm) {
  std::mt19937 rng(kSeed);
  for (int k = 0; k < kSamples; ++k) {
    EXPECT_NEAR(random_unit_quaternion(rng).norm(), 1.0, kOrthonormalTol) << "sample " << k;
  }
}

TEST(RandomVector, SameSeedGivesSameSamplesWithinBounds) {
  std::mt19937 rng_a(kSeed);
  std::mt19937 rng_b(kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Eigen::VectorXd a = random_vector(rng_a, 7, -2.0, 3.0);
    const Eigen::VectorXd b = random_vector(rng_b, 7, -2.0, 3.0);
    EXPECT_MATRIX_NEAR(a, b, 0.0) << "sample " << k;
    EXPECT_GE(a.minCoeff(), -2.0) << "sample " << k;
    EXPECT_LE(a.maxCoeff(), 3.0) << "sample " << k;
  }
}

TEST(RandomVector, FixedSizeDefaultsAreInUnitBox) {
  std::mt19937 rng(kSeed);
  for (int k = 0; k < kSamples; ++k) {
    EXPECT_LE(random_vector3(rng).cwiseAbs().maxCoeff(), 1.0) << "sample " << k;
    EXPECT_LE(random_vector6(rng).cwiseAbs().maxCoeff(), 1.0) << "sample " << k;
  }
}

TEST(RandomSpd, IsSymmetricWithEigenvaluesInBounds) {
  std::mt19937 rng(kSeed);
  constexpr double kMinEig = 0.5;
  constexpr double kMaxEig = 4.0;
  // Eigenvalues of a symmetric matrix are computed to ~eps times its norm (<= 4 here).
  constexpr double kEigTol = 1e-12;
  for (int k = 0; k < kSamples; ++k) {
    const Eigen::Matrix<double, 6, 6> m = random_spd6(rng, kMinEig, kMaxEig);
    EXPECT_MATRIX_NEAR(m, m.transpose(), 0.0) << "sample " << k;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> solver(m);
    EXPECT_GE(solver.eigenvalues().minCoeff(), kMinEig - kEigTol) << "sample " << k;
    EXPECT_LE(solver.eigenvalues().maxCoeff(), kMaxEig + kEigTol) << "sample " << k;

    const Eigen::Matrix3d m3 = random_spd3(rng, kMinEig, kMaxEig);
    EXPECT_GT(m3.determinant(), 0.0) << "sample " << k;
  }
}

// f(x) = [sin(x0) x1, x0² + exp(x2), x1 x2, cos(x2)] with its Jacobian worked by hand.
Eigen::VectorXd known_function(const Eigen::VectorXd& x) {
  Eigen::VectorXd y(4);
  y << std::sin(x(0)) * x(1), x(0) * x(0) + std::exp(x(2)), x(1) * x(2), std::cos(x(2));
  return y;
}

Eigen::MatrixXd known_jacobian(const Eigen::VectorXd& x) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(4, 3);
  j(0, 0) = std::cos(x(0)) * x(1);
  j(0, 1) = std::sin(x(0));
  j(1, 0) = 2.0 * x(0);
  j(1, 2) = std::exp(x(2));
  j(2, 1) = x(2);
  j(2, 2) = x(1);
  j(3, 2) = -std::sin(x(2));
  return j;
}

TEST(CentralDifference, MatchesAnalyticJacobianOfKnownFunction) {
  std::mt19937 rng(kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Eigen::VectorXd x = random_vector(rng, 3);
    EXPECT_MATRIX_NEAR(central_difference(known_function, x), known_jacobian(x), kNumDiffTol)
        << "sample " << k;
  }
}

TEST(ExpectMatrixNear, FailsOnLargeDifferenceShapeMismatchAndNaN) {
  const Eigen::Matrix2d a = Eigen::Matrix2d::Identity();
  Eigen::Matrix2d b = a;
  b(1, 0) = 0.5;
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_NEAR(a, b, 0.1), "differ by 0.5 at (1, 0)");
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_NEAR(a, Eigen::Matrix3d::Identity(), 0.1),
                          "shape mismatch");
  b(1, 0) = std::nan("");
  EXPECT_NONFATAL_FAILURE(EXPECT_MATRIX_NEAR(a, b, 0.1), "differ by nan");
  EXPECT_MATRIX_NEAR(a, a + 0.05 * Eigen::Matrix2d::Ones(), 0.1);
}

}  // namespace
}  // namespace uvms::test::support_test
