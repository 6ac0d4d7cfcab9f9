#pragma once
/// @file
/// uvms::quat_exp for the small rotations of one integration step, without libm's sin and cos:
/// the rotation by φ in one control period is |φ| ≲ 1e-3 rad, where truncated Taylor series of
/// cos(h) and sin(h)/h (h = |φ|/2, functions of h² = |φ|²/4, so no square root either) are exact
/// to rounding. Equal to quat_exp to a few units in the last place
/// (tests/cpp/test_detail_kernels.cpp); larger rotations take quat_exp itself.

#include "uvms/spatial/quaternion.hpp"
#include "uvms/types.hpp"

namespace uvms::detail {

/// Largest |φ| of the series (h ≤ 1/32): the first omitted terms, h¹⁰/10! of cos(h) and
/// h⁸/9! of sin(h)/h, are below 2e-18 there.
constexpr double kSmallAngleExpMax = 1.0 / 16.0;

/// quat_exp(φ) = {cos(|φ|/2), sin(|φ|/2) φ/|φ|}.
[[nodiscard]] inline Vector4 quat_exp_small_angle(const Vector3& phi) noexcept {
  const double x = 0.25 * phi.squaredNorm();  // h²
  if (!(x <= 0.25 * kSmallAngleExpMax * kSmallAngleExpMax)) return quat_exp(phi);
  // cos h = 1 − h²/2! + h⁴/4! − h⁶/6! + h⁸/8!;  sin(h)/h = 1 − h²/3! + h⁴/5! − h⁶/7! + h⁸/9!
  const double c =
      1.0 + x * (-1.0 / 2.0 + x * (1.0 / 24.0 + x * (-1.0 / 720.0 + x * (1.0 / 40320.0))));
  const double s =
      1.0 + x * (-1.0 / 6.0 + x * (1.0 / 120.0 + x * (-1.0 / 5040.0 + x * (1.0 / 362880.0))));
  const double k = 0.5 * s;  // sin(|φ|/2) / |φ|
  return Vector4(c, k * phi[0], k * phi[1], k * phi[2]);
}

}  // namespace uvms::detail
