#pragma once
/// @file
/// The model of one body of the chain (the vehicle or a link): its parameters as plain data and
/// the per-body terms of the equation of motion (3), with the added mass inside the inertia:
///
///     (M_RB + M_A) ν̇ + b(ν, R) = h_net,
///     b = C_RB(ν) ν + M_A [ω × Rᵀv_c; 0] + C_A(ν_r) ν_r + D(ν_r) ν_r + g(R).
///
/// The M_A [ω × Rᵀv_c; 0] term is M_A (ν̇_r − ν̇): the body-frame derivative of the relative
/// velocity of a body rotating in a constant current [Fossen1994, Sec. 3.4 / Fossen2011 Ch. 8].
/// The same code serves the vehicle and every link (the modularity of the paper).

#include <string>

#include "uvms/detail/validate.hpp"
#include "uvms/fields.hpp"
#include "uvms/model/hydrodynamics.hpp"
#include "uvms/model/rigid_body.hpp"
#include "uvms/spatial/cross.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Parameters of one body, plain data. Everything is in the body frame, about its origin unless
/// said otherwise. Validated by validate() (called when a ChainModel is built).
struct BodyParameters {
  std::string name = "body";
  double mass = 1.0;                  ///< [kg], > 0
  Vector3 r_G = Vector3::Zero();      ///< centre of gravity [m]
  Matrix3 I_G = Matrix3::Identity();  ///< inertia about the centre of gravity [kg m²], SPD
  double volume = 1e-3;               ///< displaced volume Δ [m³], ≥ 0 (0: a dry body)
  Vector3 r_B = Vector3::Zero();      ///< centre of buoyancy [m]
  Matrix6 M_A = Matrix6::Zero();      ///< added mass about the origin, symmetric PSD
  Damping damping;                    ///< linear and quadratic damping

  /// Throws std::invalid_argument naming `prefix.field` and the value for any bad entry.
  void validate(const std::string& prefix) const {
    using namespace detail;
    require_positive(prefix + ".mass", mass);
    require_finite(prefix + ".r_G", r_G);
    require_symmetric_psd(prefix + ".I_G", I_G, /*definite=*/true);
    require_nonnegative(prefix + ".volume", volume);
    require_finite(prefix + ".r_B", r_B);
    require_symmetric_psd(prefix + ".M_A", M_A, /*definite=*/false);
    require_finite(prefix + ".damping.D_lin", damping.D_lin);
    const Matrix6 D_sym = 0.5 * (damping.D_lin + damping.D_lin.transpose());
    require_symmetric_psd(prefix + ".damping.D_lin (symmetric part)", D_sym, false);
    require_nonnegative(prefix + ".damping.D_quad", damping.D_quad);
    require_nonnegative(prefix + ".damping.drag_norm", damping.drag_norm);
    require_finite(prefix + ".damping.r_D", damping.r_D);
  }
};

/// The fields of a BodyParameters (see uvms/fields.hpp).
constexpr auto fields(Tag<BodyParameters>) {
  using B = BodyParameters;
  return std::make_tuple(field("name", &B::name, "body name"), field("mass", &B::mass, "[kg], > 0"),
                         field("r_G", &B::r_G, "centre of gravity, body frame [m]"),
                         field("I_G", &B::I_G, "inertia about the CoG [kg m^2], SPD"),
                         field("volume", &B::volume, "displaced volume [m^3], > 0"),
                         field("r_B", &B::r_B, "centre of buoyancy [m]"),
                         field("M_A", &B::M_A, "added mass about the origin, symmetric PSD"),
                         field("damping", &B::damping, "linear and quadratic damping, Eq. (3)"));
}

/// A validated body with the constants derived from its parameters and the environment.
struct BodyModel {
  BodyParameters params;
  Matrix6 M_RB = Matrix6::Identity();  ///< rigid-body inertia about the origin
  Matrix6 M = Matrix6::Identity();     ///< M_RB + M_A: the inertia used by the recursions
  double weight = 0.0;                 ///< W = m g [N]
  double buoyancy = 0.0;               ///< B = ρ Δ g [N]
  Matrix3 I_O = Matrix3::Identity();   ///< rotational inertia about the origin (M_RB's corner)
  Vector6 D_lin_diagonal = Vector6::Zero();  ///< D_lin's diagonal, used when it is diagonal
  bool D_lin_is_diagonal = true;             ///< (the paper's is: 6 products instead of 36)
  Vector3 restoring_arm = Vector3::Zero();   ///< W r_G − B r_B [N m]: g(R)'s moment arm

