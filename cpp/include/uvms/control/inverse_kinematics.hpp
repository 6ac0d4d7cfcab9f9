#pragma once
/// @file
/// Closed-loop inverse kinematics (CLIK) from the end-effector reference to the desired joint
/// (and vehicle) motion of Sec. 3, by inversion of the differential kinematics (7)
/// [Antonelli & Chiaverini 2001d], with damped least squares near singularities:
///  - ArmOnly (the paper's case study): the vehicle holds its pose and only the 6 × n arm
///    Jacobian J_m is inverted;
///  - WholeSystem: the 6 × (6+n) Jacobian J of Eq. (7) is inverted and the vehicle's pose
///    regulation is a secondary task in its null space, so the vehicle may help.
/// Outputs q_d, q̇_d, q̈_d (and the vehicle's desired motion) in real time; O(n), no allocation.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/detail/validate.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Which Jacobian the inverse kinematics inverts.
enum class IkMode { ArmOnly, WholeSystem };

/// Gains of the inverse kinematics.
struct IkConfig {
  IkMode mode = IkMode::ArmOnly;
  double K_p = 20.0;              ///< CLIK position gain [1/s]
  double K_o = 20.0;              ///< CLIK orientation gain [1/s]
  double damping_max = 0.05;      ///< largest DLS damping μ_max [m or rad]
  double sigma_threshold = 0.05;  ///< DLS active when σ_min(J) < this
  double K_vehicle_p = 1.0;       ///< WholeSystem: vehicle position regulation [1/s]
  double K_vehicle_o = 1.0;       ///< WholeSystem: vehicle attitude regulation [1/s]

  void validate() const {
    detail::require_positive("ik.K_p", K_p);
    detail::require_positive("ik.K_o", K_o);
    detail::require_nonnegative("ik.damping_max", damping_max);
    detail::require_nonnegative("ik.sigma_threshold", sigma_threshold);
    detail::require_nonnegative("ik.K_vehicle_p", K_vehicle_p);
    detail::require_nonnegative("ik.K_vehicle_o", K_vehicle_o);
  }
};

/// Closed-loop inverse kinematics with its own integrated desired state.
class InverseKinematics {
 public:
  InverseKinematics(const ChainModel& model, const IkConfig& config)
      : model_(model),
        cfg_(config),
        data_(model_),
        desired_(model_.n_links()),
        out_(model_.n_links()) {
    cfg_.validate();
    const int n = model_.n_links(), nv = model_.nv();
    J_W_ = MatrixX::Zero(6, nv);
    J_pinv_ = MatrixX::Zero(nv, 6);
    N_ = MatrixX::Zero(nv, nv);
    zeta_ = VectorX::Zero(nv);
    zeta_dot_ = VectorX::Zero(nv);
    zeta2_ = VectorX::Zero(nv);
    tmp_n_ = VectorX::Zero(n);
  }

  /// Start from the actual configuration: the desired state is set to it, and the vehicle's
  /// pose to hold is its current pose.
  void reset(const Vector3& p0_W, const Vector4& Q0, const Eigen::Ref<const VectorX>& q) {
    detail::require_finite("p0_W", p0_W);
    detail::require_finite("Q0", Q0);
    if (q.size() != model_.n_links())
      detail::fail("q", "must have size n = " + std::to_string(model_.n_links()),
                   std::to_string(q.size()));
    detail::require_finite("q", q);
    desired_.p0_W = p0_W;
    desired_.Q0 = Q0 / Q0.norm();
    desired_.nu0.setZero();
    desired_.nu0_dot.setZero();
    desired_.q = q;
    desired_.qdot.setZero();
    desired_.qddot.setZero();
    hold_ = Pose{p0_W, desired_.Q0};
  }

  /// End-effector pose of the desired configuration (forward kinematics of q_d).
  [[nodiscard]] Pose end_effector_pose() {
    forward_kinematics(model_, data_, desired_.p0_W, desired_.Q0, desired_.q);
    const Transform& T = data_.T_W[model_.n_links() + 1];
    return Pose{T.r, rotation_to_quat(T.R)};
  }

