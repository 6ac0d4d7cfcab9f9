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

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "uvms/control/reference.hpp"
#include "uvms/detail/compiler.hpp"
#include "uvms/detail/quaternion_kernels.hpp"
#include "uvms/detail/small_ldlt.hpp"
#include "uvms/detail/validate.hpp"
#include "uvms/detail/whole_system_kernels.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/spatial/skew.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Which Jacobian the inverse kinematics inverts.
enum class IkMode { ArmOnly, WholeSystem };

/// Names of the modes in scenario files.
constexpr std::array<std::pair<const char*, IkMode>, 2> enum_names(Tag<IkMode>) {
  return {{{"arm_only", IkMode::ArmOnly}, {"whole_system", IkMode::WholeSystem}}};
}

/// Gains of the inverse kinematics.
struct IkConfig {
  IkMode mode = IkMode::ArmOnly;
  double K_p = 20.0;              ///< CLIK position gain [1/s]
  double K_o = 20.0;              ///< CLIK orientation gain [1/s]
  double damping_max = 0.05;      ///< largest DLS damping μ_max [m or rad]
  double sigma_threshold = 0.05;  ///< DLS active when σ_min(J) < this
  double K_vehicle_p = 1.0;       ///< WholeSystem: vehicle position regulation [1/s]
  double K_vehicle_o = 1.0;       ///< WholeSystem: vehicle attitude regulation [1/s]
  /// Bounds that keep the outputs finite-sized when the reference leaves the workspace (the DLS
  /// bounds the gain of the inverse, not the command v_d + K e, which grows with an unreachable
  /// error e): the CLIK feedback uses the task error clamped to these norms, and q̇_d, q̈_d are
  /// scaled down uniformly (direction kept) when a component exceeds its limit. +inf = none.
  double max_error_p = 0.1;  ///< [m]
  double max_error_o = 0.2;  ///< on ‖ε‖ of the attitude error
  double qdot_max = 2.0;     ///< largest |q̇_d,i| [rad/s or m/s] (and |ν_d,0| in WholeSystem)
  double qddot_max = 20.0;   ///< largest |q̈_d,i| [rad/s² or m/s²] (and |ν̇_d,0|)
  /// σ_min(J) for the damping: false (default) tracks the smallest singular direction from step
  /// to step by inverse iteration on the factorization the step needs anyway [Maciejewski &
  /// Klein 1988]; true computes it exactly with an eigen-solver (the slow reference path).
  bool exact_sigma_min = false;

  void validate() const {
    detail::require_positive("ik.K_p", K_p);
    detail::require_positive("ik.K_o", K_o);
    detail::require_nonnegative("ik.damping_max", damping_max);
    detail::require_nonnegative("ik.sigma_threshold", sigma_threshold);
    detail::require_nonnegative("ik.K_vehicle_p", K_vehicle_p);
    detail::require_nonnegative("ik.K_vehicle_o", K_vehicle_o);
    for (const auto& [name, v] : {std::pair<const char*, double>{"ik.max_error_p", max_error_p},
                                  {"ik.max_error_o", max_error_o},
                                  {"ik.qdot_max", qdot_max},
                                  {"ik.qddot_max", qddot_max}})
      if (!(v > 0.0)) detail::fail(name, "must be > 0 (inf for no limit)", detail::format_value(v));
  }
};

