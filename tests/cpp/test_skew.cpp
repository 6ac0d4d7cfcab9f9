// Tests of spatial/skew.hpp: the operator S(·) of the paper (Sec. 2) and its inverse.

#include <gtest/gtest.h>

#include <random>

#include "support/expect.hpp"
#include "support/random.hpp"
#include "uvms/spatial/skew.hpp"

namespace uvms::skew_test {
namespace {

constexpr int kSamples = 100;

TEST(Skew, KnownValueForUnitAxes) {
  // S(e_x) e_y = e_z, S(e_y) e_z = e_x, S(e_z) e_x = e_y (right-handed basis), worked by hand.
  EXPECT_MATRIX_NEAR(skew(Vector3::UnitX()) * Vector3::UnitY(), Vector3::UnitZ(), 0.0);
  EXPECT_MATRIX_NEAR(skew(Vector3::UnitY()) * Vector3::UnitZ(), Vector3::UnitX(), 0.0);
  EXPECT_MATRIX_NEAR(skew(Vector3::UnitZ()) * Vector3::UnitX(), Vector3::UnitY(), 0.0);
  Matrix3 expected;
  expected << 0.0, -3.0, 2.0,  //
      3.0, 0.0, -1.0,          //
      -2.0, 1.0, 0.0;
  EXPECT_MATRIX_NEAR(skew(Vector3(1.0, 2.0, 3.0)), expected, 0.0);
}

TEST(Skew, SecTwoTimesVectorIsCrossProduct) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector3 a = test::random_vector3(rng, -3.0, 3.0);
    const Vector3 b = test::random_vector3(rng, -3.0, 3.0);
    EXPECT_MATRIX_NEAR(skew(a) * b, a.cross(b), test::kExact) << "sample " << k;
  }
}

TEST(Skew, IsSkewSymmetric) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Matrix3 S = skew(test::random_vector3(rng, -3.0, 3.0));
    EXPECT_MATRIX_NEAR(S.transpose(), -S, 0.0) << "sample " << k;
  }
}

TEST(Skew, RotationConjugatesSkew) {
  // R S(a) Rᵀ = S(R a): the cross product is frame independent.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Matrix3 R = test::random_rotation(rng);
    const Vector3 a = test::random_vector3(rng, -3.0, 3.0);
    EXPECT_MATRIX_NEAR(R * skew(a) * R.transpose(), skew(R * a), test::kExact) << "sample " << k;
  }
}

TEST(Unskew, InvertsSkew) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector3 a = test::random_vector3(rng, -3.0, 3.0);
    EXPECT_MATRIX_NEAR(unskew(skew(a)), a, 0.0) << "sample " << k;
  }
}

TEST(Unskew, ReturnsTheSkewPartOfAGeneralMatrix) {
  // unskew(S(a) + P) = a for any symmetric P.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector3 a = test::random_vector3(rng, -3.0, 3.0);
    const Matrix3 P = test::random_spd3(rng, 0.1, 5.0);
    EXPECT_MATRIX_NEAR(unskew(skew(a) + P), a, test::kExact) << "sample " << k;
  }
}

}  // namespace
}  // namespace uvms::skew_test
