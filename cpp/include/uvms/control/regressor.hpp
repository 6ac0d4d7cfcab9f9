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

/// Y(R) θ without forming Y, Eqs. (13)-(14), written into w: with θ = [θ_r; θ_f; θ_m] (3 each),
///     Y(R) θ = [Rᵀ θ_f;  S(Rᵀz) θ_r + Rᵀ θ_m]
inline void regressor_times(const Matrix3& R_W, const Vector9& theta, Vector6& w) noexcept {
  const Vector3 z_b = R_W.row(2).transpose();  // Rᵀ z: R's last row
  w.head<3>() = R_W.transpose() * theta.segment<3>(3);
  w.tail<3>() = R_W.transpose() * theta.segment<3>(6) + z_b.cross(theta.head<3>());
}

/// The same, returned.
[[nodiscard]] inline Vector6 regressor_times(const Matrix3& R_W, const Vector9& theta) noexcept {
  Vector6 w;
  regressor_times(R_W, theta, w);
  return w;
}

/// Y(R)ᵀ s without forming Y: the direction of the update law, Eq. (16). With s = [s_f; s_m],
///     Y(R)ᵀ s = [S(Rᵀz)ᵀ s_m;  R s_f;  R s_m],   S(Rᵀz)ᵀ s_m = s_m × Rᵀz
[[nodiscard]] inline Vector9 regressor_transpose_times(const Matrix3& R_W,
                                                       const Vector6& s) noexcept {
  const Vector3 z_b = R_W.row(2).transpose();
  Vector9 g;
  g << s.tail<3>().cross(z_b), R_W * s.head<3>(), R_W * s.tail<3>();
  return g;
}

}  // namespace uvms
