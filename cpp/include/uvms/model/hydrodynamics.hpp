#pragma once
/// @file
/// Hydrodynamic and hydrostatic terms of one body in Eq. (3): the ocean current and the relative
/// velocity ν_r,i = ν_i − [R_iᵀ v_c; 0] (paper Sec. 2), linear and quadratic damping D(ν_r) ν_r,
/// the restoring wrench g(R) of gravity and buoyancy [Fossen1994, Ch. 2-4].

#include <cmath>

#include "uvms/spatial/skew.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// The water around the system: density, gravity and a constant, irrotational ocean current.
struct Environment {
  double rho = 1000.0;                  ///< fluid density [kg/m³]; 0 gives the dry system
  double g = 9.81;                      ///< gravitational acceleration [m/s²]
  Vector3 current_W = Vector3::Zero();  ///< current velocity v_c in the inertial frame [m/s]
};

/// Damping coefficients of one body, acting at a reference point r_D of the body frame.
///
/// With ν_D = [v_r + ω × r_D; ω] the relative twist at that point, the damping wrench at r_D is
///     w_D = −(D_lin ν_D + D_quad ∘ |ν_D| ∘ ν_D + drag_norm [‖v_D‖ v_D; 0])
/// and it is transported to the body origin. D_quad is the diagonal quadratic damping of
/// [Fossen1994] (componentwise |·|); drag_norm is an isotropic drag ½ ρ C_D A on the speed of the
/// point (Simurv's link drag).
struct Damping {
  Matrix6 D_lin = Matrix6::Zero();   ///< linear damping [N s/m, N m s]
  Vector6 D_quad = Vector6::Zero();  ///< diagonal quadratic damping [N s²/m², N m s²]
  double drag_norm = 0.0;            ///< isotropic quadratic drag on ‖v_D‖ [N s²/m²]
  Vector3 r_D = Vector3::Zero();     ///< reference point in the body frame [m]
};

/// Relative twist ν_r = ν − [R_iᵀ v_c; 0] (paper Sec. 2), with R_i the body's orientation.
[[nodiscard]] inline Vector6 relative_twist(const Vector6& nu, const Matrix3& R_W,
                                            const Vector3& current_W) noexcept {
  Vector6 nu_rel = nu;
  nu_rel.head<3>().noalias() -= R_W.transpose() * current_W;
  return nu_rel;
}

namespace detail {
/// The damping law of Damping, its one implementation (both damping_wrench overloads, hence
/// BodyModel::damping, and BodyModel::bias): with ν_D = [v_r + ω × r_D; ω] the twist at r_D,
///     w = −(D_lin ν_D + D_quad ∘ |ν_D| ∘ ν_D + drag_norm [‖v_D‖ v_D; 0]),   then m += r_D × f
/// (the wrench moved from r_D to the body origin).
///
/// `nu_rel` (ν_r) and `w` point to 6 coefficients each; w may alias nu_rel. If `diagonal`, D_lin
/// is the diagonal `D_lin_diagonal` (6 coefficients; d.D_lin is not read: 6 products instead of
/// 36), else the dense d.D_lin (D_lin_diagonal is not read, it may be null). A flag and not a null
/// pointer: BodyModel::bias then tests its D_lin_is_diagonal once (a pointer chosen by it and
/// then tested again compiled to a second branch).
///
/// One pass coefficient by coefficient, straight into `w`: Eigen would mix SSE2 packets and
/// scalars on the 3-vector halves (see transport_wrench in spatial/wrench_transport.hpp); with
/// plain arrays BodyModel::bias keeps it all in registers. Always inlined: with three callers
/// GCC may call it out of line from bias (measured: inverse dynamics 1-2 % slower).
[[gnu::always_inline]] inline void damping_wrench_into(const Damping& d, bool diagonal,
                                                       const double* D_lin_diagonal,
                                                       const double* nu_rel, double* w) noexcept {
  const Vector3& rd = d.r_D;
  const double w0 = nu_rel[3], w1 = nu_rel[4], w2 = nu_rel[5];
  const double nD[6] = {nu_rel[0] + (w1 * rd[2] - w2 * rd[1]),
                        nu_rel[1] + (w2 * rd[0] - w0 * rd[2]),
                        nu_rel[2] + (w0 * rd[1] - w1 * rd[0]),
                        w0,
                        w1,
                        w2};
  const Matrix6& D = d.D_lin;
  double f[6];  // the wrench at r_D
  for (int k = 0; k < 6; ++k) {
    const double lin = diagonal ? D_lin_diagonal[k] * nD[k]
                                : (D(k, 0) * nD[0] + D(k, 1) * nD[1] + D(k, 2) * nD[2]) +
                                      (D(k, 3) * nD[3] + D(k, 4) * nD[4] + D(k, 5) * nD[5]);
    f[k] = -lin - d.D_quad[k] * std::abs(nD[k]) * nD[k];
  }
  if (d.drag_norm != 0.0) {
    const double s = d.drag_norm * std::sqrt(nD[0] * nD[0] + nD[1] * nD[1] + nD[2] * nD[2]);
    f[0] -= s * nD[0];
    f[1] -= s * nD[1];
    f[2] -= s * nD[2];
  }
  w[0] = f[0];
  w[1] = f[1];
  w[2] = f[2];
  w[3] = f[3] + (rd[1] * f[2] - rd[2] * f[1]);
  w[4] = f[4] + (rd[2] * f[0] - rd[0] * f[2]);
  w[5] = f[5] + (rd[0] * f[1] - rd[1] * f[0]);
}
}  // namespace detail

/// Damping wrench −D(ν_r) ν_r about the body origin (sign: the force on the body, it opposes the
/// relative motion, so ν_rᵀ w ≤ 0 whenever D_lin's symmetric part is semidefinite).
[[nodiscard]] inline Vector6 damping_wrench(const Damping& d, const Vector6& nu_rel) noexcept {
  Vector6 w;
  detail::damping_wrench_into(d, false, nullptr, nu_rel.data(), w.data());
  return w;
}

/// The same for a diagonal D_lin, given as its diagonal `D_lin_diagonal` (d.D_lin is not read).
[[nodiscard]] inline Vector6 damping_wrench(const Damping& d, const Vector6& nu_rel,
                                            const Vector6& D_lin_diagonal) noexcept {
  Vector6 w;
  detail::damping_wrench_into(d, true, D_lin_diagonal.data(), nu_rel.data(), w.data());
  return w;
}

/// Restoring wrench of gravity and buoyancy on the body, about its origin, in its frame
/// (this is −g_i(R_i) of Eq. (3)) [Fossen1994, Eq. (4.6)]:
///     f = (W − B) Rᵀ z,    m = r_G × W Rᵀ z − r_B × B Rᵀ z.
[[nodiscard]] inline Vector6 restoring_wrench(const Matrix3& R_W, double weight, double buoyancy,
                                              const Vector3& r_G, const Vector3& r_B) noexcept {
  const Vector3 z_b = R_W.transpose().col(2);  // Rᵀ z: the inertial down axis in the body frame
  Vector6 w;
  w.head<3>() = (weight - buoyancy) * z_b;
  w.tail<3>() = (weight * r_G - buoyancy * r_B).cross(z_b);
  return w;
}

}  // namespace uvms