  BodyModel() = default;
  BodyModel(const BodyParameters& p, const Environment& env, const std::string& prefix)
      : params(p) {
    p.validate(prefix);
    M_RB = rigid_body_mass_matrix(p.mass, p.r_G, p.I_G);
    M = M_RB + p.M_A;
    M = 0.5 * (M + M.transpose()).eval();
    detail::require_symmetric_psd(prefix + " total inertia M_RB + M_A", M, true);
    weight = p.mass * env.g;
    buoyancy = env.rho * p.volume * env.g;
    I_O = M_RB.bottomRightCorner<3, 3>();
    restoring_arm = weight * p.r_G - buoyancy * p.r_B;
    D_lin_diagonal = p.damping.D_lin.diagonal();
    D_lin_is_diagonal = Matrix6(p.damping.D_lin.diagonal().asDiagonal()) == p.damping.D_lin;
  }

  /// M_RB ν without the 6 × 6 product: [m (v − r_G × ω); m r_G × v + I_O ω] (45 flops, not 66).
  [[nodiscard]] Vector6 rigid_body_momentum(const Vector6& nu) const noexcept {
    double p[6];
    rigid_body_momentum(nu, p);
    return Vector6::Map(p);
  }

  /// The same, written into the plain array `p` (the form detail::body_bias uses).
  void rigid_body_momentum(const Vector6& nu, double (&p)[6]) const noexcept {
    const double v0 = nu[0], v1 = nu[1], v2 = nu[2], w0 = nu[3], w1 = nu[4], w2 = nu[5];
    const double m = params.mass;
    const Vector3& g = params.r_G;
    p[0] = m * (v0 - (g[1] * w2 - g[2] * w1));
    p[1] = m * (v1 - (g[2] * w0 - g[0] * w2));
    p[2] = m * (v2 - (g[0] * w1 - g[1] * w0));
    p[3] = m * (g[1] * v2 - g[2] * v1) + (I_O(0, 0) * w0 + I_O(0, 1) * w1 + I_O(0, 2) * w2);
    p[4] = m * (g[2] * v0 - g[0] * v2) + (I_O(1, 0) * w0 + I_O(1, 1) * w1 + I_O(1, 2) * w2);
    p[5] = m * (g[0] * v1 - g[1] * v0) + (I_O(2, 0) * w0 + I_O(2, 1) * w1 + I_O(2, 2) * w2);
  }

  /// damping_wrench(params.damping, ν_r), with D_lin's diagonal path when it is diagonal.
  [[nodiscard]] Vector6 damping(const Vector6& nu_rel) const noexcept {
    return D_lin_is_diagonal ? damping_wrench(params.damping, nu_rel, D_lin_diagonal)
                             : damping_wrench(params.damping, nu_rel);
  }

  /// The true 9 parameters of the paper's regressor, Eq. (14), for this body in a current that
  /// exerts no force (θ = [W r_G − B r_B; (B − W) z; 0]); see control/regressor.hpp.
  [[nodiscard]] Vector9 restoring_parameters() const noexcept {
    Vector9 th = Vector9::Zero();
    th.head<3>() = weight * params.r_G - buoyancy * params.r_B;
    th[5] = buoyancy - weight;
    return th;
  }

  /// Bias wrench b(ν, R) of the body equation (3) with the added mass inside M (see @file):
  /// everything but M ν̇. O(1), no allocation.
  ///
  ///     b = C_RB(ν) ν + C_A(ν_r) ν_r + M_A [ω × Rᵀv_c; 0] + D(ν_r) ν_r + g(R)
  ///
  /// with C(ν) ν = ν ×* (M ν) (force_cross), D(ν_r) ν_r = −damping(ν_r) and g(R) =
  /// −restoring_wrench(R).
  ///
  /// @param nu         body twist [v; ω] in the body frame
  /// @param R_W        body orientation (body → inertial)
  /// @param current_W  current velocity in the inertial frame
  [[nodiscard]] Vector6 bias(const Vector6& nu, const Matrix3& R_W,
                             const Vector3& current_W) const noexcept {
    const Vector6 nu_r = relative_twist(nu, R_W, current_W);
    Vector6 rotating_current = Vector6::Zero();  // [ω × Rᵀv_c; 0]
    rotating_current.head<3>() = nu.tail<3>().cross(R_W.transpose() * current_W);
    return force_cross(nu, M_RB * nu) + force_cross(nu_r, params.M_A * nu_r) +
           params.M_A * rotating_current - damping(nu_r) -
           restoring_wrench(R_W, weight, buoyancy, params.r_G, params.r_B);
  }

  /// The same, written into `out`.
  void bias(const Vector6& nu, const Matrix3& R_W, const Vector3& current_W,
            Vector6& out) const noexcept {
    out = bias(nu, R_W, current_W);
  }

  /// Kinetic energy ½ νᵀ M_RB ν + ½ ν_rᵀ M_A ν_r of the body and its added fluid [J].
  [[nodiscard]] double kinetic_energy(const Vector6& nu, const Matrix3& R_W,
                                      const Vector3& current_W) const noexcept {
    const Vector6 nu_rel = relative_twist(nu, R_W, current_W);
    return 0.5 * nu.dot(M_RB * nu) + 0.5 * nu_rel.dot(params.M_A * nu_rel);
  }
};

}  // namespace uvms
