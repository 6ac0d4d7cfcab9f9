#pragma once
/// @file
/// Kinematics of the floating-base chain: the pose of every body frame and of the end effector,
/// the twist recursion (2), and the system Jacobian J of Eq. (7) in body-fixed and inertial form.

#include "uvms/detail/spatial_kernels.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/spatial/transform.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Twist transport matrix Uᵀ of Eq. (2) for the transform X of frame b in frame a: maps a twist
/// of frame a (at o_a) to frame b (at o_b).
[[nodiscard]] inline Matrix6 twist_transport_matrix(const Transform& X) noexcept {
  return wrench_transport(X.R, X.r).transpose();
}

/// Poses of every frame, given sin θ_i and cos θ_i of every joint's DH angle at q
/// (sin_theta[i], cos_theta[i], i = 1..n: ChainModel::joint_sincos, or a caller that keeps them
/// up to date itself): see forward_kinematics. O(n), no allocation.
inline void forward_kinematics(const ChainModel& model, ChainData& data, const Vector3& p0_W,
                               const Vector4& Q0, const Eigen::Ref<const VectorX>& q,
                               const double* sin_theta, const double* cos_theta) noexcept {
  const int n = model.n_links();
  data.T_W[0].R = quat_to_rotation(Q0);
  data.T_W[0].r = p0_W;
  for (int i = 1; i <= n; ++i) {
    model.joint_transform(i, q[i - 1], cos_theta[i], sin_theta[i], data.X[i]);
    detail::compose(data.T_W[i - 1], data.X[i], data.T_W[i]);
  }
  data.X[n + 1] = model.parameters().tool;
  detail::compose(data.T_W[n], data.X[n + 1], data.T_W[n + 1]);
}

/// Poses of every frame: data.X[i] (frame i in i-1, i = 1..n+1) and data.T_W[i] (frame i in the
/// inertial frame, i = 0..n+1; n+1 is the end effector). O(n), no allocation.
///
/// @param Q0  vehicle attitude, unit quaternion [η, ε] (scalar first)
inline void forward_kinematics(const ChainModel& model, ChainData& data, const Vector3& p0_W,
                               const Vector4& Q0, const Eigen::Ref<const VectorX>& q) noexcept {
  model.joint_sincos(q, data);  // all the joints' sin θ_i, cos θ_i at once
  forward_kinematics(model, data, p0_W, Q0, q, data.sin_theta.data(), data.cos_theta.data());
}

/// Body twists ν_i^i, i = 0..n, by the forward recursion (2). Needs forward_kinematics().
/// O(n), no allocation.
inline void forward_velocity(const ChainModel& model, ChainData& data, const Vector6& nu0,
                             const Eigen::Ref<const VectorX>& qdot) noexcept {
  data.nu[0] = nu0;
  for (int i = 1; i <= model.n_links(); ++i) {
    // ν_{i} = U_iᵀ ν_{i-1} + q̇_i z_{i-1}^i   (2)
    detail::propagate_twist(data.X[i], data.nu[i - 1], qdot[i - 1], model.joint_axis(i),
                            data.nu[i]);
  }
}

/// End-effector twist ν_e^e in the end-effector frame, from data.nu (after forward_velocity()).
[[nodiscard]] inline Vector6 end_effector_twist(const ChainModel& model,
                                                const ChainData& data) noexcept {
  return transport_twist(data.X[model.n_links() + 1], data.nu[model.n_links()]);
}

/// System Jacobian J of Eq. (7) in the end-effector frame: ν_e^e = J ζ, ζ = [ν₀; q̇] (6).
/// Writes data.J (6 × (6+n)) and returns it. Needs forward_kinematics(). O(n), no allocation.
inline const MatrixX& jacobian(const ChainModel& model, ChainData& data) noexcept {
  const int n = model.n_links();
  const Transform& T_e = data.T_W[n + 1];
  // vehicle columns: ν_e = U_{0e}ᵀ ν₀
  {
    const Transform X0e = data.T_W[0].inverse() * T_e;
    data.J.leftCols<6>() = twist_transport_matrix(X0e);
  }
  // joint columns: the axis of joint i, seen from the end effector
  for (int i = 1; i <= n; ++i) {
    const Transform Xie = data.T_W[i].inverse() * T_e;
    data.J.col(5 + i) = transport_twist(Xie, model.joint_axis(i));
  }
  return data.J;
}

