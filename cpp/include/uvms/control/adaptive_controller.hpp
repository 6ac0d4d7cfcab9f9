#pragma once
/// @file
/// The paper's modular adaptive control law, Eqs. (10)-(18), on the Virtual Decomposition of the
/// UVMS: every body (vehicle and links) has its own BodyController (the same code, its own
/// gains and its own 9 parameters of Eq. (14)); kinematic errors travel forward along the chain
/// (Eqs. (10)-(12)) and control wrenches travel backward (Eqs. (13), (15), (17), (18)).
///
/// Names: the paper writes ν_r both for the reference velocity of Eq. (10) and for the velocity
/// relative to the current (Sec. 2). Here the first is `nu_ref`, the second `nu_rel`.

#include <Eigen/LU>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "uvms/control/reference.hpp"
#include "uvms/control/regressor.hpp"
#include "uvms/detail/compiler.hpp"
#include "uvms/detail/regressor_kernels.hpp"
#include "uvms/detail/spatial_kernels.hpp"
#include "uvms/detail/validate.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/spatial/cross.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/spatial/transform.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Gains and options of one body's controller (Eqs. (13), (16)).
struct BodyGains {
  Matrix6 K_v = Matrix6::Identity();      ///< K_v,i > 0 of Eq. (13)
  Matrix9 K_theta = Matrix9::Identity();  ///< K_θ,i > 0 of Eq. (16) (the law uses K_θ⁻¹)
  bool adapt = true;                      ///< integrate Eq. (16) for this body
  Vector9 theta_min = Vector9::Constant(-std::numeric_limits<double>::infinity());  ///< projection
  Vector9 theta_max = Vector9::Constant(std::numeric_limits<double>::infinity());   ///< bounds
};

/// The fields of a BodyGains (see uvms/fields.hpp).
constexpr auto fields(Tag<BodyGains>) {
  using G = BodyGains;
  return std::make_tuple(
      field("K_v", &G::K_v, "Eq. (13), SPD"),
      field("K_theta", &G::K_theta, "Eq. (16) (the law uses its inverse), SPD"),
      field("adapt", &G::adapt, "integrate Eq. (16)"),
      field("theta_min", &G::theta_min, "projection bounds (default -.inf)").inf().optional(),
      field("theta_max", &G::theta_max, "projection bounds (default .inf)").inf().optional());
}

/// Configuration of the whole controller.
struct ControllerConfig {
  double lambda_p0 = 1.0;           ///< λ_p,0 of Eq. (10) [1/s]
  double lambda_o0 = 1.0;           ///< λ_o,0 of Eq. (10) [1/s]
  VectorX lambda;                   ///< λ_i, i = 1..n, of Eq. (10) [1/s]
  std::vector<BodyGains> bodies;    ///< n + 1 entries, body 0 = vehicle
  std::vector<Vector9> theta_hat0;  ///< initial estimates θ̂_i(0), n + 1 entries
  bool feedforward = false;         ///< add the nominal model's M ν̇_ref + C ν_ref + D terms
  Vector6 h0_max = Vector6::Constant(std::numeric_limits<double>::infinity());  ///< |h₀| limits
  VectorX tau_max;                                ///< |τ_i| limits (n); +inf = none
  bool freeze_adaptation_when_saturated = false;  ///< hold θ̂ while an output is saturated
  /// Slow adaptation: while an output is saturated, Eq. (16) is integrated over this fraction
  /// of dt, in [0, 1] (1 = unchanged, 0 = freeze; freeze_adaptation_when_saturated wins).
  double adaptation_scale_when_saturated = 1.0;

