// Tests of control/regressor.hpp: the minimum regressor of Eq. (14) in its body-frame form
// (case_study_data.md §3). With the true parameters it cancels the restoring term g(R) of
// Eq. (3) at every attitude; the matrix-free products equal the products with the matrix.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "support/expect.hpp"
#include "support/random.hpp"
#include "uvms/control/regressor.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/hydrodynamics.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/spatial/skew.hpp"

namespace uvms::regressor_test {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Products of a rotation with vectors of size up to W |r_G| ~ 3e3 N m and W ~ 5e4 N: a few ulps
// of the largest term, so the tolerance is relative to W + B.
constexpr double kRestoringRelTol = 1e-14;

// Matrix-free products against the matrix: the same sums of O(1) products in another order.
constexpr double kProductTol = 1e-13;

TEST(Regressor, Eq14TrueParametersCancelTheRestoringWrenchOfEveryPaperBody) {
  // Y(R) θ_i = g_i(R) = −(restoring wrench) for θ_i = [W r_G − B r_B; (B − W) z; 0], at any
  // attitude, for the vehicle and every link of the paper model (Eq. (3), Eq. (14)).
  const ChainModel model(paper_parameters());
  std::mt19937 rng(test::kSeed);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const BodyModel& b = model.body(i);
    const Vector9 theta = b.restoring_parameters();
    const double tol = kRestoringRelTol * (b.weight + b.buoyancy);
    for (int k = 0; k < 200; ++k) {
      const Matrix3 R = test::random_rotation(rng);
      const Vector6 g = -restoring_wrench(R, b.weight, b.buoyancy, b.params.r_G, b.params.r_B);
      EXPECT_MATRIX_NEAR(regressor(R) * theta, g, tol) << "body " << i << " sample " << k;
      EXPECT_MATRIX_NEAR(regressor_times(R, theta), g, tol) << "body " << i << " sample " << k;
    }
  }
}

TEST(Regressor, Eq14TrueParametersCancelTheRestoringWrenchOfRandomBodies) {
  // The same identity for bodies that are neither neutral nor have aligned centres.
  std::mt19937 rng(test::kSeed + 1);
  std::uniform_real_distribution<double> force(1.0, 1000.0);
  for (int k = 0; k < 500; ++k) {
    const double W = force(rng), B = force(rng);
    const Vector3 r_G = test::random_vector3(rng), r_B = test::random_vector3(rng);
    Vector9 theta = Vector9::Zero();
    theta.head<3>() = W * r_G - B * r_B;
    theta.segment<3>(3) = (B - W) * kZ;
    const Matrix3 R = test::random_rotation(rng);
    EXPECT_MATRIX_NEAR(regressor(R) * theta, -restoring_wrench(R, W, B, r_G, r_B),
                       kRestoringRelTol * (W + B))
        << "sample " << k;
  }
}

TEST(Regressor, Eq14KnownValuePitchedVehicleNeedsWzGSinThetaAboutY) {
  // The neutral vehicle (W = B, r_G = [0, 0, z_G], r_B = 0) pitched nose up by ϑ about its y
  // axis: Rᵀz = [−sin ϑ, 0, cos ϑ], the righting moment is r_G × W Rᵀz = [0, −W z_G sin ϑ, 0],
  // so the controller must supply +W z_G sin ϑ about y and no force.
  const ChainModel model(paper_parameters());
  const BodyModel& v = model.body(0);
  const double Wz = v.weight * v.params.r_G.z();
  ASSERT_NEAR(v.weight, v.buoyancy, 1e-9 * v.weight);  // the paper's vehicle is neutral
  for (const double pitch : {-kPi / 2, -0.7, -0.1, 0.0, 0.3, kPi / 2, 2.5}) {
    const Matrix3 R = quat_to_rotation(quat_from_axis_angle(Vector3::UnitY(), pitch));
    Vector6 expected = Vector6::Zero();
    expected[4] = Wz * std::sin(pitch);
    EXPECT_MATRIX_NEAR(regressor_times(R, v.restoring_parameters()), expected, 1e-9 * Wz)
        << "pitch " << pitch;
  }
}

