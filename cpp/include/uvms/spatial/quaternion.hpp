#pragma once
/// @file
/// Unit quaternions Q = {η, ε}, scalar first at every API boundary (paper Sec. 1, [Siciliano]).
///
/// The library stores a quaternion as Vector4 [η, ε_x, ε_y, ε_z]. Eigen's Quaterniond keeps
/// (x, y, z, w) in coeffs() while its four-scalar constructor takes w first: the two named
/// conversions below are the only places that touch that ordering.

#include <Eigen/Geometry>
#include <cmath>

#include "uvms/spatial/skew.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Eigen quaternion from [η, ε] (scalar first). No normalisation.
[[nodiscard]] inline Eigen::Quaterniond quat_from_wxyz(const Vector4& q) noexcept {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

/// [η, ε] (scalar first) from an Eigen quaternion.
[[nodiscard]] inline Vector4 quat_to_wxyz(const Eigen::Quaterniond& q) noexcept {
  return Vector4(q.w(), q.x(), q.y(), q.z());
}

/// Identity quaternion [1, 0, 0, 0].
[[nodiscard]] inline Vector4 quat_identity() noexcept { return Vector4(1.0, 0.0, 0.0, 0.0); }

/// Rotation matrix R of a unit quaternion [η, ε]: R = (η² − εᵀε) I + 2 ε εᵀ + 2 η S(ε).
[[nodiscard]] inline Matrix3 quat_to_rotation(const Vector4& q) noexcept {
  const double eta = q[0];
  const Vector3 eps = q.tail<3>();
  Matrix3 R = (eta * eta - eps.squaredNorm()) * Matrix3::Identity();
  R.noalias() += 2.0 * eps * eps.transpose();
  R.noalias() += 2.0 * eta * skew(eps);
  return R;
}

/// Unit quaternion [η, ε] (η ≥ 0) of a rotation matrix.
[[nodiscard]] inline Vector4 rotation_to_quat(const Matrix3& R) noexcept {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return quat_to_wxyz(q);
}

/// Quaternion product a ⊗ b, scalar first: {η_a η_b − ε_aᵀε_b, η_a ε_b + η_b ε_a + ε_a × ε_b}.
[[nodiscard]] inline Vector4 quat_multiply(const Vector4& a, const Vector4& b) noexcept {
  Vector4 c;
  c[0] = a[0] * b[0] - a.tail<3>().dot(b.tail<3>());
  c.tail<3>() = a[0] * b.tail<3>() + b[0] * a.tail<3>() + a.tail<3>().cross(b.tail<3>());
  return c;
}

/// Conjugate {η, −ε} (the inverse of a unit quaternion).
[[nodiscard]] inline Vector4 quat_conjugate(const Vector4& q) noexcept {
  return Vector4(q[0], -q[1], -q[2], -q[3]);
}

/// Error quaternion Q̃ = Q⁻¹ ⊗ Q_d used by Eq. (11): the rotation from the actual frame to the
/// desired one, expressed in the actual (body) frame, so that its vector part ε̃ is ε̃^0 of
/// Eq. (11). Sign chosen with η̃ ≥ 0 so that ε̃ = 0 ⇔ the attitudes coincide and the error is the
/// short way round.
[[nodiscard]] inline Vector4 quat_error(const Vector4& q, const Vector4& q_d) noexcept {
  Vector4 e = quat_multiply(quat_conjugate(q), q_d);
  if (e[0] < 0.0) e = -e;
  return e;
}

/// Quaternion rate from the body angular velocity ω (in the body frame):
///     Q̇ = ½ Q ⊗ {0, ω}:   η̇ = −½ εᵀ ω,   ε̇ = ½ (η I + S(ε)) ω.
[[nodiscard]] inline Vector4 quat_derivative(const Vector4& q, const Vector3& omega) noexcept {
  Vector4 d;
  d[0] = -0.5 * q.tail<3>().dot(omega);
  d.tail<3>() = 0.5 * (q[0] * omega + q.tail<3>().cross(omega));
  return d;
}

/// Quaternion of the rotation by the vector φ (axis·angle) [rad]: {cos(|φ|/2), sin(|φ|/2) φ/|φ|}.
[[nodiscard]] inline Vector4 quat_exp(const Vector3& phi) noexcept {
  const double angle = phi.norm();
  Vector4 q;
  if (angle < 1e-12) {
    q << 1.0, 0.5 * phi;  // first-order, exact to O(|φ|³)
    return q / q.norm();
  }
  q[0] = std::cos(0.5 * angle);
  q.tail<3>() = (std::sin(0.5 * angle) / angle) * phi;
  return q;
}

/// Quaternion of a rotation about a unit axis by an angle [rad].
[[nodiscard]] inline Vector4 quat_from_axis_angle(const Vector3& axis, double angle) noexcept {
  return quat_exp(angle * axis.normalized());
}

}  // namespace uvms