  /// Throws std::invalid_argument naming the field for a configuration that does not fit an
  /// n-link chain or holds a bad gain.
  void validate(int n) const {
    using namespace detail;
    require_positive("lambda_p0", lambda_p0);
    require_positive("lambda_o0", lambda_o0);
    if (lambda.size() != n)
      fail("lambda", "must have size n = " + std::to_string(n), std::to_string(lambda.size()));
    for (int i = 0; i < n; ++i) require_positive("lambda[" + std::to_string(i) + "]", lambda[i]);
    if (static_cast<int>(bodies.size()) != n + 1)
      fail("bodies", "must have n + 1 = " + std::to_string(n + 1) + " entries",
           std::to_string(bodies.size()));
    if (static_cast<int>(theta_hat0.size()) != n + 1)
      fail("theta_hat0", "must have n + 1 = " + std::to_string(n + 1) + " entries",
           std::to_string(theta_hat0.size()));
    for (int i = 0; i <= n; ++i) {
      const std::string b = "bodies[" + std::to_string(i) + "]";
      require_symmetric_psd(b + ".K_v", bodies[i].K_v, true);
      require_symmetric_psd(b + ".K_theta", bodies[i].K_theta, true);
      const Vector9& lo = bodies[i].theta_min;
      const Vector9& hi = bodies[i].theta_max;
      if (lo.array().isNaN().any()) fail(b + ".theta_min", "must not be NaN", format_value(lo));
      if (hi.array().isNaN().any()) fail(b + ".theta_max", "must not be NaN", format_value(hi));
      if ((lo.array() > hi.array()).any())
        fail(b + ".theta_min", "must be <= theta_max", format_value(lo));
      require_finite("theta_hat0[" + std::to_string(i) + "]", theta_hat0[i]);
    }
    if ((h0_max.array().isNaN()).any() || (h0_max.array() <= 0.0).any())
      fail("h0_max", "entries must be > 0 (inf for no limit)", format_value(h0_max));
    if (tau_max.size() != n)
      fail("tau_max", "must have size n = " + std::to_string(n), std::to_string(tau_max.size()));
    if ((tau_max.array().isNaN()).any() || (tau_max.array() <= 0.0).any())
      fail("tau_max", "entries must be > 0 (inf for no limit)", format_value(tau_max));
    if (!(adaptation_scale_when_saturated >= 0.0 && adaptation_scale_when_saturated <= 1.0))
      fail("adaptation_scale_when_saturated", "must be in [0, 1]",
           format_value(adaptation_scale_when_saturated));
  }
};

/// The fields of a ControllerConfig (see uvms/fields.hpp). In a scenario file theta_hat0[i]
/// sits in bodies[i], beside that body's gains.
constexpr auto fields(Tag<ControllerConfig>) {
  using C = ControllerConfig;
  return std::make_tuple(
      field("lambda_p0", &C::lambda_p0, "Eq. (10) [1/s]"),
      field("lambda_o0", &C::lambda_o0, "Eq. (10) [1/s]"),
      field("lambda", &C::lambda, "lambda_i, i = 1..n, Eq. (10) [1/s]").per_joint(),
      field("feedforward", &C::feedforward,
            "add the nominal model's M nu_ref_dot + C nu_ref + D terms"),
      field("freeze_adaptation_when_saturated", &C::freeze_adaptation_when_saturated,
            "hold theta_hat while an output is saturated"),
      field("adaptation_scale_when_saturated", &C::adaptation_scale_when_saturated,
            "Eq. (16) over this fraction of dt while saturated, in [0, 1]")
          .optional(),
      field("h0_max", &C::h0_max, "|h0| limits [N, N m]; commands are saturated to them").inf(),
      field("tau_max", &C::tau_max, "|tau| limits [N m]").inf().per_joint(),
      field("bodies", &C::bodies, "n + 1 entries: the vehicle, then the links").per_body(),
      field("theta_hat0", &C::theta_hat0, "initial estimates, Eq. (14)")
          .per_body()
          .in_list("bodies"));
}

/// One body's controller: the required wrench of Eq. (13) and the update law of Eq. (16).
/// Identical code for the vehicle and every link: the modularity of the paper.
class BodyController {
 public:
  BodyController() = default;
  BodyController(const BodyGains& gains, const Vector9& theta_hat0)
      : gains_(gains),
        K_theta_inv_(gains.K_theta.inverse()),
        K_v_diag_(gains.K_v.diagonal()),
        K_theta_inv_diag_(K_theta_inv_.diagonal()),
        K_v_is_diagonal_(gains.K_v.isDiagonal(0.0)),
        K_theta_is_diagonal_(gains.K_theta.isDiagonal(0.0)),
        bounded_(gains.theta_min.array().isFinite().any() ||
                 gains.theta_max.array().isFinite().any()),
        theta_hat_(theta_hat0) {
    // a diagonal K_θ has the exactly diagonal inverse 1/k_jj (not the LU result's rounding)
    if (K_theta_is_diagonal_) {
      K_theta_inv_diag_ = gains.K_theta.diagonal().cwiseInverse();
      K_theta_inv_ = K_theta_inv_diag_.asDiagonal();
    }
  }

