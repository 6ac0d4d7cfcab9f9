#pragma once
/// @file
/// sin and cos of the joint angles of one forward-kinematics pass, all at once and without libm:
/// the angles of a chain are independent, so one branch-free loop (which the compiler may
/// vectorise) replaces n calls of libm's sincos, each a serial chain with branches on the range.
/// Within 1 unit in the last place of the correctly rounded values for |x| ≤ kSinCosFastMax
/// (tests/cpp/test_detail_kernels.cpp, against long double); larger or non-finite angles take
/// std::sin and std::cos.
///
/// Method (Cody & Waite's reduction, then Taylor series on |r| ≤ π/4):
///     x = k π/2 + r,  k = round(x · 2/π),  r = ((x − k P₁) − k P₂) − k P₃,
/// with π/2 = P₁ + P₂ + P₃ to 119 bits, P₁ and P₂ of 33 significant bits each, so that k P₁ and
/// k P₂ are exact for |k| < 2²⁰; then, with z = r²,
///     sin r = r − r³/3! + … + r¹⁷/17!,   cos r = 1 − z/2 + z²/4! − … + z⁸/16!
/// (the first omitted terms, r¹⁹/19! and r¹⁸/18!, are below 3e-18 at r = π/4), and the quadrant
/// k mod 4 picks (sin x, cos x) among (±sin r, ±cos r).

#include <cmath>

namespace uvms::detail {

/// Largest |x| of the reduction above (|k| < 2²⁰ with a margin).
constexpr double kSinCosFastMax = 1.0e6;

/// s[i] = sin(x[i]), c[i] = cos(x[i]) for i < n. s, c must not alias x.
/// (The reduction's rounding steps need IEEE arithmetic as compiled by default: with
/// -ffast-math, which may reassociate them away, this is std::sin and std::cos.)
inline void sincos_n(const double* x, double* s, double* c, int n) noexcept {
#if defined(__FAST_MATH__)
  for (int i = 0; i < n; ++i) {
    s[i] = std::sin(x[i]);
    c[i] = std::cos(x[i]);
  }
#else
  constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;  // 2/π, rounded
  constexpr double kP1 = 0x1.921fb544p+0;              // π/2 to 33 bits
  constexpr double kP2 = 0x1.0b4611a6p-34;             // the next 33 bits
  constexpr double kP3 = 0x1.3198a2e037073p-69;        // the rest, rounded
  constexpr double kRound = 0x1.8p52;  // (y + this) − this = round(y), |y| < 2⁵¹
  for (int i = 0; i < n; ++i) {
    const double xi = x[i];
    const double k = (xi * kTwoOverPi + kRound) - kRound;
    // r + lo = x − k π/2 to about 2⁻¹⁰⁶ relative: k P₁ and k P₂ are exact, the rounding error
    // of r₁ − k P₂ is recovered by TwoSum, and lo carries it (with k P₃) into the series
    const double r1 = xi - k * kP1;  // exact
    const double w2 = -(k * kP2);    // exact
    const double r2 = r1 + w2;
    const double b2 = r2 - r1;
    const double e2 = (r1 - (r2 - b2)) + (w2 - b2);  // r₁ + w₂ − r₂, exactly
    const double t = e2 - k * kP3;
    const double r = r2 + t;
    const double lo = t - (r - r2);
    const double z = r * r;
    const double z2 = z * z;
    const double z4 = z2 * z2;
    // sin r = r + r z P(z), P(z) = −1/3! + z/5! − … + z⁷/17!, by Estrin's scheme (pairs, then
    // z² and z⁴: a shorter chain than Horner's, the terms falling off fast enough not to need
    // its ordering)
    const double ps =
        ((-1.0 / 6.0 + z * (1.0 / 120.0)) + z2 * (-1.0 / 5040.0 + z * (1.0 / 362880.0))) +
        z4 * ((-1.0 / 39916800.0 + z * (1.0 / 6227020800.0)) +
              z2 * (-1.0 / 1307674368000.0 + z * (1.0 / 355687428096000.0)));
    // (sin(r + lo) = sin r + lo cos r + O(lo²), cos r ≈ 1 − z/2 enough for the |lo| ≤ ulp(r))
    const double sr = r + ((r * z) * ps + lo * (1.0 - 0.5 * z));
    // cos r = 1 − z/2 + z² C(z), C(z) = 1/4! − z/6! + … + z⁶/16!, with w = 1 − z/2 rounded and
    // its rounding error (1 − w) − z/2 (exact) added back
    const double pc =
        ((1.0 / 24.0 + z * (-1.0 / 720.0)) + z2 * (1.0 / 40320.0 + z * (-1.0 / 3628800.0))) +
        z4 * ((1.0 / 479001600.0 + z * (-1.0 / 87178291200.0)) + z2 * (1.0 / 20922789888000.0));
    const double hz = 0.5 * z;
    const double w = 1.0 - hz;
    const double cr = w + ((((1.0 - w) - hz) + z2 * pc) - lo * r);  // (cos(r + lo) ≈ cos r − lo r)
    // the quadrant m = k mod 4 ∈ {0, 1, 2, 3} (floor(k/4) = round(k/4 − 3/8) as k is an
    // integer), its parity `odd` and `high` = [m ≥ 2], all exact small integers as doubles:
    //     m:      0     1     2     3
    //     sin x:  sr    cr   −sr   −cr      (negative when high)
    //     cos x:  cr   −sr   −cr    sr      (negative when odd ≠ high)
    const double m = k - 4.0 * (((0.25 * k - 0.375) + kRound) - kRound);
    const double high = ((0.5 * m - 0.25) + kRound) - kRound;
    const double odd = m - 2.0 * high;
    const double sin_abs = odd * cr + (1.0 - odd) * sr;  // exact selections: odd is 0 or 1
    const double cos_abs = odd * sr + (1.0 - odd) * cr;
    s[i] = (1.0 - 2.0 * high) * sin_abs;
    c[i] = (1.0 - 2.0 * (odd + high - 2.0 * odd * high)) * cos_abs;
  }
  for (int i = 0; i < n; ++i) {
    if (!(std::abs(x[i]) <= kSinCosFastMax)) {  // large, inf or NaN: libm
      s[i] = std::sin(x[i]);
      c[i] = std::cos(x[i]);
    }
  }
#endif
}

/// sin and cos of one angle by the same kernel (so that a single transform equals the one
/// forward_kinematics computes for the same angle).
inline void sincos(double x, double& s, double& c) noexcept { sincos_n(&x, &s, &c, 1); }

}  // namespace uvms::detail
