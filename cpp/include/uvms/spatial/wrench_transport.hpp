#pragma once
/// @file
/// Transport of wrenches and twists between adjacent body frames: the matrix U defined below
/// Eq. (2), the recursions (1)-(2) it drives, and the spatial cross products of the
/// Newton-Euler equations in body-fixed coordinates, in the paper's [linear; angular] order.

#include "uvms/spatial/skew.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// A rigid transform of frame b in frame a: orientation R (b → a) and origin r of b in a [m].
struct Transform {
  Matrix3 R = Matrix3::Identity();
  Vector3 r = Vector3::Zero();

  /// Composition: (this ∘ other) maps frame c (other's child) into this frame a.
  [[nodiscard]] Transform operator*(const Transform& other) const noexcept;
  /// Inverse transform (a in b).
  [[nodiscard]] Transform inverse() const noexcept {
    Transform t;
    t.R = R.transpose();
    t.r.noalias() = -(t.R * r);
    return t;
  }
  /// 4x4 homogeneous matrix.
  [[nodiscard]] Eigen::Matrix4d matrix() const noexcept {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() = r;
    return T;
  }
};

/// C = A B for 3 × 3 matrices, coefficient by coefficient (see transport_wrench); C may alias
/// A or B.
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

/// out = a ∘ b (frame c of b, in frame a of a); out may alias a or b.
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

inline Transform Transform::operator*(const Transform& other) const noexcept {
  Transform t;
  compose(*this, other, t);
  return t;
}

/// Wrench transport matrix U_{i+1}^i (defined below Eq. (2)).
///
///     U = | R        0 |     R = R_i_ip1 : orientation of frame i+1 in frame i
///         | S(r) R   R |     r = r_i_ip1 : o_i → o_{i+1}, in frame i [m]
///
/// U maps a wrench of frame i+1 (moment about o_{i+1}) to frame i (moment about o_i), Eq. (1);
/// Uᵀ maps twists of frame i to frame i+1, Eq. (2).
[[nodiscard]] inline Matrix6 wrench_transport(const Matrix3& R_i_ip1,
                                              const Vector3& r_i_ip1) noexcept {
  Matrix6 U;
  U.topLeftCorner<3, 3>() = R_i_ip1;
  U.topRightCorner<3, 3>().setZero();
  U.bottomLeftCorner<3, 3>().noalias() = skew(r_i_ip1) * R_i_ip1;
  U.bottomRightCorner<3, 3>() = R_i_ip1;
  return U;
}

/// U h without forming U: wrench h of frame i+1 expressed in frame i, moment about o_i, Eq. (1).
///
/// Written coefficient by coefficient: Eigen would treat the 3-vector halves partly as SSE2
/// packets and partly as scalars, and the mixed-width stores and loads of the temporaries stall
/// store-to-load forwarding in the recursions (measured: the control step 0.72 -> 0.55 µs with
/// the primitives of this file and regressor.hpp in this form).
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

namespace detail {
/// transport_twist on plain arrays of 6 coefficients (`out` must not alias `nu`): for the
/// recursions that go on with the result coefficient by coefficient (a Vector6 returned by
/// scalar stores and read back by packets stalls, see transport_wrench). Always inlined.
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
}  // namespace detail

/// Uᵀ ν without forming U: twist ν of frame i seen at o_{i+1}, in frame i+1, Eq. (2):
///     v_{i+1} = Rᵀ (v_i + ω_i × r),   ω_{i+1} = Rᵀ ω_i
/// (coefficient by coefficient, see transport_wrench).
[[nodiscard]] inline Vector6 transport_twist(const Transform& X, const Vector6& nu) noexcept {
  Vector6 out;
  detail::transport_twist_into(X, nu.data(), out.data());
  return out;
}

/// out = base + U M Uᵀ for a symmetric 6x6 M of frame i+1: the same inertia seen in frame i
/// about o_i, added to `base` (which `out` may alias; `out` must not alias M).
///
/// Structured, without forming U (about half the flops of the two dense 6 × 6 products):
/// U = T(r) blockdiag(R, R) with T(r) = [I 0; S(r) I]. With M = [A B; Bᵀ C], first the rotation,
/// A' = R A Rᵀ, B' = R B Rᵀ, C' = R C Rᵀ, then the shift, with P = B' − A' S(r):
///     U M Uᵀ = | A'   P                     |
///              | Pᵀ   C' + S(r) P + (S(r) B')ᵀ |
/// (A' S = −(S A')ᵀ as A' is symmetric; S X is the cross product r × each column of X).
/// M must be symmetric: the lower-left block is not read. (Eigen's 3 × 3 products here measured
/// faster than the same written coefficient by coefficient: 6 × 6 and 3 × 3 blocks do not mix
/// packet and scalar accesses of one temporary the way the 3-vector halves of a twist do.)
inline void transported_inertia_plus(const Transform& X, const Matrix6& M, const Matrix6& base,
                                     Matrix6& out) noexcept {
  const Matrix3& R = X.R;
  const Vector3& r = X.r;
  Matrix3 tmp;
  Matrix3 A, B, C;
  tmp.noalias() = R * M.topLeftCorner<3, 3>();
  A.noalias() = tmp * R.transpose();
  tmp.noalias() = R * M.topRightCorner<3, 3>();
  B.noalias() = tmp * R.transpose();
  tmp.noalias() = R * M.bottomRightCorner<3, 3>();
  C.noalias() = tmp * R.transpose();
  const auto cross_cols = [&r](const Matrix3& Y) {
    Matrix3 Z;
    Z.col(0) = r.cross(Y.col(0));
    Z.col(1) = r.cross(Y.col(1));
    Z.col(2) = r.cross(Y.col(2));
    return Z;
  };
  const Matrix3 P = B + cross_cols(A).transpose();
  out.topLeftCorner<3, 3>() = base.topLeftCorner<3, 3>() + A;
  out.topRightCorner<3, 3>() = base.topRightCorner<3, 3>() + P;
  out.bottomLeftCorner<3, 3>() = base.bottomLeftCorner<3, 3>() + P.transpose();
  out.bottomRightCorner<3, 3>() =
      base.bottomRightCorner<3, 3>() + (C + cross_cols(P) + cross_cols(B).transpose());
}