  /// Required wrench, Eq. (13) with the minimum regressor (14): h_r = Y(R) θ̂ + K_v s.
  /// A diagonal K_v (the paper's, Eq. (20)) takes 6 products instead of 36.
  [[nodiscard]] Vector6 required_wrench(const Matrix3& R_W, const Vector6& s) const noexcept {
    Vector6 h;
    required_wrench(R_W, s, h);
    return h;
  }
  /// The same, written into h; h must not alias s.
  void required_wrench(const Matrix3& R_W, const Vector6& s, Vector6& h) const noexcept {
    detail::regressor_times(R_W, theta_hat_, h);
    if (UVMS_LIKELY(K_v_is_diagonal_)) {
      for (int k = 0; k < 6; ++k) h[k] += K_v_diag_[k] * s[k];
    } else {
      add_full_K_v(s, h);
    }
  }

  /// Update law, Eq. (16): θ̂̇ = K_θ⁻¹ Yᵀ s, integrated over dt (explicit Euler at the control
  /// rate), then projected onto [theta_min, theta_max]. No-op when adaptation is off. A diagonal
  /// K_θ (Eq. (20)) takes 9 products instead of 81.
  void update(const Matrix3& R_W, const Vector6& s, double dt) noexcept {
    if (!gains_.adapt) return;
    const Vector9 g = detail::regressor_transpose_times(R_W, s);
    if (UVMS_LIKELY(K_theta_is_diagonal_)) {
      for (int k = 0; k < 9; ++k) theta_dot_[k] = K_theta_inv_diag_[k] * g[k];  // by coefficients
    } else {
      full_K_theta_inv_times(g);
    }
    if (bounded_) {
      for (int k = 0; k < 9; ++k)
        theta_hat_[k] = std::min(std::max(theta_hat_[k] + dt * theta_dot_[k], gains_.theta_min[k]),
                                 gains_.theta_max[k]);
    } else {  // the projection onto (−∞, ∞) is the identity (for NaN too)
      for (int k = 0; k < 9; ++k) theta_hat_[k] += dt * theta_dot_[k];
    }
  }

  [[nodiscard]] const Vector9& theta_hat() const noexcept { return theta_hat_; }
  [[nodiscard]] const Vector9& theta_dot() const noexcept { return theta_dot_; }
  void set_theta_hat(const Vector9& th) noexcept { theta_hat_ = th; }
  [[nodiscard]] const BodyGains& gains() const noexcept { return gains_; }

 private:
  // the full-matrix gains, out of the step's line (the paper's gains, Eq. (20), are diagonal)
  UVMS_NOINLINE void add_full_K_v(const Vector6& s, Vector6& h) const noexcept {
    h.noalias() += gains_.K_v * s;
  }
  UVMS_NOINLINE void full_K_theta_inv_times(const Vector9& g) noexcept {
    theta_dot_.noalias() = K_theta_inv_ * g;
  }

  BodyGains gains_;
  Matrix9 K_theta_inv_ = Matrix9::Identity();
  Vector6 K_v_diag_ = Vector6::Ones();
  Vector9 K_theta_inv_diag_ = Vector9::Ones();
  bool K_v_is_diagonal_ = true;
  bool K_theta_is_diagonal_ = true;
  bool bounded_ = false;  // a finite theta_min or theta_max: the projection of Eq. (16) acts
  Vector9 theta_hat_ = Vector9::Zero();
  Vector9 theta_dot_ = Vector9::Zero();
};

