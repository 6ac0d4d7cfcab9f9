#pragma once
/// @file
/// Hand-scalarised products with the regressor of Eq. (14) (control/regressor.hpp), for the
/// control step: each computes what its readable namesake computes
/// (tests/cpp/test_detail_kernels.cpp); faster in the control step (bench/README.md, "What
/// changed in the fourth pass").

#include "uvms/types.hpp"

namespace uvms::detail {

/// uvms::regressor_times: w = Y(R) θ, Eqs. (13)-(14).
inline void regressor_times(const Matrix3& R_W, const Vector9& theta, Vector6& w) noexcept {
  const Matrix3& R = R_W;
  const double z0 = R(2, 0), z1 = R(2, 1), z2 = R(2, 2);  // Rᵀ z = R's last row
  w[0] = R(0, 0) * theta[3] + R(1, 0) * theta[4] + R(2, 0) * theta[5];
  w[1] = R(0, 1) * theta[3] + R(1, 1) * theta[4] + R(2, 1) * theta[5];
  w[2] = R(0, 2) * theta[3] + R(1, 2) * theta[4] + R(2, 2) * theta[5];
  w[3] = R(0, 0) * theta[6] + R(1, 0) * theta[7] + R(2, 0) * theta[8] +
         (z1 * theta[2] - z2 * theta[1]);
  w[4] = R(0, 1) * theta[6] + R(1, 1) * theta[7] + R(2, 1) * theta[8] +
         (z2 * theta[0] - z0 * theta[2]);
  w[5] = R(0, 2) * theta[6] + R(1, 2) * theta[7] + R(2, 2) * theta[8] +
         (z0 * theta[1] - z1 * theta[0]);
}

/// uvms::regressor_transpose_times: Y(R)ᵀ s, Eq. (16).
[[nodiscard]] inline Vector9 regressor_transpose_times(const Matrix3& R_W,
                                                       const Vector6& s) noexcept {
  const Matrix3& R = R_W;
  const double z0 = R(2, 0), z1 = R(2, 1), z2 = R(2, 2);
  Vector9 g;
  g[0] = s[4] * z2 - s[5] * z1;  // S(Rᵀz)ᵀ s_m = s_m × Rᵀz
  g[1] = s[5] * z0 - s[3] * z2;
  g[2] = s[3] * z1 - s[4] * z0;
  g[3] = R(0, 0) * s[0] + R(0, 1) * s[1] + R(0, 2) * s[2];
  g[4] = R(1, 0) * s[0] + R(1, 1) * s[1] + R(1, 2) * s[2];
  g[5] = R(2, 0) * s[0] + R(2, 1) * s[1] + R(2, 2) * s[2];
  g[6] = R(0, 0) * s[3] + R(0, 1) * s[4] + R(0, 2) * s[5];
  g[7] = R(1, 0) * s[3] + R(1, 1) * s[4] + R(1, 2) * s[5];
  g[8] = R(2, 0) * s[3] + R(2, 1) * s[4] + R(2, 2) * s[5];
  return g;
}

}  // namespace uvms::detail
