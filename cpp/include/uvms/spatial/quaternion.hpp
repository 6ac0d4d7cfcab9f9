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

/// Rotation matrix R of a unit quaternion [η, ε]: R = (η² − εᵀε) I + 2 ε εᵀ + 2 η S(ε)
/// (written out: 28 flops).
[[nodiscard]] inline Matrix3 quat_to_rotation(const Vector4& q) noexcept {
  const double eta = q[0], x = q[1], y = q[2], z = q[3];
  const double d = eta * eta - (x * x + y * y + z * z);
  const double x2 = 2.0 * x, y2 = 2.0 * y, z2 = 2.0 * z;
  const double ex = eta * x2, ey = eta * y2, ez = eta * z2;
  Matrix3 R;
  R(0, 0) = d + x2 * x;
  R(1, 0) = x2 * y + ez;
  R(2, 0) = x2 * z - ey;
  R(0, 1) = x2 * y - ez;
  R(1, 1) = d + y2 * y;
  R(2, 1) = y2 * z + ex;
  R(0, 2) = x2 * z + ey;
  R(1, 2) = y2 * z - ex;
  R(2, 2) = d + z2 * z;
  return R;
}

/// Unit quaternion [η, ε] (η ≥ 0) of a rotation matrix, by Shepperd's method (the largest of
/// 4η², 4ε_x², 4ε_y², 4ε_z² taken from the diagonal, the rest from the off-diagonal sums and
/// differences), normalised.
[[nodiscard]] inline Vector4 rotation_to_quat(const Matrix3& R) noexcept {
  const double t = R(0, 0) + R(1, 1) + R(2, 2);
  double w, x, y, z;
  if (t > 0.0) {
    const double s = 2.0 * std::sqrt(t + 1.0);  // 4 η
    w = 0.25 * s;
    x = (R(2, 1) - R(1, 2)) / s;
    y = (R(0, 2) - R(2, 0)) / s;
    z = (R(1, 0) - R(0, 1)) / s;
  } else if (R(0, 0) > R(1, 1) && R(0, 0) > R(2, 2)) {
    const double s = 2.0 * std::sqrt(1.0 + R(0, 0) - R(1, 1) - R(2, 2));  // 4 |ε_x|
    w = (R(2, 1) - R(1, 2)) / s;
    x = 0.25 * s;
    y = (R(0, 1) + R(1, 0)) / s;
    z = (R(0, 2) + R(2, 0)) / s;
  } else if (R(1, 1) > R(2, 2)) {
    const double s = 2.0 * std::sqrt(1.0 + R(1, 1) - R(0, 0) - R(2, 2));  // 4 |ε_y|
    w = (R(0, 2) - R(2, 0)) / s;
    x = (R(0, 1) + R(1, 0)) / s;
    y = 0.25 * s;
    z = (R(1, 2) + R(2, 1)) / s;
  } else {
    const double s = 2.0 * std::sqrt(1.0 + R(2, 2) - R(0, 0) - R(1, 1));  // 4 |ε_z|
    w = (R(1, 0) - R(0, 1)) / s;
    x = (R(0, 2) + R(2, 0)) / s;
    y = (R(1, 2) + R(2, 1)) / s;
    z = 0.25 * s;
  }
  double k = 1.0 / std::sqrt(w * w + x * x + y * y + z * z);
  if (w < 0.0) k = -k;
  return Vector4(k * w, k * x, k * y, k * z);
}

/// Quaternion product a ⊗ b, scalar first: {η_a η_b − ε_aᵀε_b, η_a ε_b + η_b ε_a + ε_a × ε_b}.
[[nodiscard]] inline Vector4 quat_multiply(const Vector4& a, const Vector4& b) noexcept {
  Vector4 c;
  c[0] = a[0] * b[0] - (a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
  c[1] = a[0] * b[1] + b[0] * a[1] + (a[2] * b[3] - a[3] * b[2]);
  c[2] = a[0] * b[2] + b[0] * a[2] + (a[3] * b[1] - a[1] * b[3]);
  c[3] = a[0] * b[3] + b[0] * a[3] + (a[1] * b[2] - a[2] * b[1]);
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