/// The modular adaptive controller of Sec. 3 for a vehicle with an n-link arm.
///
/// step() follows the paper's summary: (2) from i = 0..n the errors s_i by Eqs. (10)-(12)
/// (forward_errors); (3) from i = n..0 the control wrenches by Eq. (15) (backward_wrenches) and
/// the updates by Eq. (16) (adapt); (4) the projections (17) and (18) (backward_wrenches).
/// O(n), no allocation, no exceptions.
class AdaptiveController {
 public:
  /// @param model   kinematics of the chain (DH, mount), and the nominal dynamic model used by
  ///                the optional feed-forward.
  AdaptiveController(const ChainModel& model, const ControllerConfig& config)
      : model_(model), cfg_(config), data_(model_) {
    const int n = model_.n_links();
    if (cfg_.tau_max.size() == 0)
      cfg_.tau_max = VectorX::Constant(n, std::numeric_limits<double>::infinity());
    cfg_.validate(n);
    for (int i = 0; i <= n; ++i) bodies_.emplace_back(cfg_.bodies[i], cfg_.theta_hat0[i]);
    nu_ref_.assign(n + 1, Vector6::Zero());
    nu_ref_dot_.assign(n + 1, Vector6::Zero());
    s_.assign(n + 1, Vector6::Zero());
    h_r_.assign(n + 1, Vector6::Zero());
    h_c_.assign(n + 1, Vector6::Zero());
    h_ff_.assign(n + 1, Vector6::Zero());
    qdot_ref_ = VectorX::Zero(n);
    qddot_ref_ = VectorX::Zero(n);
    s_q_ = VectorX::Zero(n);
    tau_ = VectorX::Zero(n);
    tau_unsat_ = VectorX::Zero(n);
    qdot_meas_ = VectorX::Zero(n);
  }

  [[nodiscard]] const ChainModel& model() const noexcept { return model_; }
  [[nodiscard]] const ControllerConfig& config() const noexcept { return cfg_; }

  /// The control law of Eqs. (10)-(18) for the measured state x and the desired motion d; then,
  /// if dt > 0, the update law (16) over dt. Returns nothing: read h0() and tau().
  void step(const State& x, const Desired& d, double dt) noexcept {
    compute(x, d);
    if (dt > 0.0) adapt(dt);
  }

  /// Eqs. (10)-(15), (17), (18) without touching θ̂, in the order of the paper's summary
  /// (Sec. 3): the errors forward from the vehicle to the tip, the optional feed-forward, the
  /// wrenches backward from the tip to the vehicle.
  void compute(const State& x, const Desired& d) noexcept {
    nu0_meas_ = x.nu0;
    qdot_meas_ = x.qdot;
    nu_ref_current_ = cfg_.feedforward;
    forward_errors(x, d);
    if (UVMS_UNLIKELY(cfg_.feedforward)) feedforward(x, d);
    backward_wrenches();
  }

  /// Eq. (16) for every body over dt, with the s and R of the last compute(); while saturated,
  /// frozen or over adaptation_scale_when_saturated · dt, as configured. While only some of
  /// the vehicle's degrees of freedom are limited (mark_vehicle_dofs_limited), the same options
  /// act on those degrees of freedom only: the vehicle's law becomes
  ///     θ̂̇₀ = K_θ,0⁻¹ Σ_k w_k Y₀,kᵀ s₀,k,   w_k = 1 (k free), 0 (k limited, frozen) or the scale,
  /// Y₀,k the row k of the vehicle's regressor (14); the links' laws are unchanged.
  void adapt(double dt) noexcept {
    if (saturated_) {
      if (cfg_.freeze_adaptation_when_saturated || cfg_.adaptation_scale_when_saturated == 0.0)
        return;
      dt *= cfg_.adaptation_scale_when_saturated;
    }
    int first = 0;
    if (limited_dofs_ != 0 && !saturated_) {
      const double w =
          cfg_.freeze_adaptation_when_saturated ? 0.0 : cfg_.adaptation_scale_when_saturated;
      Vector6 s0 = s_[0];
      for (int k = 0; k < 6; ++k)
        if ((limited_dofs_ >> k) & 1u) s0[k] = w == 0.0 ? 0.0 : w * s0[k];
      bodies_[0].update(data_.T_W[0].R, s0, dt);
      first = 1;
    }
    for (int i = first; i < model_.n_bodies(); ++i) bodies_[i].update(data_.T_W[i].R, s_[i], dt);
  }

