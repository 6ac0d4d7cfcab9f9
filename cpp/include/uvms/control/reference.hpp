#pragma once
/// @file
/// What the controller is asked to follow (paper Sec. 3): the desired motion of the vehicle and
/// the joints that the inverse kinematics outputs, and the end-effector poses and references it
/// starts from.

#include <cmath>
#include <string>
#include <utility>

#include "uvms/detail/validate.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// A pose in the inertial frame: position [m] and unit quaternion [η, ε].
struct Pose {
  Vector3 p = Vector3::Zero();
  Vector4 Q = quat_identity();
};

/// End-effector reference at one instant, all in the inertial frame.
struct PoseReference {
  Vector3 p = Vector3::Zero();          ///< p_d,e [m]
  Vector3 v = Vector3::Zero();          ///< ṗ_d,e [m/s]
  Vector3 a = Vector3::Zero();          ///< p̈_d,e [m/s²]
  Vector4 Q = quat_identity();          ///< Q_d,e
  Vector3 omega = Vector3::Zero();      ///< ω_d,e [rad/s]
  Vector3 omega_dot = Vector3::Zero();  ///< ω̇_d,e [rad/s²]
};

/// Desired motion of the vehicle and the joints (output of the inverse kinematics).
struct Desired {
  Vector3 p0_W = Vector3::Zero();     ///< p_d,0 [m], inertial
  Vector4 Q0 = quat_identity();       ///< Q_d,0, [η, ε]
  Vector6 nu0 = Vector6::Zero();      ///< ν_d,0 in the desired vehicle frame
  Vector6 nu0_dot = Vector6::Zero();  ///< its derivative (desired frame)
  VectorX q;                          ///< q_d
  VectorX qdot;                       ///< q̇_d
  VectorX qddot;                      ///< q̈_d

  Desired() = default;
  explicit Desired(int n) : q(VectorX::Zero(n)), qdot(VectorX::Zero(n)), qddot(VectorX::Zero(n)) {}
};

/// Throws std::invalid_argument naming the field if a Desired does not fit an n-link chain or
/// holds a non-finite value or a quaternion far from unit.
inline void validate_desired(int n, const Desired& d) {
  using namespace detail;
  for (const auto& [name, v] : {std::pair<const char*, const VectorX*>{"desired.q", &d.q},
                                {"desired.qdot", &d.qdot},
                                {"desired.qddot", &d.qddot}}) {
    if (v->size() != n)
      fail(name, "must have size n = " + std::to_string(n), std::to_string(v->size()));
    require_finite(name, *v);
  }
  require_finite("desired.p0_W", d.p0_W);
  require_finite("desired.Q0", d.Q0);
  if (std::abs(d.Q0.norm() - 1.0) > 1e-6)
    fail("desired.Q0", "must be a unit quaternion [eta, eps]", format_value(d.Q0));
  require_finite("desired.nu0", d.nu0);
  require_finite("desired.nu0_dot", d.nu0_dot);
}

}  // namespace uvms