/// out += U M Uᵀ (see transported_inertia_plus; out must not alias M).
inline void add_transported_inertia(const Transform& X, const Matrix6& M, Matrix6& out) noexcept {
  transported_inertia_plus(X, M, out, out);
}

/// U M Uᵀ (see add_transported_inertia).
[[nodiscard]] inline Matrix6 transport_inertia(const Transform& X, const Matrix6& M) noexcept {
  Matrix6 out = Matrix6::Zero();
  add_transported_inertia(X, M, out);
  return out;
}

/// Twist of body i+1 from the twist of body i, Eq. (2), through a formed U. Writes into
/// `nu_ip1`; no allocation.
///
/// @param axis_ip1  joint i+1 motion axis z_i^{i+1} in frame i+1, as a 6-vector:
///                  [z × p; z] revolute (p: o_i → o_{i+1}), [z; 0] prismatic.
inline void propagate_twist(const Matrix6& U_i_ip1, const Vector6& nu_i, double qdot_ip1,
                            const Vector6& axis_ip1, Vector6& nu_ip1) noexcept {
  // ν_{i+1} = Uᵀ ν_i + q̇_{i+1} z_i^{i+1}   (2)
  nu_ip1.noalias() = U_i_ip1.transpose() * nu_i;
  nu_ip1 += qdot_ip1 * axis_ip1;
}

/// Eq. (2) in one pass without forming U: ν_{i+1} = Uᵀ ν_i + q̇_{i+1} z_i^{i+1}, with the
/// transform X of frame i+1 in frame i, written into `nu_ip1` (which may alias nu_i). Coefficient
/// by coefficient and straight into the destination: a returned temporary copied by packets
/// would stall on its scalar stores (see transport_wrench).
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

/// Eq. (1) / (15) in one pass without forming U: out = h_own + U h_child, the wrench h_child of
/// frame i+1 moved to frame i (moment about o_i) and added to h_own (coefficient by coefficient,
/// straight into `out`, which may alias h_own or h_child).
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

/// Motion cross product ν × m in [linear; angular] order:
///     [ω × m_l + v × m_a;  ω × m_a]      (ν = [v; ω]).
[[nodiscard]] inline Vector6 motion_cross(const Vector6& nu, const Vector6& m) noexcept {
  const double v0 = nu[0], v1 = nu[1], v2 = nu[2], w0 = nu[3], w1 = nu[4], w2 = nu[5];
  Vector6 out;  // coefficient by coefficient (see transport_wrench)
  out[0] = (w1 * m[2] - w2 * m[1]) + (v1 * m[5] - v2 * m[4]);
  out[1] = (w2 * m[0] - w0 * m[2]) + (v2 * m[3] - v0 * m[5]);
  out[2] = (w0 * m[1] - w1 * m[0]) + (v0 * m[4] - v1 * m[3]);
  out[3] = w1 * m[5] - w2 * m[4];
  out[4] = w2 * m[3] - w0 * m[5];
  out[5] = w0 * m[4] - w1 * m[3];
  return out;
}

namespace detail {
/// force_cross on plain arrays of 6 coefficients (`out` must not alias `nu` or `f`), coefficient
/// by coefficient (see transport_wrench): force_cross and BodyModel::bias (both of its Coriolis
/// terms) share it. Always inlined, so that bias keeps its operands in registers.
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
}  // namespace detail

/// Force cross product ν ×* f in [force; moment] order, so that C(ν) ν = ν ×* (M ν) is the
/// Coriolis-centripetal term of a body with symmetric inertia M in Fossen's skew form
/// [Fossen1994, Sec. 2.4]:
///     [ω × f;  v × f + ω × m]      (ν = [v; ω], f = [f; m]).
/// νᵀ (ν ×* f) = 0 for every f: this term does no work.
[[nodiscard]] inline Vector6 force_cross(const Vector6& nu, const Vector6& f) noexcept {
  Vector6 out;
  detail::force_cross_into(nu.data(), f.data(), out.data());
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

/// Transform of a 6x6 inertia given at a point c (offset r_c from the origin, same axes) to the
/// origin: M_o = Xᵀ M_c X with X = [I −S(r_c); 0 I] the twist map o → c.
[[nodiscard]] inline Matrix6 shift_inertia(const Matrix6& M_c, const Vector3& r_c) noexcept {
  Matrix6 X = Matrix6::Identity();
  X.topRightCorner<3, 3>() = -skew(r_c);
  Matrix6 tmp;
  tmp.noalias() = M_c * X;
  Matrix6 out;
  out.noalias() = X.transpose() * tmp;
  return out;
}

}  // namespace uvms