  /// One CLIK step at the reference r: computes q̇_d, q̈_d (and ν_d,0, ν̇_d,0 in WholeSystem
  /// mode) at the current desired configuration, returns that Desired, then integrates the
  /// desired configuration over dt for the next call. O(n), no allocation.
  const Desired& step(const PoseReference& r, double dt) noexcept {
    const int n = model_.n_links();
    forward_kinematics(model_, data_, desired_.p0_W, desired_.Q0, desired_.q);
    jacobian_world(model_, data_, J_W_);
    const Transform& Te = data_.T_W[n + 1];
    // task error: position and the vector part of Q_d ⊗ Q_e⁻¹ (inertial frame)
    const Vector4 Q_e = rotation_to_quat(Te.R);
    Vector4 Q_err = quat_multiply(r.Q, quat_conjugate(Q_e));
    if (Q_err[0] < 0.0) Q_err = -Q_err;
    error_.head<3>() = r.p - Te.r;
    error_.tail<3>() = Q_err.tail<3>();
    Vector6 v_cmd;
    v_cmd.head<3>() = r.v + cfg_.K_p * error_.head<3>();
    v_cmd.tail<3>() = r.omega + cfg_.K_o * error_.tail<3>();

    if (cfg_.mode == IkMode::ArmOnly) {
      // q̇_d = J_m^# (v_cmd − J_v ν_d,0), vehicle holding its pose (ν_d,0 = 0)
      const Matrix6 JJt = J_W_.rightCols(n) * J_W_.rightCols(n).transpose();
      const Matrix6 A = damped(JJt);
      const Eigen::LLT<Matrix6> llt(A);
      const Vector6 y = llt.solve(v_cmd);
      desired_.qdot.noalias() = J_W_.rightCols(n).transpose() * y;
      desired_.nu0.setZero();
    } else {
      // ζ_d = J^# v_cmd + (I − J^# J) ζ₂, ζ₂ = vehicle pose regulation (secondary task)
      const Matrix6 JJt = J_W_ * J_W_.transpose();
      const Eigen::LLT<Matrix6> llt(damped(JJt));
      J_pinv_.noalias() = J_W_.transpose() * llt.solve(Matrix6::Identity());
      N_.setIdentity();
      N_.noalias() -= J_pinv_ * J_W_;
      zeta2_.setZero();
      const Matrix3 R0 = quat_to_rotation(desired_.Q0);
      zeta2_.head<3>() = cfg_.K_vehicle_p * (R0.transpose() * (hold_.p - desired_.p0_W));
      zeta2_.segment<3>(3) = cfg_.K_vehicle_o * quat_error(desired_.Q0, hold_.Q).tail<3>();
      zeta_.noalias() = J_pinv_ * v_cmd;
      zeta_.noalias() += N_ * zeta2_;
      desired_.nu0 = zeta_.head<6>();
      desired_.qdot = zeta_.tail(n);
    }
    // accelerations: a_cmd − J̇ ζ_d, with J̇ ζ_d the end-effector acceleration at q̈ = 0
    forward_velocity(model_, data_, desired_.nu0, desired_.qdot);
    const Vector6 nu_e = end_effector_twist(model_, data_);
    Vector6 a_bias_W;
    {
      // J̇ ζ: ν̇_i = Uᵀ ν̇_{i-1} + ν_i × z_i q̇_i with ζ̇ = 0 (q̈ = 0 and ν̇₀ = 0: the vehicle's
      // acceleration is part of the solved ζ̇ in WholeSystem mode)
      Vector6 a = Vector6::Zero();
      for (int i = 1; i <= n; ++i) {
        a = transport_twist(data_.X[i], a);
        a += motion_cross(data_.nu[i], desired_.qdot[i - 1] * model_.joint_axis(i));
      }
      a = transport_twist(data_.X[n + 1], a);
      // classical inertial acceleration: p̈ = R (v̇ + ω × v), ω̇ = R ω̇
      a_bias_W.head<3>() = Te.R * (a.head<3>() + nu_e.tail<3>().cross(nu_e.head<3>()));
      a_bias_W.tail<3>() = Te.R * a.tail<3>();
    }
    const Vector3 v_e_W = Te.R * nu_e.head<3>();
    const Vector3 w_e_W = Te.R * nu_e.tail<3>();
    // Q̃ = Q_d ⊗ Q_e⁻¹:  Q̃̇ = ½ {0, ω_d} ⊗ Q̃ − ½ Q̃ ⊗ {0, ω_e}
    Vector4 wd, we;
    wd << 0.0, r.omega;
    we << 0.0, w_e_W;
    const Vector4 Q_err_dot = 0.5 * quat_multiply(wd, Q_err) - 0.5 * quat_multiply(Q_err, we);
    Vector6 a_cmd;
    a_cmd.head<3>() = r.a + cfg_.K_p * (r.v - v_e_W) - a_bias_W.head<3>();
    a_cmd.tail<3>() = r.omega_dot + cfg_.K_o * Q_err_dot.tail<3>() - a_bias_W.tail<3>();
    if (cfg_.mode == IkMode::ArmOnly) {
      const Matrix6 JJt = J_W_.rightCols(n) * J_W_.rightCols(n).transpose();
      const Eigen::LLT<Matrix6> llt(damped(JJt));
      const Vector6 y = llt.solve(a_cmd);
      desired_.qddot.noalias() = J_W_.rightCols(n).transpose() * y;
      desired_.nu0_dot.setZero();
    } else {
      // null-space term's derivative neglected (ζ̇₂ ≈ 0): documented approximation
      zeta_dot_.noalias() = J_pinv_ * a_cmd;
      desired_.nu0_dot = zeta_dot_.head<6>();
      desired_.qddot = zeta_dot_.tail(n);
    }
    out_ = desired_;
    // integrate the desired configuration for the next step (2nd order in dt)
    desired_.q += dt * desired_.qdot + (0.5 * dt * dt) * desired_.qddot;
    if (cfg_.mode == IkMode::WholeSystem) {
      const Matrix3 R0 = quat_to_rotation(desired_.Q0);
      desired_.p0_W += dt * (R0 * desired_.nu0.head<3>());
      desired_.Q0 = quat_multiply(desired_.Q0, quat_exp(dt * desired_.nu0.tail<3>()));
      desired_.Q0 /= desired_.Q0.norm();
    }
    return out_;
  }