/// The joint columns 6..5+n of the inertial Jacobian J_W (see jacobian_world), each from the
/// joint's axis in the inertial frame: joint i moves about or along z_{i-1}, the z axis of DH
/// frame i−1, through its origin o_{i-1} (frame "0" is the arm base, the mount), so
///     revolute:   ω_e = z_{i-1},  ṗ_e = z_{i-1} × (p_e − o_{i-1}),
///     prismatic:  ω_e = 0,        ṗ_e = z_{i-1},
/// the columns of Eq. (7) with no rotation product past the arm base. Needs forward_kinematics();
/// writes only those columns of `J_W` (6 × (6+n)). O(n), no allocation.
template <typename Derived>
inline void jacobian_world_joints(const ChainModel& model, const ChainData& data,
                                  const Eigen::MatrixBase<Derived>& J_W_out) noexcept {
  Eigen::MatrixBase<Derived>& J_W = const_cast<Eigen::MatrixBase<Derived>&>(J_W_out);
  const int n = model.n_links();
  const Vector3& p_e = data.T_W[n + 1].r;
  const auto column = [&](int i, const Vector3& z, const Vector3& o) {
    if (model.joint(i).type == JointType::Revolute) {
      J_W.template block<3, 1>(0, 5 + i) = z.cross(p_e - o);
      J_W.template block<3, 1>(3, 5 + i) = z;
    } else {
      J_W.template block<3, 1>(0, 5 + i) = z;
      J_W.template block<3, 1>(3, 5 + i).setZero();
    }
  };
  if (n == 0) return;
  // the arm base (DH frame "0") in the inertial frame: its z axis and origin
  const Transform& T0 = data.T_W[0];
  const Transform& mount = model.parameters().mount;
  column(1, T0.R * mount.R.col(2), T0.r + T0.R * mount.r);
  for (int i = 2; i <= n; ++i) column(i, data.T_W[i - 1].R.col(2), data.T_W[i - 1].r);
}

/// The Jacobian of Eq. (7) in inertial form: [ṗ_e; ω_e] (both in the inertial frame) = J_W ζ,
/// J_W = blockdiag(R_e, R_e) J, computed directly in the inertial frame (no frame inversions):
///     vehicle:  ṗ_e = R₀ v₀ + (R₀ ω₀) × (p_e − p₀),  ω_e = R₀ ω₀
///     joints:   see jacobian_world_joints
/// Needs forward_kinematics(); writes `J_W` (6 × (6+n), any Eigen matrix of that size).
template <typename Derived>
inline void jacobian_world(const ChainModel& model, const ChainData& data,
                           const Eigen::MatrixBase<Derived>& J_W_out) noexcept {
  // Eigen's idiom for writing through a MatrixBase argument (see "Writing Functions Taking Eigen
  // Types as Parameters" in its documentation)
  Eigen::MatrixBase<Derived>& J_W = const_cast<Eigen::MatrixBase<Derived>&>(J_W_out);
  const int n = model.n_links();
  const Vector3& p_e = data.T_W[n + 1].r;
  const Matrix3& R0 = data.T_W[0].R;
  J_W.template block<3, 3>(0, 0) = R0;
  J_W.template block<3, 3>(0, 3).noalias() = -skew(p_e - data.T_W[0].r) * R0;
  J_W.template block<3, 3>(3, 0).setZero();
  J_W.template block<3, 3>(3, 3) = R0;
  jacobian_world_joints(model, data, J_W);
}

}  // namespace uvms