  /// Count the vehicle's degrees of freedom in `dofs` (bit k = component k of h₀, [force;
  /// moment]) as limited for the next adapt(): an actuator downstream, e.g. the thruster
  /// allocation, could not produce them. Cleared by compute().
  void mark_vehicle_dofs_limited(std::uint8_t dofs) noexcept {
    limited_dofs_ = static_cast<std::uint8_t>(limited_dofs_ | (dofs & 0x3fu));
  }
  /// The vehicle's degrees of freedom marked limited since the last compute() (bit k = DOF k).
  [[nodiscard]] std::uint8_t vehicle_dofs_limited() const noexcept { return limited_dofs_; }

  /// Replace the output limits |h₀| ≤ h0_max and |τ| ≤ tau_max (validated as in
  /// ControllerConfig::validate; outside the control step: allocates).
  void set_output_limits(const Vector6& h0_max, const VectorX& tau_max) {
    ControllerConfig c = cfg_;
    c.h0_max = h0_max;
    c.tau_max = tau_max;
    c.validate(model_.n_links());
    cfg_ = std::move(c);
  }

  /// Vehicle generalized force h_c,0 of Eq. (18), saturated (body frame) [N, N m].
  [[nodiscard]] const Vector6& h0() const noexcept { return h0_; }
  /// Joint torques of Eq. (17), saturated [N m].
  [[nodiscard]] const VectorX& tau() const noexcept { return tau_; }
  /// The outputs before saturation.
  [[nodiscard]] const Vector6& h0_unsaturated() const noexcept { return h0_unsat_; }
  [[nodiscard]] const VectorX& tau_unsaturated() const noexcept { return tau_unsat_; }
  /// True if the last compute() clipped an output.
  [[nodiscard]] bool saturated() const noexcept { return saturated_; }
  /// Vehicle error e₀ of Eq. (11).
  [[nodiscard]] const Vector6& e0() const noexcept { return e0_; }
  /// Reference twists ν_ref,i of Eq. (10) at the last compute(). Without the feed-forward,
  /// computed here on first call after compute(), as s_i + ν_i (ν_i by Eq. (2)).
  [[nodiscard]] const std::vector<Vector6>& nu_ref() const noexcept {
    if (!nu_ref_current_) {
      Vector6 nu = nu0_meas_;
      for (int i = 1; i <= model_.n_links(); ++i) {
        nu = transport_twist(data_.X[i], nu);
        nu += qdot_meas_[i - 1] * model_.joint_axis(i);
        nu_ref_[i] = s_[i] + nu;
      }
      nu_ref_current_ = true;
    }
    return nu_ref_;
  }
  /// Their derivatives ν̇_ref,i (computed with the feed-forward only).
  [[nodiscard]] const std::vector<Vector6>& nu_ref_dot() const noexcept { return nu_ref_dot_; }
  /// s_i of Eq. (12), h_r,i of Eq. (13), h_c,i of Eq. (15).
  [[nodiscard]] const std::vector<Vector6>& s() const noexcept { return s_; }
  [[nodiscard]] const VectorX& s_q() const noexcept { return s_q_; }
  [[nodiscard]] const std::vector<Vector6>& h_r() const noexcept { return h_r_; }
  [[nodiscard]] const std::vector<Vector6>& h_c() const noexcept { return h_c_; }
  /// Orientation R_i of each body at the last compute() (for the regressor of Eq. (14)).
  [[nodiscard]] const Matrix3& body_rotation(int i) const noexcept { return data_.T_W[i].R; }
  /// The joint transform X^{i−1}_i(q_i) of the state of the last compute() (i = 1..n; i = 1
  /// includes the mount), as ChainModel::joint_transform gives it.
  [[nodiscard]] const Transform& joint_transform(int i) const noexcept { return data_.X[i]; }
  /// The body controllers (θ̂_i, gains).
  [[nodiscard]] const BodyController& body(int i) const noexcept { return bodies_[i]; }
  [[nodiscard]] BodyController& body(int i) noexcept { return bodies_[i]; }
  /// θ̂ of every body as rows of an (n+1) × 9 matrix (a copy; allocates).
  [[nodiscard]] MatrixX theta_hat() const {
    MatrixX th(model_.n_bodies(), kParamsPerBody);
    for (int i = 0; i < model_.n_bodies(); ++i) th.row(i) = bodies_[i].theta_hat().transpose();
    return th;
  }
  /// Write θ̂ of every body into `out` ((n+1)·9, body-major); no allocation.
  void theta_hat_into(Eigen::Ref<VectorX> out) const noexcept {
    for (int i = 0; i < model_.n_bodies(); ++i)
      out.segment<kParamsPerBody>(kParamsPerBody * i) = bodies_[i].theta_hat();
  }

