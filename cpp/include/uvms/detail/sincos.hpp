#pragma once
/// @file
/// sin and cos of one angle together, inline, for the joint angles of the recursions.
///
/// Why: every forward kinematics takes one sin/cos pair per joint, and the libm call was 10-14 %
/// of a control step (bench/README.md). This version inlines into the recursion, where the
/// processor overlaps it with the other links' work. Method: Cody-Waite reduction by π/2 with
/// π/2 split in three parts (the first two with 33 significant bits, so that k · part is exact
/// for |k| < 2^20), then the Taylor polynomials of sin (to r^15) and cos (to r^16) on
/// |r| ≤ π/4, whose truncation errors are below 6e-17 and 3e-18. Within 2 ulp of std::sin and
/// std::cos (tests/cpp/test_kinematics.cpp); |x| > 1e5 rad and non-finite x take std::sin and
/// std::cos.

#include <cmath>

namespace uvms::detail {

inline void sincos(double x, double& s, double& c) noexcept {
  if (!(std::abs(x) <= 1e5)) {  // large or NaN/inf: the library's full reduction
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  constexpr double kTwoOverPi = 0.6366197723675814;
  constexpr double kPio2Hi = 0x1.921fb544p+0;          // π/2, first 33 bits
  constexpr double kPio2Mid = 0x1.0b4611a6p-34;        // next 33 bits
  constexpr double kPio2Lo = 0x1.3198a2e037073p-69;    // the rest
  constexpr double kRound = 6755399441055744.0;        // 1.5 · 2^52: adding it rounds to integer
  const double kf = (x * kTwoOverPi + kRound) - kRound;  // nearest integer to x / (π/2)
  const double r = ((x - kf * kPio2Hi) - kf * kPio2Mid) - kf * kPio2Lo;
  const double r2 = r * r;
  // sin r = r + r³ P(r²), cos r = 1 − r²/2 + r⁴ Q(r²) (Taylor coefficients ±1/n!)
  const double P =
      -1.0 / 6.0 +
      r2 * (1.0 / 120.0 +
            r2 * (-1.0 / 5040.0 +
                  r2 * (1.0 / 362880.0 +
                        r2 * (-1.0 / 39916800.0 +
                              r2 * (1.0 / 6227020800.0 + r2 * (-1.0 / 1307674368000.0))))));
  const double Q =
      1.0 / 24.0 +
      r2 * (-1.0 / 720.0 +
            r2 * (1.0 / 40320.0 +
                  r2 * (-1.0 / 3628800.0 +
                        r2 * (1.0 / 479001600.0 +
                              r2 * (-1.0 / 87178291200.0 + r2 * (1.0 / 20922789888000.0))))));
  const double sr = r + r * r2 * P;
  const double cr = (1.0 - 0.5 * r2) + r2 * r2 * Q;
  // quadrant k mod 4: (sin, cos) of r, r + π/2, r + π, r + 3π/2
  switch (static_cast<long long>(kf) & 3) {
    case 0:
      s = sr;
      c = cr;
      break;
    case 1:
      s = cr;
      c = -sr;
      break;
    case 2:
      s = -sr;
      c = -cr;
      break;
    default:
      s = -cr;
      c = sr;
      break;
  }
}

}  // namespace uvms::detail
