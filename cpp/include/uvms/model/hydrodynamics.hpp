#pragma once
/// @file
/// Hydrodynamic and hydrostatic terms of one body in Eq. (3): the ocean current and the relative
/// velocity ν_r,i = ν_i − [R_iᵀ v_c; 0] (paper Sec. 2), linear and quadratic damping D(ν_r) ν_r,
/// the restoring wrench g(R) of gravity and buoyancy [Fossen1994, Ch. 2-4].

#include "uvms/fields.hpp"
#include "uvms/spatial/skew.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// The water around the system: density, gravity and a constant, irrotational ocean current.
struct Environment {
  double rho = 1000.0;                  ///< fluid density [kg/m³]; 0 gives the dry system
  double g = 9.81;                      ///< gravitational acceleration [m/s²]
  Vector3 current_W = Vector3::Zero();  ///< current velocity v_c in the inertial frame [m/s]
};

/// The fields of an Environment (see uvms/fields.hpp).
constexpr auto fields(Tag<Environment>) {
  using E = Environment;
  return std::make_tuple(field("rho", &E::rho, "water density [kg/m^3]"),
                         field("g", &E::g, "[m/s^2]"),
                         field("current_W", &E::current_W, "ocean current, inertial NED [m/s]"));
}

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

/// The fields of a Damping (see uvms/fields.hpp).
constexpr auto fields(Tag<Damping>) {
  using D = Damping;
  return std::make_tuple(
      field("D_lin", &D::D_lin, "linear damping [N s/m, N m s]"),
      field("D_quad", &D::D_quad, "diagonal quadratic damping"),
      field("drag_norm", &D::drag_norm, "isotropic drag 1/2 rho C_D A [N s^2/m^2]"),
      field("r_D", &D::r_D, "damping reference point [m]"));
}

/// Relative twist ν_r = ν − [R_iᵀ v_c; 0] (paper Sec. 2), with R_i the body's orientation.
[[nodiscard]] inline Vector6 relative_twist(const Vector6& nu, const Matrix3& R_W,
                                            const Vector3& current_W) noexcept {
  Vector6 nu_rel = nu;
  nu_rel.head<3>().noalias() -= R_W.transpose() * current_W;
  return nu_rel;
}

/// ν_D = [v_r + ω × r_D; ω]: the relative twist ν_r seen at the damping point r_D of Damping.
[[nodiscard]] inline Vector6 damping_point_twist(const Damping& d, const Vector6& nu_rel) noexcept {
  Vector6 nu_D = nu_rel;
  nu_D.head<3>() += nu_rel.tail<3>().cross(d.r_D);
  return nu_D;
}

/// The damping law of Damping from the twist ν_D at r_D and its linear term D_lin ν_D:
///     f = −(D_lin ν_D + D_quad ∘ |ν_D| ∘ ν_D + drag_norm [‖v_D‖ v_D; 0]),
/// then moved from r_D to the body origin (moment m + r_D × f).
[[nodiscard]] inline Vector6 damping_wrench_from(const Damping& d, const Vector6& nu_D,
                                                 const Vector6& D_lin_nu_D) noexcept {
  Vector6 w = -(D_lin_nu_D + d.D_quad.cwiseProduct(nu_D.cwiseAbs()).cwiseProduct(nu_D));
  w.head<3>() -= (d.drag_norm * nu_D.head<3>().norm()) * nu_D.head<3>();
  w.tail<3>() += d.r_D.cross(w.head<3>());
  return w;
}

/// Damping wrench −D(ν_r) ν_r about the body origin (sign: the force on the body, it opposes the
/// relative motion, so ν_rᵀ w ≤ 0 whenever D_lin's symmetric part is semidefinite).
[[nodiscard]] inline Vector6 damping_wrench(const Damping& d, const Vector6& nu_rel) noexcept {
  const Vector6 nu_D = damping_point_twist(d, nu_rel);
  return damping_wrench_from(d, nu_D, d.D_lin * nu_D);
}

/// The same for a diagonal D_lin, given as its diagonal `D_lin_diagonal` (d.D_lin is not read).
[[nodiscard]] inline Vector6 damping_wrench(const Damping& d, const Vector6& nu_rel,
                                            const Vector6& D_lin_diagonal) noexcept {
  const Vector6 nu_D = damping_point_twist(d, nu_rel);
  return damping_wrench_from(d, nu_D, D_lin_diagonal.cwiseProduct(nu_D));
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
