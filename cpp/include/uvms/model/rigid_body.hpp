#pragma once
/// @file
/// Rigid-body inertia of one body about its frame origin (the M_RB part of M_i in Eq. (3)).

#include "uvms/spatial/skew.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Rigid-body mass matrix about the body origin, in body axes [Fossen1994, Eq. (2.91)]:
///
///     M_RB = | m I₃       −m S(r_G)                 |
///            | m S(r_G)    I_G − m S(r_G) S(r_G)     |
///
/// @param mass  [kg];  @param r_G  centre of gravity in the body frame [m];
/// @param I_G   inertia about the centre of gravity, body axes [kg m²].
[[nodiscard]] inline Matrix6 rigid_body_mass_matrix(double mass, const Vector3& r_G,
                                                    const Matrix3& I_G) noexcept {
  const Matrix3 S = skew(r_G);
  Matrix6 M;
  M.topLeftCorner<3, 3>() = mass * Matrix3::Identity();
  M.topRightCorner<3, 3>() = -mass * S;
  M.bottomLeftCorner<3, 3>() = mass * S;
  M.bottomRightCorner<3, 3>().noalias() = I_G - mass * S * S;
  return M;
}

}  // namespace uvms
