#pragma once
/// @file
/// The spatial cross products of the Newton-Euler equations in body-fixed coordinates, in the
/// paper's [linear; angular] order: ν × m for motions, ν ×* f for forces, and the Coriolis
/// matrix C(ν) of the body equation (3) in Fossen's skew-symmetric form.

#include "uvms/spatial/skew.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Motion cross product ν × m in [linear; angular] order:
///     [ω × m_l + v × m_a;  ω × m_a]      (ν = [v; ω]).
[[nodiscard]] inline Vector6 motion_cross(const Vector6& nu, const Vector6& m) noexcept {
  const auto v = nu.head<3>(), w = nu.tail<3>();
  Vector6 out;
  out << w.cross(m.head<3>()) + v.cross(m.tail<3>()), w.cross(m.tail<3>());
  return out;
}

/// Force cross product ν ×* f in [force; moment] order, so that C(ν) ν = ν ×* (M ν) is the
/// Coriolis-centripetal term of a body with symmetric inertia M in Fossen's skew form
/// [Fossen1994, Sec. 2.4]:
///     [ω × f;  v × f + ω × m]      (ν = [v; ω], f = [f; m]).
/// νᵀ (ν ×* f) = 0 for every f: this term does no work.
[[nodiscard]] inline Vector6 force_cross(const Vector6& nu, const Vector6& f) noexcept {
  const auto v = nu.head<3>(), w = nu.tail<3>();
  Vector6 out;
  out << w.cross(f.head<3>()), v.cross(f.head<3>()) + w.cross(f.tail<3>());
  return out;
}

/// Fossen's skew-symmetric Coriolis matrix C(ν) of a symmetric 6x6 inertia M, with
/// C(ν) ν = ν ×* (M ν) [Fossen1994, Eq. (2.105)/(2.129)]:
///     C = | 0           −S(M11 v + M12 ω) |
///         | −S(M11 v + M12 ω)  −S(M21 v + M22 ω) |
[[nodiscard]] inline Matrix6 coriolis_matrix(const Matrix6& M, const Vector6& nu) noexcept {
  Vector6 p;
  p.noalias() = M * nu;
  Matrix6 C;
  C.topLeftCorner<3, 3>().setZero();
  C.topRightCorner<3, 3>() = -skew(p.head<3>());
  C.bottomLeftCorner<3, 3>() = -skew(p.head<3>());
  C.bottomRightCorner<3, 3>() = -skew(p.tail<3>());
  return C;
}

}  // namespace uvms