 private:
  /// The forward pass, i = 0..n: e₀ (11), ν_ref,0 (10) and s₀ (12) of the vehicle, then for each
  /// joint q̇_ref,i (10), s_q,i (12) and s_i.
  ///
  /// One recursion carries s_i = ν_ref,i − ν_i itself: Eqs. (2) and (10) are linear in the twist,
  /// so their difference obeys the same recursion, s_i = U_iᵀ s_{i−1} + s_q,i z_{i−1}^i, from s₀.
  /// Neither ν_i nor ν_ref,i is needed for Eqs. (12)-(18), and of the kinematics only the body
  /// rotations R_i are (for the regressor (14)); with the feed-forward, which needs ν_i, the full
  /// kinematics are computed first.
  [[gnu::always_inline]] void forward_errors(const State& x, const Desired& d) noexcept {
    const int n = model_.n_links();
    const bool ff = cfg_.feedforward;
    if (UVMS_UNLIKELY(ff)) {
      full_kinematics(x);
    } else {
      data_.T_W[0].R = quat_to_rotation(x.Q0);  // the links' R_i in the loop below
    }
    const Matrix3& R0 = data_.T_W[0].R;

    // e₀ = [R₀ᵀ p̃₀; ε̃₀], ε̃₀ the vector part of Q̃₀ = Q₀⁻¹ ⊗ Q_d,0   (11)
    Q_err_ = quat_error(x.Q0, d.Q0);
    R_err_ = quat_to_rotation(Q_err_);  // R₀ᵀ R_d,0
    e0_.head<3>() = R0.transpose() * (d.p0_W - x.p0_W);
    e0_.tail<3>() = Q_err_.tail<3>();
    // ν_d,0 from the desired vehicle frame to the actual one
    nu_d0_.head<3>() = R_err_ * d.nu0.head<3>();
    nu_d0_.tail<3>() = R_err_ * d.nu0.tail<3>();
    // ν_ref,0 = ν_d,0 + blockdiag(λ_p,0 I, λ_o,0 I) e₀   (10);   s₀ = ν_ref,0 − ν₀   (12)
    nu_ref_[0].head<3>() = nu_d0_.head<3>() + cfg_.lambda_p0 * e0_.head<3>();
    nu_ref_[0].tail<3>() = nu_d0_.tail<3>() + cfg_.lambda_o0 * e0_.tail<3>();
    s_[0] = nu_ref_[0] - x.nu0;

    if (!ff) model_.joint_sincos(x.q, data_);  // all the joints' sin θ_i, cos θ_i at once
    for (int i = 1; i <= n; ++i) {
      if (!ff) {  // R_i = R_{i−1} R^{i−1}_i
        model_.joint_transform(i, x.q[i - 1], data_.cos_theta[i], data_.sin_theta[i], data_.X[i]);
        detail::multiply3(data_.T_W[i - 1].R, data_.X[i].R, data_.T_W[i].R);
      }
      // q̇_ref,i = q̇_d,i + λ_i q̃_i   (10);   s_q,i = q̇_ref,i − q̇_i   (12)
      qdot_ref_[i - 1] = d.qdot[i - 1] + cfg_.lambda[i - 1] * (d.q[i - 1] - x.q[i - 1]);
      s_q_[i - 1] = qdot_ref_[i - 1] - x.qdot[i - 1];
      // s_i = U_iᵀ s_{i−1} + s_q,i z_{i−1}^i   ((10) minus (2))
      detail::propagate_twist(data_.X[i], s_[i - 1], s_q_[i - 1], model_.joint_axis(i), s_[i]);
    }
  }

  /// The poses and twists of every body (the feed-forward needs them), out of the step's line.
  UVMS_NOINLINE void full_kinematics(const State& x) noexcept {
    forward_kinematics(model_, data_, x.p0_W, x.Q0, x.q);
    forward_velocity(model_, data_, x.nu0, x.qdot);
  }

