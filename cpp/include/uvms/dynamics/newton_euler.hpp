#pragma once
/// @file
/// Dynamics of the floating-base chain in water, every body obeying Eq. (3) with its added mass
/// inside its inertia M_i = M_RB,i + M_A,i (never as a force from a differentiated acceleration):
///  - inverse dynamics by the Newton-Euler recursions: twists forward (2), wrenches backward (1),
///    joint torques by projection (5) plus viscous friction;
///  - the joint-space mass matrix by composite inertias (CRBA);
///  - forward dynamics by the articulated-body algorithm (ABA) on the floating base.
/// All are O(n) (the mass matrix O(n²), its size) and allocate nothing [Featherstone2008].

#include "uvms/detail/body_kernels.hpp"
#include "uvms/detail/small_ldlt.hpp"
#include "uvms/detail/spatial_kernels.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/spatial/inertia.hpp"
#include "uvms/spatial/transform.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Per-body bias wrenches data.bias[i] = b_i(ν_i, R_i) of Eq. (3) (BodyModel::bias), and the
/// velocity-product accelerations data.c[i] = ν_i × z_i q̇_i. Needs kinematics and twists.
inline void compute_bias_terms(const ChainModel& model, ChainData& data,
                               const Eigen::Ref<const VectorX>& qdot) noexcept {
  const Vector3& vc = model.environment().current_W;
  for (int i = 0; i < model.n_bodies(); ++i) {
    detail::body_bias(model.body(i), data.nu[i], data.T_W[i].R, vc, data.bias[i]);
    if (i > 0) data.c[i] = detail::motion_cross(data.nu[i], qdot[i - 1] * model.joint_axis(i));
  }
}

/// Kinematics, twists and bias terms for a state: the common first pass of every algorithm.
inline void update_state_terms(const ChainModel& model, ChainData& data, const State& x) noexcept {
  forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
  forward_velocity(model, data, x.nu0, x.qdot);
  compute_bias_terms(model, data, x.qdot);
}

/// Inverse dynamics: the generalized force h = [h₀; τ] of Eq. (8) that produces the
/// accelerations (ν̇₀, q̈) in the state x, with all hydrodynamic terms. Writes
/// data.generalized_force and returns it. O(n), no allocation.
inline const VectorX& inverse_dynamics(const ChainModel& model, ChainData& data, const State& x,
                                       const Vector6& nu0_dot,
                                       const Eigen::Ref<const VectorX>& qddot) noexcept {
  const int n = model.n_links();
  update_state_terms(model, data, x);
  // forward: ν̇_i = U_iᵀ ν̇_{i-1} + c_i + z_i q̈_i (the derivative of Eq. (2))
  data.nu_dot[0] = nu0_dot;
  for (int i = 1; i <= n; ++i) {
    data.nu_dot[i] = detail::transport_twist(data.X[i], data.nu_dot[i - 1]) + data.c[i];
    data.nu_dot[i] += qddot[i - 1] * model.joint_axis(i);
  }
  // backward: the body's own wrench M_i ν̇_i + b_i of Eq. (3), then
  // h_i = (M_i ν̇_i + b_i) + U_{i+1} h_{i+1}   (1);   τ_i = z_{i-1}^iᵀ h_i + f_v q̇_i   (5)
  for (int i = n; i >= 0; --i) {
    data.h[i].noalias() = model.body(i).M * data.nu_dot[i];
    data.h[i] += data.bias[i];
    if (i < n) detail::propagate_wrench(data.h[i], data.X[i + 1], data.h[i + 1], data.h[i]);
    if (i > 0)
      data.generalized_force[5 + i] =
          model.joint_axis(i).dot(data.h[i]) + model.joint(i).friction * x.qdot[i - 1];
  }
  data.generalized_force.head<6>() = data.h[0];
  return data.generalized_force;
}

