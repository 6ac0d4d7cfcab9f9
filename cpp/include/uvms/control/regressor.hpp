#pragma once
/// @file
/// The paper's minimum regressor, Eq. (14), in its body-frame form, with 9 parameters per body.
///
/// For a body with weight W at r_G and buoyancy B at r_B, and a current-induced force f_c and
/// moment m_c constant in the inertial frame, the wrench the controller must supply to hold the
/// body against them, in the body frame, is Y(R) θ with
///
///     Y(R) = | O₃        Rᵀ   O₃ |        θ = [ W r_G − B r_B     (3, body frame)
///            | S(Rᵀz)    O₃   Rᵀ |              (B − W) z − f_c   (3, inertial frame)
///                                                −m_c             (3, inertial frame) ]
///
/// The paper prints R_i; with our convention (R_i maps frame i to the inertial frame) the
/// body-frame regressor needs Rᵀ (derivation in shared/reference/case_study_data.md §3):
/// the gravity force in the body frame is W Rᵀz and its moment r_G × W Rᵀz = −S(Rᵀz) W r_G.

#include "uvms/spatial/skew.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Regressor Y(R) of Eq. (14) (body-frame form, see @file), 6 × 9.
///
/// @param R_W  body orientation (body → inertial).
[[nodiscard]] inline Matrix69 regressor(const Matrix3& R_W) noexcept {
  Matrix69 Y = Matrix69::Zero();
  Y.block<3, 3>(0, 3) = R_W.transpose();
  Y.block<3, 3>(3, 0) = skew(R_W.row(2).transpose());  // S(Rᵀ z): Rᵀ z is R's last row
  Y.block<3, 3>(3, 6) = R_W.transpose();
  return Y;
}

/// Y(R) θ without forming Y (the same product, 27 multiply-adds), written into w (coefficient
/// by coefficient, see transport_wrench in spatial/wrench_transport.hpp).
inline void regressor_times(const Matrix3& R_W, const Vector9& theta, Vector6& w) noexcept {
  const Matrix3& R = R_W;
  // Rᵀ z = R's last row
  const double z0 = R(2, 0), z1 = R(2, 1), z2 = R(2, 2);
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

/// The same, returned.
[[nodiscard]] inline Vector6 regressor_times(const Matrix3& R_W, const Vector9& theta) noexcept {
  Vector6 w;
  regressor_times(R_W, theta, w);
  return w;
}

/// Y(R)ᵀ s without forming Y: the direction of the update law, Eq. (16).
[[nodiscard]] inline Vector9 regressor_transpose_times(const Matrix3& R_W,
                                                       const Vector6& s) noexcept {
  const Matrix3& R = R_W;
  const double z0 = R(2, 0), z1 = R(2, 1), z2 = R(2, 2);
  Vector9 g;
  // S(Rᵀz)ᵀ s_m = −(Rᵀz) × s_m = s_m × Rᵀz
  g[0] = s[4] * z2 - s[5] * z1;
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

}  // namespace uvms