  /// The optional feed-forward: the nominal model's part of Y' in Eq. (13) for every body
  /// (feedforward_wrench), from ν_ref,i by Eq. (10) and ν̇_ref,i by its derivative. Needs the
  /// kinematics, twists, Q̃₀, R₀ᵀ R_d,0 and ν_d,0 of forward_errors.
  void feedforward(const State& x, const Desired& d) noexcept {
    const int n = model_.n_links();
    // ν̇_ref,0 = ν̇_d,0 + Λ₀ ė₀   (the derivative of Eq. (10))
    const Vector3 w0 = x.nu0.tail<3>();
    const Vector3 wd = d.nu0.tail<3>();  // desired frame
    Vector6 nu_d0_dot;
    // d/dt (R̃ a) = −ω₀ × (R̃ a) + R̃ (ω_d × a + ȧ)
    nu_d0_dot.head<3>() =
        -w0.cross(nu_d0_.head<3>()) + R_err_ * (wd.cross(d.nu0.head<3>()) + d.nu0_dot.head<3>());
    nu_d0_dot.tail<3>() =
        -w0.cross(nu_d0_.tail<3>()) + R_err_ * (wd.cross(d.nu0.tail<3>()) + d.nu0_dot.tail<3>());
    // d/dt (R₀ᵀ p̃) = −ω₀ × R₀ᵀ p̃ + R₀ᵀ ṗ_d − v₀, with R₀ᵀ ṗ_d = ν_d,0 linear part
    const Vector3 e_p_dot = -w0.cross(e0_.head<3>()) + nu_d0_.head<3>() - x.nu0.head<3>();
    // Q̃̇ = −½ {0, ω₀} ⊗ Q̃ + ½ Q̃ ⊗ {0, ω_d}
    Vector4 w0q, wdq;
    w0q << 0.0, w0;
    wdq << 0.0, wd;
    const Vector4 Q_err_dot = -0.5 * quat_multiply(w0q, Q_err_) + 0.5 * quat_multiply(Q_err_, wdq);
    nu_ref_dot_[0].head<3>() = nu_d0_dot.head<3>() + cfg_.lambda_p0 * e_p_dot;
    nu_ref_dot_[0].tail<3>() = nu_d0_dot.tail<3>() + cfg_.lambda_o0 * Q_err_dot.tail<3>();
    h_ff_[0] = feedforward_wrench(0);

    for (int i = 1; i <= n; ++i) {
      const Vector6& z = model_.joint_axis(i);
      const Transform& X = data_.X[i];
      // q̈_ref,i = q̈_d,i + λ_i (q̇_d,i − q̇_i)   (the derivative of Eq. (10))
      qddot_ref_[i - 1] = d.qddot[i - 1] + cfg_.lambda[i - 1] * (d.qdot[i - 1] - x.qdot[i - 1]);
      // ν_ref,i = U_iᵀ ν_ref,i−1 + q̇_ref,i z_i   (10)
      // ν̇_ref,i = U_iᵀ ν̇_ref,i−1 + (U_iᵀ ν_ref,i−1) × z_i q̇_i + z_i q̈_ref,i   (its derivative)
      nu_ref_[i] = transport_twist(X, nu_ref_[i - 1]);
      nu_ref_dot_[i] = transport_twist(X, nu_ref_dot_[i - 1]);
      nu_ref_dot_[i] += motion_cross(nu_ref_[i], x.qdot[i - 1] * z);
      nu_ref_dot_[i] += qddot_ref_[i - 1] * z;
      nu_ref_[i] += qdot_ref_[i - 1] * z;
      h_ff_[i] = feedforward_wrench(i);
    }
  }