/// Joint-space mass matrix H(q) of the whole system in ζ coordinates (6), added mass included,
/// by composite inertias. Writes data.H ((6+n)²) and returns it. Uses the joint values of x only.
inline const MatrixX& mass_matrix(const ChainModel& model, ChainData& data,
                                  const State& x) noexcept {
  const int n = model.n_links();
  forward_kinematics(model, data, x.p0_W, x.Q0, x.q);
  for (int i = 0; i <= n; ++i) data.IA[i] = model.body(i).M;
  // composite inertias, tip to base: I^c_{i-1} += U_i I^c_i U_iᵀ
  for (int i = n; i >= 1; --i) add_transported_inertia(data.X[i], data.IA[i], data.IA[i - 1]);
  data.H.topLeftCorner<6, 6>() = data.IA[0];
  for (int i = 1; i <= n; ++i) {
    Vector6 F = data.IA[i] * model.joint_axis(i);
    data.H(5 + i, 5 + i) = model.joint_axis(i).dot(F);
    for (int j = i; j > 1; --j) {
      F = detail::transport_wrench(data.X[j], F);  // now in frame j-1, Eq. (1)
      const double Hij = model.joint_axis(j - 1).dot(F);
      data.H(5 + i, 4 + j) = Hij;
      data.H(4 + j, 5 + i) = Hij;
    }
    F = detail::transport_wrench(data.X[1], F);  // in the vehicle frame
    data.H.block<6, 1>(0, 5 + i) = F;
    data.H.block<1, 6>(5 + i, 0) = F.transpose();
  }
  return data.H;
}

