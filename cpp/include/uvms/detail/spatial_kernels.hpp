#pragma once
/// @file
/// Hand-scalarised forms of the spatial primitives of spatial/transform.hpp and
/// spatial/cross.hpp, for the recursions of the control step and the dynamics. Each computes
/// what its readable namesake computes (tests/cpp/test_detail_kernels.cpp: equal on random
/// inputs); they are faster in the recursions (bench/README.md, "What changed in the fourth pass").

#include "uvms/spatial/transform.hpp"
#include "uvms/types.hpp"

namespace uvms::detail {

/// C = A B for 3 × 3 matrices; C may alias A or B.
inline void multiply3(const Matrix3& A, const Matrix3& B, Matrix3& C) noexcept {
  double c[9];
  for (int col = 0; col < 3; ++col) {
    const double b0 = B(0, col), b1 = B(1, col), b2 = B(2, col);
    c[3 * col + 0] = A(0, 0) * b0 + A(0, 1) * b1 + A(0, 2) * b2;
    c[3 * col + 1] = A(1, 0) * b0 + A(1, 1) * b1 + A(1, 2) * b2;
    c[3 * col + 2] = A(2, 0) * b0 + A(2, 1) * b1 + A(2, 2) * b2;
  }
  for (int k = 0; k < 9; ++k) C.data()[k] = c[k];
}

/// uvms::compose: out = a ∘ b; out may alias a or b.
inline void compose(const Transform& a, const Transform& b, Transform& out) noexcept {
  const Matrix3& R = a.R;
  const double r0 = R(0, 0) * b.r[0] + R(0, 1) * b.r[1] + R(0, 2) * b.r[2] + a.r[0];
  const double r1 = R(1, 0) * b.r[0] + R(1, 1) * b.r[1] + R(1, 2) * b.r[2] + a.r[1];
  const double r2 = R(2, 0) * b.r[0] + R(2, 1) * b.r[1] + R(2, 2) * b.r[2] + a.r[2];
  multiply3(a.R, b.R, out.R);
  out.r[0] = r0;
  out.r[1] = r1;
  out.r[2] = r2;
}

/// uvms::transport_wrench: U h, Eq. (1).
[[nodiscard]] inline Vector6 transport_wrench(const Transform& X, const Vector6& h) noexcept {
  const Matrix3& R = X.R;
  const Vector3& r = X.r;
  const double f0 = R(0, 0) * h[0] + R(0, 1) * h[1] + R(0, 2) * h[2];
  const double f1 = R(1, 0) * h[0] + R(1, 1) * h[1] + R(1, 2) * h[2];
  const double f2 = R(2, 0) * h[0] + R(2, 1) * h[1] + R(2, 2) * h[2];
  Vector6 out;
  out[0] = f0;
  out[1] = f1;
  out[2] = f2;
  out[3] = R(0, 0) * h[3] + R(0, 1) * h[4] + R(0, 2) * h[5] + (r[1] * f2 - r[2] * f1);
  out[4] = R(1, 0) * h[3] + R(1, 1) * h[4] + R(1, 2) * h[5] + (r[2] * f0 - r[0] * f2);
  out[5] = R(2, 0) * h[3] + R(2, 1) * h[4] + R(2, 2) * h[5] + (r[0] * f1 - r[1] * f0);
  return out;
}

/// uvms::transport_twist (Uᵀ ν, Eq. (2)) on plain arrays of 6 coefficients; `out` must not
/// alias `nu`.
[[gnu::always_inline]] inline void transport_twist_into(const Transform& X, const double* nu,
                                                        double* out) noexcept {
  const Matrix3& R = X.R;
  const Vector3& r = X.r;
  const double v0 = nu[0] + (nu[4] * r[2] - nu[5] * r[1]);
  const double v1 = nu[1] + (nu[5] * r[0] - nu[3] * r[2]);
  const double v2 = nu[2] + (nu[3] * r[1] - nu[4] * r[0]);
  out[0] = R(0, 0) * v0 + R(1, 0) * v1 + R(2, 0) * v2;
  out[1] = R(0, 1) * v0 + R(1, 1) * v1 + R(2, 1) * v2;
  out[2] = R(0, 2) * v0 + R(1, 2) * v1 + R(2, 2) * v2;
  out[3] = R(0, 0) * nu[3] + R(1, 0) * nu[4] + R(2, 0) * nu[5];
  out[4] = R(0, 1) * nu[3] + R(1, 1) * nu[4] + R(2, 1) * nu[5];
  out[5] = R(0, 2) * nu[3] + R(1, 2) * nu[4] + R(2, 2) * nu[5];
}

/// uvms::transport_twist: Uᵀ ν, Eq. (2).
[[nodiscard]] inline Vector6 transport_twist(const Transform& X, const Vector6& nu) noexcept {
  Vector6 out;
  transport_twist_into(X, nu.data(), out.data());
  return out;
}

/// uvms::propagate_twist (Transform form): ν_{i+1} = Uᵀ ν_i + q̇_{i+1} z_i^{i+1}, Eq. (2);
/// nu_ip1 may alias nu_i.
inline void propagate_twist(const Transform& X, const Vector6& nu_i, double qdot_ip1,
                            const Vector6& axis_ip1, Vector6& nu_ip1) noexcept {
  const Matrix3& R = X.R;
  const Vector3& r = X.r;
  const double v0 = nu_i[0] + (nu_i[4] * r[2] - nu_i[5] * r[1]);
  const double v1 = nu_i[1] + (nu_i[5] * r[0] - nu_i[3] * r[2]);
  const double v2 = nu_i[2] + (nu_i[3] * r[1] - nu_i[4] * r[0]);
  const Vector6& z = axis_ip1;
  const double w0 = R(0, 0) * nu_i[3] + R(1, 0) * nu_i[4] + R(2, 0) * nu_i[5] + qdot_ip1 * z[3];
  const double w1 = R(0, 1) * nu_i[3] + R(1, 1) * nu_i[4] + R(2, 1) * nu_i[5] + qdot_ip1 * z[4];
  const double w2 = R(0, 2) * nu_i[3] + R(1, 2) * nu_i[4] + R(2, 2) * nu_i[5] + qdot_ip1 * z[5];
  Vector6& out = nu_ip1;
  out[0] = R(0, 0) * v0 + R(1, 0) * v1 + R(2, 0) * v2 + qdot_ip1 * z[0];
  out[1] = R(0, 1) * v0 + R(1, 1) * v1 + R(2, 1) * v2 + qdot_ip1 * z[1];
  out[2] = R(0, 2) * v0 + R(1, 2) * v1 + R(2, 2) * v2 + qdot_ip1 * z[2];
  out[3] = w0;
  out[4] = w1;
  out[5] = w2;
}

/// uvms::propagate_wrench: out = h_own + U h_child, Eqs. (1), (15); out may alias h_own or
/// h_child.
inline void propagate_wrench(const Vector6& h_own, const Transform& X, const Vector6& h_child,
                             Vector6& out) noexcept {
  const Matrix3& R = X.R;
  const Vector3& r = X.r;
  const Vector6& h = h_child;
  const double f0 = R(0, 0) * h[0] + R(0, 1) * h[1] + R(0, 2) * h[2];
  const double f1 = R(1, 0) * h[0] + R(1, 1) * h[1] + R(1, 2) * h[2];
  const double f2 = R(2, 0) * h[0] + R(2, 1) * h[1] + R(2, 2) * h[2];
  const double m0 = R(0, 0) * h[3] + R(0, 1) * h[4] + R(0, 2) * h[5] + (r[1] * f2 - r[2] * f1);
  const double m1 = R(1, 0) * h[3] + R(1, 1) * h[4] + R(1, 2) * h[5] + (r[2] * f0 - r[0] * f2);
  const double m2 = R(2, 0) * h[3] + R(2, 1) * h[4] + R(2, 2) * h[5] + (r[0] * f1 - r[1] * f0);
  const double o0 = h_own[0] + f0, o1 = h_own[1] + f1, o2 = h_own[2] + f2;
  const double o3 = h_own[3] + m0, o4 = h_own[4] + m1, o5 = h_own[5] + m2;
  out[0] = o0;
  out[1] = o1;
  out[2] = o2;
  out[3] = o3;
  out[4] = o4;
  out[5] = o5;
}

/// uvms::motion_cross: ν × m.
[[nodiscard]] inline Vector6 motion_cross(const Vector6& nu, const Vector6& m) noexcept {
  const double v0 = nu[0], v1 = nu[1], v2 = nu[2], w0 = nu[3], w1 = nu[4], w2 = nu[5];
  Vector6 out;
  out[0] = (w1 * m[2] - w2 * m[1]) + (v1 * m[5] - v2 * m[4]);
  out[1] = (w2 * m[0] - w0 * m[2]) + (v2 * m[3] - v0 * m[5]);
  out[2] = (w0 * m[1] - w1 * m[0]) + (v0 * m[4] - v1 * m[3]);
  out[3] = w1 * m[5] - w2 * m[4];
  out[4] = w2 * m[3] - w0 * m[5];
  out[5] = w0 * m[4] - w1 * m[3];
  return out;
}

/// uvms::force_cross (ν ×* f) on plain arrays of 6 coefficients; `out` must not alias `nu` or
/// `f`.
[[gnu::always_inline]] inline void force_cross_into(const double* nu, const double* f,
                                                    double* out) noexcept {
  const double v0 = nu[0], v1 = nu[1], v2 = nu[2], w0 = nu[3], w1 = nu[4], w2 = nu[5];
  out[0] = w1 * f[2] - w2 * f[1];
  out[1] = w2 * f[0] - w0 * f[2];
  out[2] = w0 * f[1] - w1 * f[0];
  out[3] = (v1 * f[2] - v2 * f[1]) + (w1 * f[5] - w2 * f[4]);
  out[4] = (v2 * f[0] - v0 * f[2]) + (w2 * f[3] - w0 * f[5]);
  out[5] = (v0 * f[1] - v1 * f[0]) + (w0 * f[4] - w1 * f[3]);
}

}  // namespace uvms::detail