  /// The backward pass, i = n..0: the required wrench h_r,i (13), the control wrench h_c,i (15),
  /// the joint torque τ_i (17) and the vehicle's generalized force h_c,0 (18), each output
  /// saturated to its limit.
  [[gnu::always_inline]] void backward_wrenches() noexcept {
    const int n = model_.n_links();
    saturated_ = false;
    limited_dofs_ = 0;
    for (int i = n; i >= 0; --i) {
      // h_r,i = Y(R_i) θ̂_i + K_v,i s_i (+ the feed-forward)   (13), (14)
      bodies_[i].required_wrench(data_.T_W[i].R, s_[i], h_r_[i]);
      if (UVMS_UNLIKELY(cfg_.feedforward)) h_r_[i] += h_ff_[i];
      // h_c,i = h_r,i + U_{i+1} h_c,i+1   (15); at i = 0 this is (18)
      if (i < n)
        detail::propagate_wrench(h_r_[i], data_.X[i + 1], h_c_[i + 1], h_c_[i]);
      else
        h_c_[i] = h_r_[i];
      if (i > 0) {
        // τ_i = z_{i−1}^iᵀ h_c,i   (17) (+ the nominal joint friction with the feed-forward)
        const Vector6& z = model_.joint_axis(i);
        const Vector6& h = h_c_[i];
        double t = ((z[0] * h[0] + z[1] * h[1]) + (z[2] * h[2] + z[3] * h[3])) +
                   (z[4] * h[4] + z[5] * h[5]);
        if (UVMS_UNLIKELY(cfg_.feedforward)) t += model_.joint(i).friction * qdot_ref_[i - 1];
        tau_unsat_[i - 1] = t;
        const double lim = cfg_.tau_max[i - 1];
        tau_[i - 1] = std::clamp(t, -lim, lim);
        saturated_ = saturated_ || tau_[i - 1] != t;
      }
    }
    // the vehicle's generalized force h_c,0   (18)
    h0_unsat_ = h_c_[0];
    h0_ = h0_unsat_.cwiseMax(-cfg_.h0_max).cwiseMin(cfg_.h0_max);
    saturated_ = saturated_ || h0_ != h0_unsat_;
  }

  /// Nominal model's inertial, Coriolis and damping terms of Y' in Eq. (13), for body i:
  ///     M ν̇_ref + C_RB(ν) ν_ref + C_A(ν_rel)(ν_ref − ν_c) + M_A [ω × v_c; 0] + D(ν_rel) ν_rel
  /// (at ν_ref = ν this is exactly the body's bias without the restoring part, see body.hpp).
  [[nodiscard]] Vector6 feedforward_wrench(int i) const noexcept {
    const BodyModel& b = model_.body(i);
    const Matrix3& R = data_.T_W[i].R;
    const Vector6& nu = data_.nu[i];
    const Vector3 vc_b = R.transpose() * model_.environment().current_W;
    Vector6 nu_rel = nu;
    nu_rel.head<3>() -= vc_b;
    Vector6 ref_rel = nu_ref_[i];
    ref_rel.head<3>() -= vc_b;
    Vector6 h;
    h.noalias() = b.M * nu_ref_dot_[i];
    h.noalias() += coriolis_matrix(b.M_RB, nu) * nu_ref_[i];
    h.noalias() += coriolis_matrix(b.params.M_A, nu_rel) * ref_rel;
    Vector6 dnu;
    dnu.head<3>() = nu.tail<3>().cross(vc_b);
    dnu.tail<3>().setZero();
    h.noalias() += b.params.M_A * dnu;
    h -= b.damping(nu_rel);
    return h;
  }

  ChainModel model_;
  ControllerConfig cfg_;
  ChainData data_;
  std::vector<BodyController> bodies_;
  mutable std::vector<Vector6> nu_ref_;  // ν_ref,0 always; i ≥ 1 filled by nu_ref() on demand
  mutable bool nu_ref_current_ = false;
  std::vector<Vector6> nu_ref_dot_, s_, h_r_, h_c_;
  std::vector<Vector6> h_ff_;  // the feed-forward wrenches of Eq. (13)
  VectorX qdot_ref_, qddot_ref_, s_q_, tau_, tau_unsat_, qdot_meas_;
  Vector4 Q_err_ = quat_identity();      // Q̃₀ of Eq. (11)
  Matrix3 R_err_ = Matrix3::Identity();  // its rotation R₀ᵀ R_d,0
  Vector6 nu_d0_ = Vector6::Zero();      // ν_d,0 in the actual vehicle frame
  Vector6 nu0_meas_ = Vector6::Zero();
  Vector6 e0_ = Vector6::Zero();
  Vector6 h0_ = Vector6::Zero();
  Vector6 h0_unsat_ = Vector6::Zero();
  bool saturated_ = false;
  std::uint8_t limited_dofs_ = 0;  // the vehicle's DOFs limited downstream (bit k = DOF k)
};

}  // namespace uvms
