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
  [[nodiscard]] Transform operator*(const Transform& other) const noexcept {
    Transform t;
    t.R.noalias() = R * other.R;
    t.r.noalias() = R * other.r;
    t.r += r;
    return t;
  }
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
[[nodiscard]] inline Vector6 transport_wrench(const Transform& X, const Vector6& h) noexcept {
  Vector6 out;
  out.head<3>().noalias() = X.R * h.head<3>();
  out.tail<3>().noalias() = X.R * h.tail<3>();
  out.tail<3>() += X.r.cross(out.head<3>());
  return out;
}

/// Uᵀ ν without forming U: twist ν of frame i seen at o_{i+1}, in frame i+1, Eq. (2):
///     v_{i+1} = Rᵀ (v_i + ω_i × r),   ω_{i+1} = Rᵀ ω_i.
[[nodiscard]] inline Vector6 transport_twist(const Transform& X, const Vector6& nu) noexcept {
  Vector6 out;
  const Vector3 v = nu.head<3>() + nu.tail<3>().cross(X.r);
  out.head<3>().noalias() = X.R.transpose() * v;
  out.tail<3>().noalias() = X.R.transpose() * nu.tail<3>();
  return out;
}

/// U M Uᵀ for a symmetric 6x6 M of frame i+1: the same inertia seen in frame i about o_i.
///
/// Structured, without forming U (about half the flops of the two dense 6 × 6 products):
/// U = T(r) blockdiag(R, R) with T(r) = [I 0; S(r) I]. With M = [A B; Bᵀ C], first the rotation,
/// A' = R A Rᵀ, B' = R B Rᵀ, C' = R C Rᵀ, then the shift, with P = B' − A' S(r):
///     U M Uᵀ = | A'   P                     |
///              | Pᵀ   C' + S(r) P + (S(r) B')ᵀ |
/// (A' S = −(S A')ᵀ as A' is symmetric; S X is the cross product r × each column of X).
/// M must be symmetric: the lower-left block is not read.
[[nodiscard]] inline Matrix6 transport_inertia(const Transform& X, const Matrix6& M) noexcept {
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
  // S(r) X, column by column
  const auto cross_cols = [&r](const Matrix3& Y) {
    Matrix3 Z;
    Z.col(0) = r.cross(Y.col(0));
    Z.col(1) = r.cross(Y.col(1));
    Z.col(2) = r.cross(Y.col(2));
    return Z;
  };
  const Matrix3 P = B + cross_cols(A).transpose();  // B' − A' S = B' + (S A')ᵀ
  Matrix6 out;
  out.topLeftCorner<3, 3>() = A;
  out.topRightCorner<3, 3>() = P;
  out.bottomLeftCorner<3, 3>() = P.transpose();
  out.bottomRightCorner<3, 3>() = C + cross_cols(P) + cross_cols(B).transpose();
  return out;
}

/// Twist of body i+1 from the twist of body i, Eq. (2). Writes into `nu_ip1`; no allocation.
///
/// @param axis_ip1  joint i+1 motion axis z_i^{i+1} in frame i+1, as a 6-vector:
///                  [z × p; z] revolute (p: o_i → o_{i+1}), [z; 0] prismatic.
inline void propagate_twist(const Matrix6& U_i_ip1, const Vector6& nu_i, double qdot_ip1,
                            const Vector6& axis_ip1, Vector6& nu_ip1) noexcept {
  // ν_{i+1} = Uᵀ ν_i + q̇_{i+1} z_i^{i+1}   (2)
  nu_ip1.noalias() = U_i_ip1.transpose() * nu_i;
  nu_ip1 += qdot_ip1 * axis_ip1;
}

/// Motion cross product ν × m in [linear; angular] order:
///     [ω × m_l + v × m_a;  ω × m_a]      (ν = [v; ω]).
[[nodiscard]] inline Vector6 motion_cross(const Vector6& nu, const Vector6& m) noexcept {
  Vector6 out;
  out.head<3>() = nu.tail<3>().cross(m.head<3>()) + nu.head<3>().cross(m.tail<3>());
  out.tail<3>() = nu.tail<3>().cross(m.tail<3>());
  return out;
}

/// Force cross product ν ×* f in [force; moment] order, so that C(ν) ν = ν ×* (M ν) is the
/// Coriolis-centripetal term of a body with symmetric inertia M in Fossen's skew form
/// [Fossen1994, Sec. 2.4]:
///     [ω × f;  v × f + ω × m]      (ν = [v; ω], f = [f; m]).
/// νᵀ (ν ×* f) = 0 for every f: this term does no work.
[[nodiscard]] inline Vector6 force_cross(const Vector6& nu, const Vector6& f) noexcept {
  Vector6 out;
  out.head<3>() = nu.tail<3>().cross(f.head<3>());
  out.tail<3>() = nu.head<3>().cross(f.head<3>()) + nu.tail<3>().cross(f.tail<3>());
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
