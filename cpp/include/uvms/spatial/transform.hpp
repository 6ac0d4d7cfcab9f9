#pragma once
/// @file
/// Rigid transforms between adjacent body frames and the matrix U defined below Eq. (2), which
/// moves wrenches towards the base, Eq. (1), and (transposed) twists towards the tip, Eq. (2);
/// 6-vectors in the paper's order, twists [linear; angular] and wrenches [force; moment].

#include "uvms/fields.hpp"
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

/// The fields of a Transform (see uvms/fields.hpp).
constexpr auto fields(Tag<Transform>) {
  return std::make_tuple(field("R", &Transform::R, "rotation, child frame to parent frame"),
                         field("r", &Transform::r, "[m]"));
}

/// out = a ∘ b: R = R_a R_b, r = R_a r_b + r_a (frame c of b, in frame a of a); out may alias a
/// or b.
inline void compose(const Transform& a, const Transform& b, Transform& out) noexcept {
  const Vector3 r = a.R * b.r + a.r;
  const Matrix3 R = a.R * b.R;
  out.R = R;
  out.r = r;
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

/// U h without forming U, Eq. (1): the wrench h = [f; m] of frame i+1 expressed in frame i,
/// moment about o_i, for the transform X of frame i+1 in frame i:
///     f_i = R f,   m_i = R m + r × (R f)
[[nodiscard]] inline Vector6 transport_wrench(const Transform& X, const Vector6& h) noexcept {
  const Vector3 f = X.R * h.head<3>();
  Vector6 out;
  out << f, X.R * h.tail<3>() + X.r.cross(f);
  return out;
}

/// Uᵀ ν without forming U, Eq. (2): the twist ν = [v; ω] of frame i seen at o_{i+1}, in frame
/// i+1:
///     v_{i+1} = Rᵀ (v + ω × r),   ω_{i+1} = Rᵀ ω
[[nodiscard]] inline Vector6 transport_twist(const Transform& X, const Vector6& nu) noexcept {
  Vector6 out;
  out << X.R.transpose() * (nu.head<3>() + nu.tail<3>().cross(X.r)), X.R.transpose() * nu.tail<3>();
  return out;
}

/// Twist of body i+1 from the twist of body i through a formed U, Eq. (2):
///     ν_{i+1} = Uᵀ ν_i + q̇_{i+1} z_i^{i+1}
///
/// @param axis_ip1  joint i+1 motion axis z_i^{i+1} in frame i+1, as a 6-vector:
///                  [z × p; z] revolute (p: o_i → o_{i+1}), [z; 0] prismatic.
inline void propagate_twist(const Matrix6& U_i_ip1, const Vector6& nu_i, double qdot_ip1,
                            const Vector6& axis_ip1, Vector6& nu_ip1) noexcept {
  nu_ip1.noalias() = U_i_ip1.transpose() * nu_i;
  nu_ip1 += qdot_ip1 * axis_ip1;
}

/// The same through the transform X of frame i+1 in frame i (U not formed), Eq. (2):
///     ν_{i+1} = Uᵀ ν_i + q̇_{i+1} z_i^{i+1};   nu_ip1 may alias nu_i.
inline void propagate_twist(const Transform& X, const Vector6& nu_i, double qdot_ip1,
                            const Vector6& axis_ip1, Vector6& nu_ip1) noexcept {
  nu_ip1 = transport_twist(X, nu_i) + qdot_ip1 * axis_ip1;
}

/// Eq. (1) (and (15)) through the transform X of frame i+1 in frame i:
///     out = h_own + U h_child;   out may alias h_own or h_child.
inline void propagate_wrench(const Vector6& h_own, const Transform& X, const Vector6& h_child,
                             Vector6& out) noexcept {
  out = h_own + transport_wrench(X, h_child);
}

}  // namespace uvms
