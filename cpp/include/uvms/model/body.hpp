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

  /// The same, written into the plain array `p` coefficient by coefficient (see transport_wrench
  /// in spatial/wrench_transport.hpp): the form bias() uses, which keeps it in registers.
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
  /// @param nu         body twist [v; ω] in the body frame
  /// @param R_W        body orientation (body → inertial)
  /// @param current_W  current velocity in the inertial frame
  [[nodiscard]] Vector6 bias(const Vector6& nu, const Matrix3& R_W,
                             const Vector3& current_W) const noexcept {
    Vector6 b;
    bias(nu, R_W, current_W, b);
    return b;
  }

  /// The same, written into `out` (which must not alias nu): the terms of b in Eq. (3), in order,
  ///     ν ×* (M_RB ν) + ν_r ×* (M_A ν_r) + M_A [ω × Rᵀv_c; 0] − w_D(ν_r) − g_w(R),
  /// with ×* the force cross product (force_cross: C(ν) ν = ν ×* (M ν)), w_D the damping wrench
  /// (damping_wrench) and g_w the restoring one (restoring_wrench). One pass coefficient by
  /// coefficient (see transport_wrench in wrench_transport.hpp), sharing M_RB ν
  /// (rigid_body_momentum), ×* (detail::force_cross_into) and the damping law
  /// (detail::damping_wrench_into) in the same form.
  void bias(const Vector6& nu, const Matrix3& R_W, const Vector3& current_W,
            Vector6& out) const noexcept {
    const Matrix3& R = R_W;
    const Vector3& c = current_W;
    const double v0 = nu[0], v1 = nu[1], v2 = nu[2], w0 = nu[3], w1 = nu[4], w2 = nu[5];
    // Rᵀ v_c and ν_r = [v − Rᵀ v_c; ω]
    const double c0 = R(0, 0) * c[0] + R(1, 0) * c[1] + R(2, 0) * c[2];
    const double c1 = R(0, 1) * c[0] + R(1, 1) * c[1] + R(2, 1) * c[2];
    const double c2 = R(0, 2) * c[0] + R(1, 2) * c[1] + R(2, 2) * c[2];
    const double r[6] = {v0 - c0, v1 - c1, v2 - c2, w0, w1, w2};
    // p = M_RB ν
    double p[6];
    rigid_body_momentum(nu, p);
    // C_RB(ν) ν = ν ×* (M_RB ν)
    double b[6];
    detail::force_cross_into(nu.data(), p, b);
    // q = M_A ν_r; e = M_A [ω × Rᵀv_c; 0] (the added mass's current term, see @file)
    const Matrix6& MA = params.M_A;
    const double d0 = w1 * c2 - w2 * c1, d1 = w2 * c0 - w0 * c2, d2 = w0 * c1 - w1 * c0;
    double q[6], e[6];
    for (int k = 0; k < 6; ++k) {
      q[k] = (MA(k, 0) * r[0] + MA(k, 1) * r[1] + MA(k, 2) * r[2]) +
             (MA(k, 3) * r[3] + MA(k, 4) * r[4] + MA(k, 5) * r[5]);
      e[k] = MA(k, 0) * d0 + MA(k, 1) * d1 + MA(k, 2) * d2;
    }
    // C_A(ν_r) ν_r = ν_r ×* q
    double a_cor[6];
    detail::force_cross_into(r, q, a_cor);
    for (int k = 0; k < 6; ++k) b[k] += a_cor[k] + e[k];
    // w_D(ν_r): the damping wrench about the origin (see Damping)
    double wD[6];
    detail::damping_wrench_into(params.damping, D_lin_is_diagonal, D_lin_diagonal.data(), r, wD);
    // restoring wrench: f = (W − B) Rᵀz, m = (W r_G − B r_B) × Rᵀz, Rᵀz = R's last row
    const double z0 = R(2, 0), z1 = R(2, 1), z2 = R(2, 2);
    const double fw = weight - buoyancy;
    const Vector3& a = restoring_arm;
    out[0] = b[0] - wD[0] - fw * z0;
    out[1] = b[1] - wD[1] - fw * z1;
    out[2] = b[2] - wD[2] - fw * z2;
    out[3] = b[3] - wD[3] - (a[1] * z2 - a[2] * z1);
    out[4] = b[4] - wD[4] - (a[2] * z0 - a[0] * z2);
    out[5] = b[5] - wD[5] - (a[0] * z1 - a[1] * z0);
  }

  /// Kinetic energy ½ νᵀ M_RB ν + ½ ν_rᵀ M_A ν_r of the body and its added fluid [J].
  [[nodiscard]] double kinetic_energy(const Vector6& nu, const Matrix3& R_W,
                                      const Vector3& current_W) const noexcept {
    const Vector6 nu_rel = relative_twist(nu, R_W, current_W);
    return 0.5 * nu.dot(M_RB * nu) + 0.5 * nu_rel.dot(params.M_A * nu_rel);
  }
};

}  // namespace uvms