/// Forward dynamics by the articulated-body algorithm on the floating base: the accelerations
/// (ν̇₀, q̈) produced by the vehicle's generalized force h₀ (6, body frame) and the joint torques
/// τ (n) in the state x. Writes data.nu0_dot and data.qddot. O(n), no allocation.
///
/// Featherstone's quantities of joint i, with z = z_{i-1}^i the joint's motion axis (his S_i;
/// his U_i is written I^A z here, as U is the paper's wrench transport):
///     I^A z,   z_IA_z = zᵀ I^A z,   u = τ − f_v q̇ − zᵀ p^A,
///     I^a = I^A − (I^A z)(I^A z)ᵀ / z_IA_z,   p^a = p^A + I^a c + (I^A z) u / z_IA_z,
///     I^A_{i-1} = M_{i-1} + U I^a Uᵀ,   p^A_{i-1} = b_{i-1} + U p^a,
///     q̈ = (u − (I^A z)ᵀ a') / z_IA_z,   ν̇_i = a' + z q̈,   a' = Uᵀ ν̇_{i-1} + c.
inline void forward_dynamics(const ChainModel& model, ChainData& data, const State& x,
                             const Vector6& h0, const Eigen::Ref<const VectorX>& tau) noexcept {
  const int n = model.n_links();
  update_state_terms(model, data, x);
  // backward: articulated inertias and bias wrenches, tip to base (the tip's are its own; in a
  // serial chain body i−1's are its own plus what body i passes on)
  data.IA[n] = model.body(n).M;
  data.pA[n] = data.bias[n];
  for (int i = n; i >= 1; --i) {
    const Vector6& z = model.joint_axis(i);
    Matrix6& Ia = data.IA[i];  // I^A_i, projected to I^a_i in place below
    // I^A z, 1 / zᵀ I^A z and u, with z's x components zero (ChainModel)
    data.IA_z[i].noalias() =
        Ia.col(1) * z[1] + Ia.col(2) * z[2] + Ia.col(4) * z[4] + Ia.col(5) * z[5];
    const Vector6& Iz = data.IA_z[i];
    const Vector6& p = data.pA[i];
    data.inv_z_IA_z[i] = 1.0 / ((z[1] * Iz[1] + z[2] * Iz[2]) + (z[4] * Iz[4] + z[5] * Iz[5]));
    data.u[i] = tau[i - 1] - model.joint(i).friction * x.qdot[i - 1] -
                ((z[1] * p[1] + z[2] * p[2]) + (z[4] * p[4] + z[5] * p[5]));
    // p^a = p^A + I^A c + (I^A z) (u − zᵀ I^A c) / z_IA_z (the same as above: I^a c =
    // I^A c − (I^A z) zᵀ I^A c / z_IA_z)
    Vector6 pa;
    pa.noalias() = Ia * data.c[i];
    const double z_IA_c = (z[1] * pa[1] + z[2] * pa[2]) + (z[4] * pa[4] + z[5] * pa[5]);
    pa += data.pA[i];
    pa += (data.inv_z_IA_z[i] * (data.u[i] - z_IA_c)) * data.IA_z[i];
    // I^a = I^A − (I^A z)(I^A z)ᵀ / z_IA_z: the three blocks transported_inertia_plus reads,
    // the fourth mirrored
    const Vector3 Iz_f = data.inv_z_IA_z[i] * Iz.head<3>();
    const Vector3 Iz_m = data.inv_z_IA_z[i] * Iz.tail<3>();
    Ia.topLeftCorner<3, 3>().noalias() -= Iz_f * Iz.head<3>().transpose();
    Ia.topRightCorner<3, 3>().noalias() -= Iz_f * Iz.tail<3>().transpose();
    Ia.bottomRightCorner<3, 3>().noalias() -= Iz_m * Iz.tail<3>().transpose();
    Ia.bottomLeftCorner<3, 3>() = Ia.topRightCorner<3, 3>().transpose();
    // I^A_{i-1} = M_{i-1} + U I^a Uᵀ,  p^A_{i-1} = b_{i-1} + U p^a   (U as in Eq. (1))
    transported_inertia_plus(data.X[i], Ia, model.body(i - 1).M, data.IA[i - 1]);
    detail::propagate_wrench(data.bias[i - 1], data.X[i], pa, data.pA[i - 1]);
  }
  // base: I^A_0 ν̇₀ = h₀ − p^A_0 (LDLᵀ; NaN if I^A_0 is not positive definite)
  detail::SmallLdlt<6> ldlt;
  ldlt.compute(data.IA[0]);
  data.nu0_dot = ldlt.solve(h0 - data.pA[0]);
  data.nu_dot[0] = data.nu0_dot;
  // forward: a' = U_iᵀ ν̇_{i-1} + c_i,  q̈_i = (u_i − (I^A z)ᵀ a') / z_IA_z,  ν̇_i = a' + z_i q̈_i
  for (int i = 1; i <= n; ++i) {
    double a[6];
    detail::transport_twist_into(data.X[i], data.nu_dot[i - 1].data(), a);
    const double* c = data.c[i].data();
    for (int k = 0; k < 6; ++k) a[k] += c[k];
    const double* Iz = data.IA_z[i].data();
    const double Iz_a =
        (Iz[0] * a[0] + Iz[1] * a[1] + Iz[2] * a[2]) + (Iz[3] * a[3] + Iz[4] * a[4] + Iz[5] * a[5]);
    const double qdd = data.inv_z_IA_z[i] * (data.u[i] - Iz_a);
    data.qddot[i - 1] = qdd;
    const Vector6& z = model.joint_axis(i);
    double* nu_dot = data.nu_dot[i].data();
    for (int k = 0; k < 6; ++k) nu_dot[k] = a[k] + qdd * z[k];
  }
}

/// Total kinetic energy of the system and its added fluid, Σ_i ½ ν_iᵀ M_RB,i ν_i +
/// ½ ν_r,iᵀ M_A,i ν_r,i [J]. Needs kinematics and twists (e.g. after update_state_terms()).
[[nodiscard]] inline double kinetic_energy(const ChainModel& model,
                                           const ChainData& data) noexcept {
  double T = 0.0;
  for (int i = 0; i < model.n_bodies(); ++i)
    T += model.body(i).kinetic_energy(data.nu[i], data.T_W[i].R, model.environment().current_W);
  return T;
}

}  // namespace uvms