/// The fields of an IkConfig (see uvms/fields.hpp).
constexpr auto fields(Tag<IkConfig>) {
  using K = IkConfig;
  return std::make_tuple(
      field("mode", &K::mode, "arm_only (the paper) or whole_system"),
      field("K_p", &K::K_p, "[1/s]"), field("K_o", &K::K_o, "[1/s]"),
      field("damping_max", &K::damping_max, "largest DLS damping"),
      field("sigma_threshold", &K::sigma_threshold, "DLS active below this sigma_min"),
      field("K_vehicle_p", &K::K_vehicle_p, "whole_system only [1/s]"),
      field("K_vehicle_o", &K::K_vehicle_o, "whole_system only [1/s]"),
      field("max_error_p", &K::max_error_p, "CLIK feedback error clamp [m]; .inf = none")
          .inf()
          .defaulted(),
      field("max_error_o", &K::max_error_o, "on |eps| of the attitude error; .inf = none")
          .inf()
          .defaulted(),
      field("qdot_max", &K::qdot_max, "largest |qdot_d,i| [rad/s]; .inf = none").inf().defaulted(),
      field("qddot_max", &K::qddot_max, "largest |qddot_d,i| [rad/s^2]; .inf = none")
          .inf()
          .defaulted(),
      field("exact_sigma_min", &K::exact_sigma_min,
            "sigma_min(J) by an eigen-solver every step (the slow reference path)")
          .optional());
}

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
    const int nv = model_.nv();
    J_W_ = Matrix6X::Zero(6, nv);
    r2_undamped_ = undamped_bound(cfg_.sigma_threshold);
    for (int i = 1; i <= model_.n_links(); ++i)
      if (model_.joint(i).type == JointType::Revolute) revolute_.push_back(i);
    sin_theta_.assign(model_.n_bodies(), 0.0);
    cos_theta_.assign(model_.n_bodies(), 1.0);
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
    desired_.q = q;
    out_ = desired_;  // (its rates zero: at rest until the first step)
    hold_ = Pose{p0_W, desired_.Q0};
    trig_age_ = -1;
    have_direction_ = false;
    sigma_pending_ = 0;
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
    const bool whole = cfg_.mode == IkMode::WholeSystem;
    // sin θ_i, cos θ_i of q_d: exact every kTrigResync steps, else those the last step advanced
    // to the integrated q_d (integrate_joints())
    if (UVMS_UNLIKELY(trig_age_ < 0 || trig_age_ >= kTrigResync)) exact_joint_sincos();
    forward_kinematics(model_, data_, desired_.p0_W, desired_.Q0, desired_.q, sin_theta_.data(),
                       cos_theta_.data());
    r_e_ = data_.T_W[n + 1].r - data_.T_W[0].r;
    // ArmOnly reads only the joint columns (the vehicle's stay zero), and so does the
    // WholeSystem's n × n path (J_v in closed form, see factor())
    const bool undamped = whole && undamped_whole_system();
    schur_ = undamped && n <= kMaxSchurJoints;
    if (whole && !schur_)
      jacobian_world(model_, data_, J_W_);
    else
      jacobian_world_joints(model_, data_, J_W_);
    const Transform& Te = data_.T_W[n + 1];
    // task error: position and the vector part of Q_d ⊗ Q_e⁻¹ (inertial frame)
    const Vector4 Q_e = rotation_to_quat(Te.R);
    Vector4 Q_err = quat_multiply(r.Q, quat_conjugate(Q_e));
    if (Q_err[0] < 0.0) Q_err = -Q_err;
    error_.head<3>() = r.p - Te.r;
    error_.tail<3>() = Q_err.tail<3>();
    Vector6 v_cmd;
    v_cmd.head<3>() = r.v + cfg_.K_p * clamp_norm(error_.head<3>(), cfg_.max_error_p);
    v_cmd.tail<3>() = r.omega + cfg_.K_o * clamp_norm(error_.tail<3>(), cfg_.max_error_o);

    // One damped factorization of J Jᵀ + μ² I serves the velocity and the acceleration solves
    // (WholeSystem undamped, n ≤ 6: one of I_n + Mᵀ M, see factor()).
    // ArmOnly inverts J_m (the joint columns); WholeSystem inverts all of J.
    factor(whole ? 0 : 6, undamped);
    if (!whole) {
      // q̇_d = J_m^# (v_cmd − J_v ν_d,0), vehicle holding its pose (ν_d,0 = 0)
      const Vector6 y = solve(v_cmd);
      joint_columns_transpose_times(y, out_.qdot);
      out_.nu0.setZero();
    } else {
      // ζ_d = J^# v_cmd + (I − J^# J) ζ₂ = ζ₂ + J^# (v_cmd − J ζ₂), J^# = Jᵀ (J Jᵀ + μ² I)⁻¹,
      // ζ₂ = the vehicle's pose regulation (secondary task)
      const Matrix3& R0 = data_.T_W[0].R;  // R(Q_d,0), from forward_kinematics
      Vector6 zeta2;                       // (its joint part is zero)
      zeta2.head<3>() = cfg_.K_vehicle_p * (R0.transpose() * (hold_.p - desired_.p0_W));
      zeta2.tail<3>() = cfg_.K_vehicle_o * quat_error(desired_.Q0, hold_.Q).tail<3>();
      // (ζ₂ moves only the vehicle: J ζ₂ = J_v ζ₂,v, the vehicle's columns)
      if (schur_) {
        // undamped: J_v⁻¹ in closed form and the arm's n × n system (factor())
        whole_.solve(v_cmd, zeta2, out_.nu0, out_.qdot.data());
      } else {
        Vector6 v_res = v_cmd;
        v_res.noalias() -= J_W_.leftCols<6>() * zeta2;
        const Vector6 y = solve(v_res);
        out_.nu0 = zeta2;
        out_.nu0.noalias() += J_W_.leftCols<6>().transpose() * y;
        joint_columns_transpose_times(y, out_.qdot);
      }
    }
    limited_ = limit(out_.qdot, out_.nu0, whole, cfg_.qdot_max);
    // accelerations: a_cmd − J̇ ζ_d, with J̇ ζ_d the end-effector acceleration at q̈ = 0
    // (on the undamped whole-system path J J⁺ = I, J_v being invertible, so J ζ_d = v_cmd
    // exactly: the end-effector velocity needs no product with J unless a rate limit scaled ζ_d)
    Vector3 v_e_W, w_e_W, a_lin, a_ang;
    end_effector_rates(schur_ && !limited_ ? &v_cmd : nullptr, v_e_W, w_e_W, a_lin, a_ang);
    Vector6 a_bias_W;
    a_bias_W << a_lin, a_ang;
    // Q̃ = Q_d ⊗ Q_e⁻¹ = {η̃, ε̃}:  Q̃̇ = ½ {0, ω_d} ⊗ Q̃ − ½ Q̃ ⊗ {0, ω_e}, whose vector part
    // is ε̃̇ = ½ (η̃ (ω_d − ω_e) + (ω_d + ω_e) × ε̃)  ({0, a} ⊗ {η, ε} = {−a·ε, η a + a × ε})
    const Vector3 eps_err = Q_err.tail<3>();
    const Vector3 eps_err_dot =
        0.5 * (Q_err[0] * (r.omega - w_e_W) + (r.omega + w_e_W).cross(eps_err));
    Vector6 a_cmd;
    a_cmd.head<3>() = r.a + cfg_.K_p * (r.v - v_e_W) - a_bias_W.head<3>();
    a_cmd.tail<3>() = r.omega_dot + cfg_.K_o * eps_err_dot - a_bias_W.tail<3>();
    if (schur_) {
      // (WholeSystem, undamped) null-space term's derivative neglected, as below
      whole_.solve(a_cmd, out_.nu0_dot, out_.qddot.data());
    } else {
      const Vector6 y = solve(a_cmd);
      joint_columns_transpose_times(y, out_.qddot);
      if (whole) {
        // null-space term's derivative neglected (ζ̇₂ ≈ 0): documented approximation
        out_.nu0_dot.noalias() = J_W_.leftCols<6>().transpose() * y;
      } else {
        out_.nu0_dot.setZero();
      }
    }
    limited_ = limit(out_.qddot, out_.nu0_dot, whole, cfg_.qddot_max) || limited_;
    // the configuration of this output; then integrate it for the next step (2nd order in dt)
    out_.p0_W = desired_.p0_W;
    out_.Q0 = desired_.Q0;
    out_.q = desired_.q;
    integrate_joints(dt);
    if (whole) {
      const Matrix3& R0 = data_.T_W[0].R;  // R(Q_d,0) of this step
      desired_.p0_W += dt * (R0 * out_.nu0.head<3>());
      // Q_d,0 ⊗ quat_exp(dt ω_d,0), its series for the small rotation of one step (equal to
      // rounding, no sin and cos)
      desired_.Q0 =
          quat_multiply(desired_.Q0, detail::quat_exp_small_angle(dt * out_.nu0.tail<3>()));
      // back to unit norm: |Q|² = 1 + δ with δ of the order of the rounding (a product of unit
      // quaternions), so one Newton step for 1/|Q|, (3 − |Q|²)/2, is exact to rounding (its
      // error is O(δ²)) and needs no square root or division
      desired_.Q0 *= 1.5 - 0.5 * desired_.Q0.squaredNorm();
    }
    return out_;
  }

  /// The last output.
  [[nodiscard]] const Desired& desired() const noexcept { return out_; }
  /// The IK's task error of the last step: [p_d − p_e; ε of Q_d ⊗ Q_e⁻¹] (inertial).
  [[nodiscard]] const Vector6& task_error() const noexcept { return error_; }
  /// The smallest singular value of the inverted Jacobian at the last step, and the DLS damping.
  /// (WholeSystem: on a step whose damping the vehicle's columns prove zero, see factor(), the
  /// tracking's inverse iteration runs here, on that step's factors, when asked; asked every
  /// step, it gives what the step would have. Not safe to call from two threads at once.)
  [[nodiscard]] double sigma_min() const noexcept {
    if (sigma_pending_ > 0) update_sigma_min();
    return sigma_min_;
  }
  [[nodiscard]] double damping() const noexcept { return mu_; }
  [[nodiscard]] const IkConfig& config() const noexcept { return cfg_; }
  /// Whether the last step scaled q̇_d or q̈_d down to IkConfig::qdot_max / qddot_max.
  [[nodiscard]] bool rate_limited() const noexcept { return limited_; }

 private:
  /// The end-effector velocity [ṗ_e; ω_e] = J_W ζ_d (Eq. (7), inertial form) and the bias
  /// acceleration J̇_W ζ_d (the classical acceleration at ζ̇_d = 0: q̈ = 0 and ν̇₀ = 0 in the body
  /// frame), all inertial, from the joint columns of J_W (after jacobian_world_joints) with no
  /// second recursion over the twists.
  ///
  /// With Ω_i = R₀ω₀ + Σ_{k≤i} q̇_k w_k the angular velocity of body i, [u_i; w_i] the column of
  /// joint i (jacobian_world_joints: u_i = w_i × (p_e − o_{i-1}) revolute, w_i = 0 prismatic)
  /// and S_{i+1} = Σ_{k>i} q̇_k u_k the end effector's velocity relative to body i: w_i is fixed
  /// in body i, so d/dt w_i = Ω_i × w_i, and d/dt (p_e − o_{i-1}) = Ω_i × (p_e − o_{i-1}) +
  /// S_{i+1} (o_{i-1} is on the axis), hence, by the Jacobi identity,
  ///     d/dt u_i = Ω_i × u_i + w_i × S_{i+1}
  /// (prismatic: u_i = z_{i-1} is fixed in body i−1 and i, d/dt u_i = Ω_i × u_i). The vehicle's
  /// columns add Ω₀ × ṗ_e (their angular part R₀ω₀ is constant), so
  ///     J̇_W ζ = [Ω₀ × ṗ_e + Σ q̇_i (Ω_i × u_i + w_i × S_{i+1});  Σ q̇_i Ω_i × w_i].
  ///
  /// `known`: J_W ζ_d when the caller knows it (nullptr: computed here).
  void end_effector_rates(const Vector6* known, Vector3& v_e, Vector3& w_e, Vector3& a_lin,
                          Vector3& a_ang) noexcept {
    const int n = model_.n_links();
    const auto cross = [](const double* x, const double* y, double* out) {
      out[0] = x[1] * y[2] - x[2] * y[1];
      out[1] = x[2] * y[0] - x[0] * y[2];
      out[2] = x[0] * y[1] - x[1] * y[0];
    };
    // ṗ_e, ω_e = J_W ζ_d: the vehicle's columns [R₀, −[r×] R₀; 0, R₀] (jacobian_world,
    // r = p_e − p₀) give [R₀ v₀ + Ω₀ × r; Ω₀] (ArmOnly: ν_d,0 = 0, they add nothing)
    const Matrix3& R0 = data_.T_W[0].R;
    const double* nu0 = out_.nu0.data();
    double omega0[3] = {0.0, 0.0, 0.0};
    double v[3] = {0.0, 0.0, 0.0}, w[3] = {0.0, 0.0, 0.0};
    if (cfg_.mode == IkMode::WholeSystem)
      for (int k = 0; k < 3; ++k)
        omega0[k] = R0(k, 0) * nu0[3] + R0(k, 1) * nu0[4] + R0(k, 2) * nu0[5];
    if (known) {
      for (int k = 0; k < 3; ++k) {
        v[k] = (*known)[k];
        w[k] = (*known)[3 + k];
      }
    } else {
      if (cfg_.mode == IkMode::WholeSystem) {
        cross(omega0, r_e_.data(), v);
        for (int k = 0; k < 3; ++k) {
          v[k] += R0(k, 0) * nu0[0] + R0(k, 1) * nu0[1] + R0(k, 2) * nu0[2];
          w[k] = omega0[k];
        }
      }
      for (int c = 0; c < n; ++c) {
        const double zc = out_.qdot[c];
        const double* col = J_W_.col(6 + c).data();
        for (int k = 0; k < 3; ++k) {
          v[k] += col[k] * zc;
          w[k] += col[3 + k] * zc;
        }
      }
    }
    // the sums, tip to base (S_{i+1} accumulates on the way, and Ω_i from Ω_n = ω_e down:
    // Ω_{i−1} = Ω_i − q̇_i w_i)
    double lin[3], ang[3] = {0.0, 0.0, 0.0}, S[3] = {0.0, 0.0, 0.0};
    double Om[3] = {w[0], w[1], w[2]};
    cross(omega0, v, lin);
    for (int i = n; i >= 1; --i) {
      const double qd = out_.qdot[i - 1];
      const double* u = J_W_.col(5 + i).data();
      const double* wi = u + 3;
      double Ow[3], Ou[3], wS[3];
      cross(Om, wi, Ow);
      cross(Om, u, Ou);
      cross(wi, S, wS);
      for (int k = 0; k < 3; ++k) {
        lin[k] += qd * (Ou[k] + wS[k]);
        ang[k] += qd * Ow[k];
        S[k] += qd * u[k];
        Om[k] -= qd * wi[k];
      }
    }
    for (int k = 0; k < 3; ++k) {
      v_e[k] = v[k];
      w_e[k] = w[k];
      a_lin[k] = lin[k];
      a_ang[k] = ang[k];
    }
  }

  /// The exact sin θ_i, cos θ_i of q_d (once every kTrigResync steps: out of the step's line).
  UVMS_COLD void exact_joint_sincos() noexcept {
    model_.joint_sincos(desired_.q, data_);
    std::copy(data_.sin_theta.begin(), data_.sin_theta.end(), sin_theta_.begin());
    std::copy(data_.cos_theta.begin(), data_.cos_theta.end(), cos_theta_.begin());
    trig_age_ = 0;
  }

  /// q_d += δ, δ = dt q̇_d + ½ dt² q̈_d, and sin θ_i, cos θ_i of the revolute joints advanced by
  /// δ_i with it, by the angle-addition formulas sin(θ + δ) = sin θ cos δ + cos θ sin δ,
  /// cos(θ + δ) = cos θ cos δ − sin θ sin δ, with sin δ = δ − δ³/3! + δ⁵/5! and cos δ =
  /// 1 − δ²/2! + δ⁴/4! (|δ| ≤ kTrigStepMax = 1/256: the first omitted terms, δ⁷/7! and δ⁶/6!,
  /// below 5e-18). The rotation by (cos δ, sin δ) keeps sin² + cos² = 1 to rounding; each step
  /// adds a rounding error or so, and the exact values every kTrigResync steps keep the
  /// accumulated error within a few hundred ulp at most (measured: below 6e-15 m in the
  /// end-effector position, tests/cpp/test_inverse_kinematics.cpp). A larger or non-finite δ (a
  /// joint faster than 1/256 rad per step, 3.9 rad/s at 1 kHz) takes the exact values on the
  /// next step.
  void integrate_joints(double dt) noexcept {
    const int n = model_.n_links();
    const double h = 0.5 * dt * dt;
    double* q = desired_.q.data();
    const double* qd = out_.qdot.data();
    const double* qdd = out_.qddot.data();
    for (int i = 0; i < n; ++i) q[i] += dt * qd[i] + h * qdd[i];
    if (trig_age_ < 0) return;
    ++trig_age_;
    for (const int i : revolute_) {
      const double d = dt * qd[i - 1] + h * qdd[i - 1];
      if (!(std::abs(d) <= kTrigStepMax)) {
        trig_age_ = -1;
        return;
      }
      const double z = d * d;
      const double sd = d * (1.0 - z * (1.0 / 6.0 - z * (1.0 / 120.0)));
      const double cd = 1.0 - z * (0.5 - z * (1.0 / 24.0));
      const double s0 = sin_theta_[i], c0 = cos_theta_[i];
      sin_theta_[i] = s0 * cd + c0 * sd;
      cos_theta_[i] = c0 * cd - s0 * sd;
    }
  }

  /// Factor A = J_c J_cᵀ + μ² I into ldlt_, L_inv_ and Lt_D_inv_, J_c = the columns of J_W_ from
  /// `first_col` on, with the damping μ² = μ_max² (1 − (σ_min/σ₀)²) when σ_min(J_c) < σ₀ (damped
  /// least squares).
  ///
  /// σ_min comes from the smallest eigenpair of J_c J_cᵀ. By default it is tracked across steps
  /// (J moves little in one control period) by inverse iteration with the factorization itself:
  /// A is first factored with the previous μ, two inverse-iteration steps from the previous
  /// direction (one while the last σ_min was above 3 σ₀, where the damping does not depend on
  /// it) give the Rayleigh quotient λ ≥ λ_min(A), hence σ_min² = λ − μ_prev²; A is re-factored
  /// only when μ changes. The first step after reset() takes the exact eigenpair.
  /// The estimate is an upper bound; it converges fastest where it matters, near a singularity
  /// (ratio (σ₁² + μ²)/(σ₂² + μ²) per iteration). exact_sigma_min = true uses a 6 × 6
  /// eigen-solver every step instead.
  ///
  /// WholeSystem: J Jᵀ = J_v J_vᵀ + J_m J_mᵀ ≥ J_v J_vᵀ, whose smallest singular value is known in
  /// closed form (build_jjt()), so σ_min(J) ≥ σ_v = (√(‖r‖² + 4) − ‖r‖)/2, r = p_e − p₀. When
  /// σ_v ≥ σ₀ the damping is zero whatever σ_min is (the estimate above is an upper bound of
  /// σ_min), and the step needs no inverse iteration: it is deferred to sigma_min() (the same
  /// iteration on the same factors when asked every step; the exact eigenpair when steps were
  /// skipped). Nor does it need J Jᵀ: with μ = 0, J^# = J⁺ = Jᵀ (J Jᵀ)⁻¹ is also
  ///     ζ_m = (I_n + Mᵀ M)⁻¹ Mᵀ x,  ζ_v = x − M ζ_m,  M = J_v⁻¹ J_m,  x = J_v⁻¹ v,
  /// with J_v⁻¹ = [R₀ᵀ, R₀ᵀ [r×]; 0, R₀ᵀ] in closed form (the least-norm ζ among the solutions
  /// ζ_v = J_v⁻¹ (v − J_m ζ_m) of J ζ = v; derivation and kernel in
  /// detail/whole_system_kernels.hpp). For n ≤ 6 that n × n system (eigenvalues ≥ 1: no
  /// pivoting, no damping) replaces the 6 × 6 J Jᵀ, its L D Lᵀ and its inverse factors, and
  /// sigma_min() builds and factors J Jᵀ itself when asked (the same values as when the step
  /// built them).
  void factor(int first_col, bool undamped) noexcept {
    if (undamped) {
      mu_ = 0.0;
      // deferred: one step's iteration from the previous direction; after a step nobody
      // asked about, the direction is stale and sigma_min() takes the exact eigenpair
      sigma_pending_ = sigma_pending_ == 0 ? 1 : 2;
      if (schur_) {
        // J⁺ = Jᵀ (J Jᵀ)⁻¹ through J_v⁻¹ and I_n + Mᵀ M (detail/whole_system_kernels.hpp):
        // fewer pivots than the 6 × 6 J Jᵀ, which sigma_min() builds and factors if asked
        const int n = model_.n_links();
        whole_.compute(data_.T_W[0].R, r_e_, J_W_.col(6).data(), n);
        factors_pending_ = true;
      } else {
        build_jjt(0);
        refactor(JJt_);
      }
      return;
    }
    factor_damped(first_col);
  }

  /// factor() where the damping is not proved zero: J_c J_cᵀ, σ_min and μ (out of line: the
  /// whole-system step near its workspace's centre proves μ = 0 and never comes here).
  UVMS_NOINLINE void factor_damped(int first_col) noexcept {
    const double s0 = cfg_.sigma_threshold;
    build_jjt(first_col);
    const Matrix6& JJt = JJt_;
    if (sigma_pending_ > 0) {
      // the previous step deferred its iteration and nobody asked: the exact eigenpair below
      have_direction_ = false;
      sigma_pending_ = 0;
    }
    if (cfg_.exact_sigma_min) {
      const Eigen::SelfAdjointEigenSolver<Matrix6> es(JJt, Eigen::EigenvaluesOnly);
      sigma_min_ = std::sqrt(std::max(0.0, es.eigenvalues()[0]));
      set_damping(s0);
      refactor(JJt);
      return;
    }
    if (!have_direction_) {
      // cold start (first step after reset): the exact smallest eigenpair, once
      const Eigen::SelfAdjointEigenSolver<Matrix6> es(JJt);
      direction_ = es.eigenvectors().col(0);
      sigma_min_ = std::sqrt(std::max(0.0, es.eigenvalues()[0]));
      have_direction_ = true;
      set_damping(s0);
      refactor(JJt);
      return;
    }
    refactor(JJt);  // with the previous μ
    const double mu2_prev = mu_ * mu_ + kRegularization;
    // two iterations where the damping depends on σ_min (and a margin: σ moves by about
    // ‖q̇‖ dt ‖∂J/∂q‖ ≲ 1e-2 σ₀ per control period), one elsewhere, where it only has to show
    // that σ_min is above σ₀
    iterate(sigma_min_ < kNearFactor * s0 ? kWarmIterations : 1);
    sigma_min_ = std::sqrt(std::max(0.0, lambda_ - mu2_prev));
    const double mu_prev = mu_;
    set_damping(s0);
    if (mu_ != mu_prev) refactor(JJt);
  }

  /// WholeSystem: whether σ_v ≥ σ₀ (with a margin for the rounding of the estimate) proves the
  /// damping zero this step, σ_min's iteration then deferred (see factor()). Needs
  /// this step's r_e_. σ_v = (√(‖r‖² + 4) − ‖r‖)/2 falls as ‖r‖ grows, and σ_v ≥ c > 0 exactly
  /// when ‖r‖ ≤ (1 − c²)/c (square √(‖r‖² + 4) ≥ 2c + ‖r‖), so the test is on ‖r‖² against
  /// that bound squared (undamped_bound(), computed once), with no square root.
  [[nodiscard]] bool undamped_whole_system() const noexcept {
    if (cfg_.exact_sigma_min || !have_direction_) return false;
    return r_e_.squaredNorm() <= r2_undamped_;
  }

  /// The largest ‖r‖² with σ_v ≥ c = (1 + kBoundMargin) σ₀ (see undamped_whole_system()):
  /// ((1 − c²)/c)², +inf for σ₀ = 0 (never damped), −1 for c > 1 (σ_v ≤ 1: never proved).
  [[nodiscard]] static double undamped_bound(double sigma_threshold) noexcept {
    const double c = (1.0 + kBoundMargin) * sigma_threshold;
    if (!(c > 0.0)) return std::numeric_limits<double>::infinity();
    if (c > 1.0) return -1.0;
    const double rho = (1.0 - c * c) / c;
    return rho * rho;
  }

  /// The lower triangle of J_c J_cᵀ into JJt_, J_c = the columns of J_W_ from `first_col` on.
  /// With the vehicle's columns (first_col = 0), J_v = [R₀, −[r×] R₀; 0, R₀] (Eq. (7) in
  /// inertial form, jacobian_world; r = p_e − p₀) gives, as R₀ R₀ᵀ = I,
  ///     J_v J_vᵀ = [I − [r×]², −[r×]; [r×], I],   I − [r×]² = (1 + ‖r‖²) I − r rᵀ,
  /// so only the joint columns are summed.
  void build_jjt(int first_col) const noexcept {
    double acc[21] = {};
    int c0 = first_col;
    if (first_col == 0) {
      const Vector3& r = r_e_;
      Matrix6 JvJvt;
      JvJvt.topLeftCorner<3, 3>() =
          (1.0 + r.squaredNorm()) * Matrix3::Identity() - r * r.transpose();
      JvJvt.topRightCorner<3, 3>() = -skew(r);
      JvJvt.bottomLeftCorner<3, 3>() = skew(r);
      JvJvt.bottomRightCorner<3, 3>().setIdentity();
      for (int a = 0, k = 0; a < 6; ++a)
        for (int b = 0; b <= a; ++b) acc[k++] = JvJvt(a, b);
      c0 = 6;
    }
    for (int c = c0; c < J_W_.cols(); ++c) {
      const double* j = J_W_.col(c).data();
      int k = 0;
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b <= a; ++b) acc[k++] += j[a] * j[b];
    }
    // only the lower triangle: the factorisation and the eigen-solvers read no other
    for (int a = 0, k = 0; a < 6; ++a)
      for (int b = 0; b <= a; ++b, ++k) JJt_(a, b) = acc[k];
    factors_pending_ = false;
  }

  /// The deferred σ_min of the last step (see factor()): its inverse iteration on its factors
  /// (μ = 0), or, when the direction is stale, the exact smallest eigenpair of its J Jᵀ (both
  /// built here first if the step took the n × n path).
  void update_sigma_min() const noexcept {
    if (factors_pending_) {
      build_jjt(0);
      if (sigma_pending_ == 1) refactor(JJt_);
    }
    if (sigma_pending_ == 1) {
      iterate(sigma_min_ < kNearFactor * cfg_.sigma_threshold ? kWarmIterations : 1);
      sigma_min_ = std::sqrt(std::max(0.0, lambda_ - (mu_ * mu_ + kRegularization)));
    } else {
      const Eigen::SelfAdjointEigenSolver<Matrix6> es(JJt_);
      direction_ = es.eigenvectors().col(0);
      sigma_min_ = std::sqrt(std::max(0.0, es.eigenvalues()[0]));
    }
    sigma_pending_ = 0;
  }

  /// `k` steps of inverse iteration on A (solve()) from direction_; lambda_ is the
  /// Rayleigh quotient of the last iterate, an upper bound of λ_min(A).
  void iterate(int k) const noexcept {
    for (int it = 0; it < k; ++it) {
      const Vector6 w = solve(direction_);
      const double ww = w.squaredNorm();
      // Rayleigh quotient of A at w: wᵀ A w / wᵀ w = wᵀ direction_ / wᵀ w (A w = direction_)
      lambda_ = w.dot(direction_) / ww;
      direction_ = w / std::sqrt(ww);
    }
  }

  /// out = J_mᵀ y (J_m = the joint columns of J_W_), one 6-vector dot product per joint.
  void joint_columns_transpose_times(const Vector6& y, VectorX& out) const noexcept {
    const int n = model_.n_links();
    for (int c = 0; c < n; ++c) {
      const double* j = J_W_.col(6 + c).data();
      out[c] =
          (j[0] * y[0] + j[1] * y[1] + j[2] * y[2]) + (j[3] * y[3] + j[4] * y[4] + j[5] * y[5]);
    }
  }

  /// e scaled down to the norm max_norm if longer (the square root only then: off the step's
  /// critical path while the error is within its bound).
  static Vector3 clamp_norm(const Vector3& e, double max_norm) noexcept {
    const double n2 = e.squaredNorm();
    if (!(n2 > max_norm * max_norm)) return e;
    return e * (max_norm / std::sqrt(n2));
  }

  /// Scale joint (and, in WholeSystem, vehicle) rates down uniformly so that no component
  /// exceeds `max_abs`; returns whether it did.
  static bool limit(VectorX& joint, Vector6& vehicle, bool whole, double max_abs) noexcept {
    double m = 0.0;
    const double* jd = joint.data();
    for (Eigen::Index k = 0; k < joint.size(); ++k) m = std::max(m, std::abs(jd[k]));
    if (whole)
      for (int k = 0; k < 6; ++k) m = std::max(m, std::abs(vehicle[k]));
    if (!(m > max_abs)) return false;
    const double k = max_abs / m;
    joint *= k;
    if (whole) vehicle *= k;
    return true;
  }

  void set_damping(double s0) noexcept {
    const double ratio = s0 > 0.0 ? sigma_min_ / s0 : 1.0;
    mu_ = ratio < 1.0 ? cfg_.damping_max * std::sqrt(1.0 - ratio * ratio) : 0.0;
  }

  void refactor(const Matrix6& JJt) const noexcept {
    ldlt_.compute(JJt, mu_ * mu_ + kRegularization);
    ldlt_.inverse_factors(L_inv_, Lt_D_inv_);
  }

  /// A⁻¹ b = (L⁻ᵀ D⁻¹) (L⁻¹ b) with the factors of the last refactor() (two products with no
  /// serial chain: the solves are on the step's critical path).
  [[nodiscard]] Vector6 solve(const Vector6& b) const noexcept {
    Vector6 z, y;
    z.noalias() = L_inv_ * b;
    y.noalias() = Lt_D_inv_ * z;
    return y;
  }

  static constexpr double kRegularization = 1e-12;  // keeps A > 0 at an exact singularity
  static constexpr int kWarmIterations = 2;         // inverse iterations per step near σ₀ ...
  static constexpr double kNearFactor = 3.0;        // ... i.e. while σ_min < kNearFactor σ₀
  static constexpr double kBoundMargin = 1e-6;      // σ_v ≥ (1 + this) σ₀: no damping, surely
  static constexpr int kMaxSchurJoints = 6;         // the n × n path up to this n (6 × 6 above)
  static constexpr int kTrigResync = 256;           // steps between exact sin θ_i, cos θ_i of q_d
  static constexpr double kTrigStepMax = 1.0 / 256.0;  // largest |δ| advanced (rad)

  ChainModel model_;
  IkConfig cfg_;
  ChainData data_;
  // the integrated desired configuration p_d,0, Q_d,0, q_d (its rates stay zero: each step
  // writes them into out_, the output, with the configuration they belong to)
  Desired desired_;
  Desired out_;
  // sin θ_i, cos θ_i of q_d (i = 1..n, as ChainData's) and their age in steps since the exact
  // values (−1: to be computed; integrate_joints())
  std::vector<double> sin_theta_, cos_theta_;
  int trig_age_ = -1;
  std::vector<int> revolute_;  // the revolute joints i (1..n), whose θ_i moves with q_i
  Pose hold_;
  Matrix6X J_W_;
  // r = p_e − p₀ of the last step's desired configuration (inertial; sigma_min() reads it after
  // end_effector_pose() may have moved data_ on)
  Vector3 r_e_ = Vector3::Zero();
  double r2_undamped_ = 0.0;  // ‖r‖² up to which the vehicle's columns prove μ = 0 (WholeSystem)
  // WholeSystem, undamped: I_n + Mᵀ M of the last step, if schur_
  detail::WholeSystemMinNorm<kMaxSchurJoints> whole_;
  bool schur_ = false;
  // (mutable: sigma_min() builds and factors J Jᵀ of a step that took the n × n path)
  mutable detail::SmallLdlt<6> ldlt_;  // J Jᵀ + μ² I = L D Lᵀ of the last refactor()
  mutable Matrix6 L_inv_ = Matrix6::Identity();     // L⁻¹ of the last refactor()
  mutable Matrix6 Lt_D_inv_ = Matrix6::Identity();  // L⁻ᵀ D⁻¹
  mutable Matrix6 JJt_ = Matrix6::Identity();       // J Jᵀ of the last step (lower triangle)
  mutable bool factors_pending_ = false;  // JJt_ and its factors not built for the last step
  // σ_min's tracking (mutable: a deferred iteration runs in sigma_min())
  mutable Vector6 direction_ = Vector6::Zero();  // smallest singular direction (left) of J
  mutable double lambda_ = 0.0;
  mutable double sigma_min_ = 0.0;
  mutable int sigma_pending_ = 0;  // 0: current; 1: the last step's iteration deferred; 2: stale
  bool have_direction_ = false;
  bool limited_ = false;
  Vector6 error_ = Vector6::Zero();
  double mu_ = 0.0;
};

}  // namespace uvms
