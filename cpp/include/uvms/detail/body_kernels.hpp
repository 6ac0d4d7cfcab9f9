#pragma once
/// @file
/// Hand-scalarised forms of the body equation's terms (model/body.hpp, model/hydrodynamics.hpp)
/// for the dynamics recursions: detail::body_bias computes BodyModel::bias, Eq. (3), in one
/// pass on plain arrays, with the damping law of damping_wrench (tests/cpp/
/// test_detail_kernels.cpp: equal on random bodies); faster in forward and inverse dynamics
/// (bench/README.md, "What changed in the fourth pass").

#include <cmath>

#include "uvms/detail/spatial_kernels.hpp"
#include "uvms/model/body.hpp"
#include "uvms/model/hydrodynamics.hpp"
#include "uvms/types.hpp"

namespace uvms::detail {

/// uvms::damping_wrench on plain arrays: `nu_rel` (ν_r) and `w` point to 6 coefficients each
/// (w may alias nu_rel). If `diagonal`, D_lin is the diagonal `D_lin_diagonal` (d.D_lin is not
/// read), else the dense d.D_lin (D_lin_diagonal is not read, it may be null).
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

/// BodyModel::bias of `body` written into `out` (which must not alias nu), its terms in order:
///     ν ×* (M_RB ν) + ν_r ×* (M_A ν_r) + M_A [ω × Rᵀv_c; 0] − w_D(ν_r) − g_w(R).
inline void body_bias(const BodyModel& body, const Vector6& nu, const Matrix3& R_W,
                      const Vector3& current_W, Vector6& out) noexcept {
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
  body.rigid_body_momentum(nu, p);
  // C_RB(ν) ν = ν ×* (M_RB ν)
  double b[6];
  force_cross_into(nu.data(), p, b);
  // q = M_A ν_r; e = M_A [ω × Rᵀv_c; 0]
  const Matrix6& MA = body.params.M_A;
  const double d0 = w1 * c2 - w2 * c1, d1 = w2 * c0 - w0 * c2, d2 = w0 * c1 - w1 * c0;
  double q[6], e[6];
  for (int k = 0; k < 6; ++k) {
    q[k] = (MA(k, 0) * r[0] + MA(k, 1) * r[1] + MA(k, 2) * r[2]) +
           (MA(k, 3) * r[3] + MA(k, 4) * r[4] + MA(k, 5) * r[5]);
    e[k] = MA(k, 0) * d0 + MA(k, 1) * d1 + MA(k, 2) * d2;
  }
  // C_A(ν_r) ν_r = ν_r ×* q
  double a_cor[6];
  force_cross_into(r, q, a_cor);
  for (int k = 0; k < 6; ++k) b[k] += a_cor[k] + e[k];
  // w_D(ν_r): the damping wrench about the origin
  double wD[6];
  damping_wrench_into(body.params.damping, body.D_lin_is_diagonal, body.D_lin_diagonal.data(), r,
                      wD);
  // restoring wrench: f = (W − B) Rᵀz, m = (W r_G − B r_B) × Rᵀz, Rᵀz = R's last row
  const double z0 = R(2, 0), z1 = R(2, 1), z2 = R(2, 2);
  const double fw = body.weight - body.buoyancy;
  const Vector3& a = body.restoring_arm;
  out[0] = b[0] - wD[0] - fw * z0;
  out[1] = b[1] - wD[1] - fw * z1;
  out[2] = b[2] - wD[2] - fw * z2;
  out[3] = b[3] - wD[3] - (a[1] * z2 - a[2] * z1);
  out[4] = b[4] - wD[4] - (a[2] * z0 - a[0] * z2);
  out[5] = b[5] - wD[5] - (a[0] * z1 - a[1] * z0);
}

}  // namespace uvms::detail
