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
#include "uvms/model/hydrodynamics.hpp"
#include "uvms/model/rigid_body.hpp"
#include "uvms/spatial/wrench_transport.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Parameters of one body, plain data. Everything is in the body frame, about its origin unless
/// said otherwise. Validated by validate() (called when a ChainModel is built).
struct BodyParameters {
  std::string name = "body";
  double mass = 1.0;                  ///< [kg], > 0
  Vector3 r_G = Vector3::Zero();      ///< centre of gravity [m]
  Matrix3 I_G = Matrix3::Identity();  ///< inertia about the centre of gravity [kg m²], SPD
  double volume = 1e-3;               ///< displaced volume Δ [m³], > 0
  Vector3 r_B = Vector3::Zero();      ///< centre of buoyancy [m]
  Matrix6 M_A = Matrix6::Zero();      ///< added mass about the origin, symmetric PSD
  Damping damping;                    ///< linear and quadratic damping

  /// Throws std::invalid_argument naming `prefix.field` and the value for any bad entry.
  void validate(const std::string& prefix) const {
    using namespace detail;
    require_positive(prefix + ".mass", mass);
    require_finite(prefix + ".r_G", r_G);
    require_symmetric_psd(prefix + ".I_G", I_G, /*definite=*/true);
    require_positive(prefix + ".volume", volume);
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
    D_lin_diagonal = p.damping.D_lin.diagonal();
    D_lin_is_diagonal = Matrix6(p.damping.D_lin.diagonal().asDiagonal()) == p.damping.D_lin;
  }

  /// M_RB ν without the 6 × 6 product: [m (v − r_G × ω); m r_G × v + I_O ω] (45 flops, not 66).
  [[nodiscard]] Vector6 rigid_body_momentum(const Vector6& nu) const noexcept {
    const Vector3 v = nu.head<3>(), w = nu.tail<3>();
    Vector6 h;
    h.head<3>() = params.mass * (v - params.r_G.cross(w));
    h.tail<3>().noalias() = I_O * w;
    h.tail<3>() += params.mass * params.r_G.cross(v);
    return h;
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
  /// @param nu         body twist [v; ω] in the body frame
  /// @param R_W        body orientation (body → inertial)
  /// @param current_W  current velocity in the inertial frame
  [[nodiscard]] Vector6 bias(const Vector6& nu, const Matrix3& R_W,
                             const Vector3& current_W) const noexcept {
    const Vector3 vc_b = R_W.transpose() * current_W;
    Vector6 nu_rel = nu;
    nu_rel.head<3>() -= vc_b;
    // C_RB(ν) ν = ν ×* (M_RB ν)
    Vector6 b = force_cross(nu, rigid_body_momentum(nu));
    // C_A(ν_r) ν_r = ν_r ×* (M_A ν_r)   (Fossen's skew form, relative velocity)
    b += force_cross(nu_rel, params.M_A * nu_rel);
    // M_A (ν̇_r − ν̇) = M_A [ω × Rᵀ v_c; 0] (only M_A's first three columns meet it)
    const Vector3 dv = nu.tail<3>().cross(vc_b);
    b.noalias() += params.M_A.leftCols<3>() * dv;
    // D(ν_r) ν_r and g(R): minus the damping and restoring wrenches on the body
    b -= damping(nu_rel);
    b -= restoring_wrench(R_W, weight, buoyancy, params.r_G, params.r_B);
    return b;
  }

  /// Kinetic energy ½ νᵀ M_RB ν + ½ ν_rᵀ M_A ν_r of the body and its added fluid [J].
  [[nodiscard]] double kinetic_energy(const Vector6& nu, const Matrix3& R_W,
                                      const Vector3& current_W) const noexcept {
    const Vector6 nu_rel = relative_twist(nu, R_W, current_W);
    return 0.5 * nu.dot(M_RB * nu) + 0.5 * nu_rel.dot(params.M_A * nu_rel);
  }
};

}  // namespace uvms