TEST(Regressor, Eq14CurrentEntriesCancelAConstantInertialWrench) {
  // The last six parameters hold a force f_c and a moment m_c constant in the inertial frame:
  // θ = [0; −f_c; −m_c] gives the body-frame wrench −[Rᵀ f_c; Rᵀ m_c] at every attitude.
  std::mt19937 rng(test::kSeed + 2);
  for (int k = 0; k < 200; ++k) {
    const Vector3 f_c = test::random_vector3(rng, -100.0, 100.0);
    const Vector3 m_c = test::random_vector3(rng, -100.0, 100.0);
    Vector9 theta = Vector9::Zero();
    theta.segment<3>(3) = -f_c;
    theta.segment<3>(6) = -m_c;
    const Matrix3 R = test::random_rotation(rng);
    Vector6 expected;
    expected << -(R.transpose() * f_c), -(R.transpose() * m_c);
    EXPECT_MATRIX_NEAR(regressor_times(R, theta), expected, 1e-12) << "sample " << k;
  }
}

TEST(Regressor, Eq14MatrixHasTheBodyFrameBlockStructure) {
  // Y = [[O, Rᵀ, O], [S(Rᵀz), O, Rᵀ]] (case_study_data.md §3: the paper's R_i read as Rᵀ).
  std::mt19937 rng(test::kSeed + 3);
  for (int k = 0; k < 50; ++k) {
    const Matrix3 R = test::random_rotation(rng);
    const Matrix69 Y = regressor(R);
    const Matrix3 O = Matrix3::Zero();
    EXPECT_MATRIX_NEAR((Y.block<3, 3>(0, 0)), O, 0.0) << "sample " << k;
    EXPECT_MATRIX_NEAR((Y.block<3, 3>(0, 3)), R.transpose(), 0.0) << "sample " << k;
    EXPECT_MATRIX_NEAR((Y.block<3, 3>(0, 6)), O, 0.0) << "sample " << k;
    EXPECT_MATRIX_NEAR((Y.block<3, 3>(3, 0)), skew(R.transpose() * kZ), kProductTol)
        << "sample " << k;
    EXPECT_MATRIX_NEAR((Y.block<3, 3>(3, 3)), O, 0.0) << "sample " << k;
    EXPECT_MATRIX_NEAR((Y.block<3, 3>(3, 6)), R.transpose(), 0.0) << "sample " << k;
  }
}

TEST(Regressor, Eq14Eq16MatrixFreeProductsEqualTheMatrixProducts) {
  // regressor_times(R, θ) = Y(R) θ (Eq. (13)'s first term) and regressor_transpose_times(R, s)
  // = Y(R)ᵀ s (the direction of Eq. (16)); and they are adjoint: sᵀ (Y θ) = (Yᵀ s)ᵀ θ.
  std::mt19937 rng(test::kSeed + 4);
  for (int k = 0; k < 500; ++k) {
    const Matrix3 R = test::random_rotation(rng);
    const Vector9 theta = test::random_vector(rng, 9);
    const Vector6 s = test::random_vector6(rng);
    const Matrix69 Y = regressor(R);
    const Vector6 Yt = regressor_times(R, theta);
    const Vector9 Yts = regressor_transpose_times(R, s);
    EXPECT_MATRIX_NEAR(Yt, Y * theta, kProductTol) << "sample " << k;
    EXPECT_MATRIX_NEAR(Yts, Y.transpose() * s, kProductTol) << "sample " << k;
    EXPECT_NEAR(s.dot(Yt), Yts.dot(theta), kProductTol) << "sample " << k;
  }
}

TEST(Regressor, Eq14IsLinearInTheParameters) {
  // Eq. (4): Y (a θ₁ + b θ₂) = a Y θ₁ + b Y θ₂ for the matrix-free product.
  std::mt19937 rng(test::kSeed + 5);
  std::uniform_real_distribution<double> coef(-3.0, 3.0);
  for (int k = 0; k < 200; ++k) {
    const Matrix3 R = test::random_rotation(rng);
    const Vector9 t1 = test::random_vector(rng, 9), t2 = test::random_vector(rng, 9);
    const double a = coef(rng), b = coef(rng);
    EXPECT_MATRIX_NEAR(regressor_times(R, a * t1 + b * t2),
                       a * regressor_times(R, t1) + b * regressor_times(R, t2), 1e-12)
        << "sample " << k;
  }
}

}  // namespace
}  // namespace uvms::regressor_test
