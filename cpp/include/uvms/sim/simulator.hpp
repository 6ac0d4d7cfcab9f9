#pragma once
/// @file
/// The plant simulator: a floating vehicle with an n-link arm in water, integrated at a fixed
/// step (RK4 by default, 1 kHz default rate) with the vehicle's generalized force h₀ and the
/// joint torques τ as inputs, and a preallocated trajectory log for runs of many steps.

#include <cassert>
#include <stdexcept>
#include <string>
#include <utility>

#include "uvms/detail/validate.hpp"
#include "uvms/dynamics/newton_euler.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/sim/integrator.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Trajectory of a run, one row per sample (the initial state and then one row per step).
/// Row-major, so that recording a sample writes contiguous memory.
struct SimLog {
  VectorX t;      ///< (N+1) [s]
  MatrixXr p0_W;  ///< (N+1) × 3 [m]
  MatrixXr Q0;    ///< (N+1) × 4, [η, ε]
  MatrixXr nu0;   ///< (N+1) × 6
  MatrixXr q;     ///< (N+1) × n
  MatrixXr qdot;  ///< (N+1) × n

  void resize(Eigen::Index rows, int n) {
    t.resize(rows);
    p0_W.resize(rows, 3);
    Q0.resize(rows, 4);
    nu0.resize(rows, 6);
    q.resize(rows, n);
    qdot.resize(rows, n);
  }
  void record(Eigen::Index k, double time, const State& x) noexcept {
    t[k] = time;
    p0_W.row(k) = x.p0_W.transpose();
    Q0.row(k) = x.Q0.transpose();
    nu0.row(k) = x.nu0.transpose();
    q.row(k) = x.q.transpose();
    qdot.row(k) = x.qdot.transpose();
  }
};

/// Fixed-step plant simulator. Holds its own copy of the model, the state and every workspace.
class Simulator {
 public:
  /// @param dt  step [s], in (0, 1]; 1e-3 (1 kHz) by default.
  explicit Simulator(const ChainModel& model, double dt = 1e-3, Integrator scheme = Integrator::RK4)
      : model_(model),
        data_(model_),
        work_(model_.n_links()),
        state_(model_.n_links()),
        dt_(dt),
        scheme_(scheme) {
    check_dt(dt);
  }

  [[nodiscard]] const ChainModel& model() const noexcept { return model_; }
  [[nodiscard]] const State& state() const noexcept { return state_; }
  [[nodiscard]] double time() const noexcept { return time_; }
  [[nodiscard]] double dt() const noexcept { return dt_; }
  [[nodiscard]] Integrator integrator() const noexcept { return scheme_; }
  /// The workspace of the last evaluation (kinematics, twists, ...) for inspection.
  [[nodiscard]] ChainData& data() noexcept { return data_; }

  void set_dt(double dt) {
    check_dt(dt);
    dt_ = dt;
  }
  void set_time(double t) {
    detail::require_finite("time", t);
    time_ = t;
  }
  /// Replace the state (validated: sizes, finiteness, unit quaternion, which is renormalised).
  void set_state(const State& x) {
    validate_state(model_, x);
    state_ = x;
    state_.Q0 /= state_.Q0.norm();
  }

  /// Exchange the simulated model with `other` (a plant fault: payload, current, buoyancy; see
  /// sim/faults.hpp). Swapping never allocates; the state, time and workspaces are kept.
  /// @pre other has the same structure (number of links, joint types), checked by the caller.
  void swap_model(ChainModel& other) noexcept {
    assert(other.n_links() == model_.n_links());
    std::swap(model_, other);
  }

  /// One step of dt with h₀ (6, vehicle body frame [N, N m]) and τ (n [N m]) held over the step.
  /// O(n), no allocation; inputs must be finite (see step_checked()).
  void step(const Vector6& h0, const Eigen::Ref<const VectorX>& tau) noexcept {
    integrate_step(model_, data_, work_, scheme_, dt_, h0, tau, state_);
    time_ += dt_;
  }

  /// step() with the inputs validated first (sizes, finiteness): for scripting.
  void step_checked(const Vector6& h0, const Eigen::Ref<const VectorX>& tau) {
    check_inputs(h0, tau);
    step(h0, tau);
  }

  /// Run n_steps with constant inputs, logging every step into `log` (resized here, before the
  /// loop; the loop itself allocates nothing).
  void run(Eigen::Index n_steps, const Vector6& h0, const Eigen::Ref<const VectorX>& tau,
           SimLog& log) {
    if (n_steps < 0) detail::fail("n_steps", "must be >= 0", std::to_string(n_steps));
    check_inputs(h0, tau);
    log.resize(n_steps + 1, model_.n_links());
    log.record(0, time_, state_);
    for (Eigen::Index k = 1; k <= n_steps; ++k) {
      step(h0, tau);
      log.record(k, time_, state_);
    }
  }

  /// Run with per-step inputs: row k of h0 (N × 6) and tau (N × n) is applied over step k.
  void run(const Eigen::Ref<const MatrixX>& h0, const Eigen::Ref<const MatrixX>& tau, SimLog& log) {
    const Eigen::Index N = h0.rows();
    if (h0.cols() != 6) detail::fail("h0", "must have 6 columns", std::to_string(h0.cols()));
    if (tau.rows() != N || tau.cols() != model_.n_links())
      detail::fail(
          "tau",
          "must have shape (" + std::to_string(N) + ", " + std::to_string(model_.n_links()) + ")",
          "(" + std::to_string(tau.rows()) + ", " + std::to_string(tau.cols()) + ")");
    detail::require_finite("h0", h0);
    detail::require_finite("tau", tau);
    log.resize(N + 1, model_.n_links());
    log.record(0, time_, state_);
    VectorX tau_k(model_.n_links());
    for (Eigen::Index k = 0; k < N; ++k) {
      const Vector6 h0_k = h0.row(k).transpose();
      tau_k = tau.row(k).transpose();
      step(h0_k, tau_k);
      log.record(k + 1, time_, state_);
    }
  }

  /// Total kinetic energy (bodies and added fluid) in the current state [J].
  [[nodiscard]] double kinetic_energy() {
    update_state_terms(model_, data_, state_);
    return uvms::kinetic_energy(model_, data_);
  }

 private:
  static void check_dt(double dt) {
    detail::require_positive("dt", dt);
    if (dt > 1.0) detail::fail("dt", "must be <= 1 s", detail::format_value(dt));
  }
  void check_inputs(const Vector6& h0, const Eigen::Ref<const VectorX>& tau) const {
    if (tau.size() != model_.n_links())
      detail::fail("tau", "must have size n = " + std::to_string(model_.n_links()),
                   std::to_string(tau.size()));
    detail::require_finite("h0", h0);
    detail::require_finite("tau", tau);
  }

  ChainModel model_;
  ChainData data_;
  IntegratorWorkspace work_;
  State state_;
  double dt_;
  Integrator scheme_;
  double time_ = 0.0;
};

}  // namespace uvms