  /// The last output.
  [[nodiscard]] const Desired& desired() const noexcept { return out_; }
  /// The IK's task error of the last step: [p_d − p_e; ε of Q_d ⊗ Q_e⁻¹] (inertial).
  [[nodiscard]] const Vector6& task_error() const noexcept { return error_; }
  /// The smallest singular value of the inverted Jacobian at the last step, and the DLS damping.
  [[nodiscard]] double sigma_min() const noexcept { return sigma_min_; }
  [[nodiscard]] double damping() const noexcept { return mu_; }
  [[nodiscard]] const IkConfig& config() const noexcept { return cfg_; }

 private:
  /// J Jᵀ + μ² I with μ² = μ_max² (1 − (σ_min/σ₀)²) when σ_min < σ₀ (damped least squares).
  Matrix6 damped(const Matrix6& JJt) noexcept {
    const Eigen::SelfAdjointEigenSolver<Matrix6> es(JJt, Eigen::EigenvaluesOnly);
    const double lambda_min = std::max(0.0, es.eigenvalues()[0]);
    sigma_min_ = std::sqrt(lambda_min);
    const double s0 = cfg_.sigma_threshold;
    const double ratio = s0 > 0.0 ? sigma_min_ / s0 : 1.0;
    mu_ = ratio < 1.0 ? cfg_.damping_max * std::sqrt(1.0 - ratio * ratio) : 0.0;
    Matrix6 A = JJt;
    A.diagonal().array() += mu_ * mu_ + 1e-12;
    return A;
  }

  ChainModel model_;
  IkConfig cfg_;
  ChainData data_;
  Desired desired_;
  Desired out_;
  Pose hold_;
  MatrixX J_W_, J_pinv_, N_;
  VectorX zeta_, zeta_dot_, zeta2_, tmp_n_;
  Vector6 error_ = Vector6::Zero();
  double sigma_min_ = 0.0;
  double mu_ = 0.0;
};

}  // namespace uvms
