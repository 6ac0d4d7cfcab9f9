#pragma once
/// @file
/// The plant simulator: a floating vehicle with an n-link arm in water, integrated at a fixed
/// step (RK4 by default, 1 kHz default rate) with the vehicle's generalized force h₀ and the
/// joint torques τ as inputs, and a preallocated trajectory log for runs of many steps.
///
/// A step never hands back a non-finite state: step() checks the inputs and the new state and,
/// at the first non-finite value, keeps the last finite state (time not advanced) and returns a
/// StepStatus naming it; the run helpers then throw DivergenceError with the samples before it
/// kept in their log. A step diverges when its inputs drive the plant past the stability limit
/// of the integrator (stable_speed_limits() in sim/integrator.hpp).

#include <cassert>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "uvms/detail/validate.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/dynamics/newton_euler.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/hydrodynamics.hpp"
#include "uvms/sim/integrator.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// What a step checks for non-finite values: the inputs h₀ and τ (the command, in a closed
/// loop), then the fields of the new State.
enum class SimQuantity : std::uint8_t { None, h0, tau, p0_W, Q0, nu0, q, qdot };

/// "h0", "tau", "p0_W", "Q0", "nu0", "q", "qdot" ("" for None): the names of State's fields.
[[nodiscard]] constexpr const char* quantity_name(SimQuantity q) noexcept {
  switch (q) {
    case SimQuantity::h0:
      return "h0";
    case SimQuantity::tau:
      return "tau";
    case SimQuantity::p0_W:
      return "p0_W";
    case SimQuantity::Q0:
      return "Q0";
    case SimQuantity::nu0:
      return "nu0";
    case SimQuantity::q:
      return "q";
    case SimQuantity::qdot:
      return "qdot";
    case SimQuantity::None:
      break;
  }
  return "";
}

/// Outcome of one step: ok(), or the first non-finite value met (the inputs first, then the new
/// state as first_non_finite() orders it). Plain data, set without allocation.
struct StepStatus {
  SimQuantity quantity = SimQuantity::None;  ///< None: every value finite
  int index = -1;                            ///< the component of `quantity`
  double value = 0.0;                        ///< its value: NaN, +inf or −inf
  /// Time of the non-finite value [s]: the start of the step for an input, its end for the state.
  double time = 0.0;

  [[nodiscard]] bool ok() const noexcept { return quantity == SimQuantity::None; }
  /// "nu0[0] = nan" ("" when ok()). Allocates: for reports, not for the step.
  [[nodiscard]] std::string describe() const {
    if (ok()) return "";
    const char* v = std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
    return std::string(quantity_name(quantity)) + "[" + std::to_string(index) + "] = " + v;
  }
};

namespace detail {
/// The first non-finite component of v into s (returns whether there was one).
template <typename V>
bool find_non_finite(const V& v, SimQuantity name, StepStatus& s) noexcept {
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    if (!std::isfinite(v[k])) {
      s.quantity = name;
      s.index = static_cast<int>(k);
      s.value = v[k];
      return true;
    }
  }
  return false;
}
}  // namespace detail

/// The first non-finite value of x, velocities first (a divergence starts in them, the poses
/// follow): nu0, qdot, then p0_W, Q0, q (ok() when all are finite). No allocation.
[[nodiscard]] inline StepStatus first_non_finite(const State& x) noexcept {
  StepStatus s;
  if (x.nu0.allFinite() && x.qdot.allFinite() && x.p0_W.allFinite() && x.Q0.allFinite() &&
      x.q.allFinite())
    return s;
  (void)(detail::find_non_finite(x.nu0, SimQuantity::nu0, s) ||
         detail::find_non_finite(x.qdot, SimQuantity::qdot, s) ||
         detail::find_non_finite(x.p0_W, SimQuantity::p0_W, s) ||
         detail::find_non_finite(x.Q0, SimQuantity::Q0, s) ||
         detail::find_non_finite(x.q, SimQuantity::q, s));
  return s;
}

/// The largest ratio |ν_r,i,k| / s_max,i,k over the bodies i and axes k of a state (see
/// stable_speed_limits()): below 1 every body moves slower than the step is stable for.
struct SpeedRatio {
  double ratio = 0.0;  ///< the largest |ν_r,i,k| / s_max,i,k (inf when s_max = 0 and ν ≠ 0)
  int body = 0;        ///< i: 0 the vehicle, 1..n the links
  int axis = 0;        ///< k: 0-2 linear [m/s], 3-5 angular [rad/s], body frame
  double speed = 0.0;  ///< |ν_r,i,k|
  double limit = 0.0;  ///< s_max,i,k
};

/// A run helper (Simulator::run, ClosedLoop::run) met a non-finite value: `status` names it,
/// `step` is the number of the step (or control period) of the run that met it, counted from 1;
/// the log holds the samples before it and the simulator its last finite state.
class DivergenceError : public std::runtime_error {
 public:
  DivergenceError(const std::string& message, const StepStatus& status, Eigen::Index step)
      : std::runtime_error(message), status_(status), step_(step) {}
  [[nodiscard]] const StepStatus& status() const noexcept { return status_; }
  [[nodiscard]] Eigen::Index step() const noexcept { return step_; }

 private:
  StepStatus status_;
  Eigen::Index step_;
};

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
  /// Keep the first `rows` samples (after a divergence). Allocates.
  void truncate(Eigen::Index rows) {
    t.conservativeResize(rows);
    for (MatrixXr* m : {&p0_W, &Q0, &nu0, &q, &qdot}) m->conservativeResize(rows, m->cols());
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
        last_finite_(model_.n_links()),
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
    last_status_ = StepStatus{};
  }

  /// Exchange the simulated model with `other` (a plant fault: payload, current, buoyancy; see
  /// sim/faults.hpp). Swapping never allocates; the state, time and workspaces are kept.
  /// @pre other has the same structure (number of links, joint types), checked by the caller.
  void swap_model(ChainModel& other) noexcept {
    assert(other.n_links() == model_.n_links());
    std::swap(model_, other);
  }

  /// One step of dt with h₀ (6, vehicle body frame [N, N m]) and τ (n [N m]) held over the step.
  /// O(n), no allocation, no exception. A non-finite input or new state is not taken: the state
  /// and the time stay those before the step (the last finite state), and the status names the
  /// first non-finite value; a later step tries again from there.
  StepStatus step(const Vector6& h0, const Eigen::Ref<const VectorX>& tau) noexcept {
    StepStatus s;
    s.time = time_;
    if (detail::find_non_finite(h0, SimQuantity::h0, s) ||
        detail::find_non_finite(tau, SimQuantity::tau, s))
      return last_status_ = s;
    last_finite_ = state_;  // same sizes: no allocation
    integrate_step(model_, data_, work_, scheme_, dt_, h0, tau, state_);
    s = first_non_finite(state_);
    if (!s.ok()) {
      s.time = time_ + dt_;
      state_ = last_finite_;
      return last_status_ = s;
    }
    time_ += dt_;
    return last_status_ = s;
  }

  /// The status of the last step() (ok() before the first).
  [[nodiscard]] const StepStatus& last_status() const noexcept { return last_status_; }

  /// step() with the inputs validated first (sizes, finiteness): for scripting.
  StepStatus step_checked(const Vector6& h0, const Eigen::Ref<const VectorX>& tau) {
    check_inputs(h0, tau);
    return step(h0, tau);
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
      const StepStatus s = step(h0, tau);
      if (!s.ok()) {
        log.truncate(k);
        throw divergence_error(s, k);
      }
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
      const StepStatus s = step(h0_k, tau_k);
      if (!s.ok()) {
        log.truncate(k + 1);
        throw divergence_error(s, k + 1);
      }
      log.record(k + 1, time_, state_);
    }
  }

  /// stable_speed_limits() of this simulator's model, step and scheme: (n+1) × 6 [m/s, rad/s].
  [[nodiscard]] MatrixX stable_speed_limits() const {
    return uvms::stable_speed_limits(model_, dt_, scheme_);
  }

  /// How close the current state is to the stability limit: the largest |ν_r,i,k| / s_max,i,k
  /// over the bodies and axes (relative to the water). Allocates: a check, not for the loop.
  [[nodiscard]] SpeedRatio speed_ratio() {
    const MatrixX limits = stable_speed_limits();
    forward_kinematics(model_, data_, state_.p0_W, state_.Q0, state_.q);
    forward_velocity(model_, data_, state_.nu0, state_.qdot);
    SpeedRatio worst;
    for (int i = 0; i < model_.n_bodies(); ++i) {
      const Vector6 nu_r =
          relative_twist(data_.nu[i], data_.T_W[i].R, model_.environment().current_W);
      for (int k = 0; k < 6; ++k) {
        const double v = std::abs(nu_r[k]);
        const double lim = limits(i, k);
        const double r = v == 0.0 ? 0.0 : v / lim;  // v / 0 = inf: unstable at any speed
        if (r > worst.ratio) worst = SpeedRatio{r, i, k, v, lim};
      }
    }
    return worst;
  }

  /// The DivergenceError of a run for status `s` met at step `step` (counted from 1): the
  /// message names the step, the time and the value, and, when the last finite state moves
  /// faster than the step is stable for, by how much. `what` names the run ("simulation",
  /// "closed loop") and `unit` its steps ("step", "control period"). Allocates.
  [[nodiscard]] DivergenceError divergence_error(const StepStatus& s, Eigen::Index step,
                                                 const std::string& what = "simulation",
                                                 const std::string& unit = "step") {
    std::ostringstream os;
    os.precision(6);
    os << what << " diverged at " << unit << " " << step << " (t = " << s.time
       << " s): " << s.describe();
    if (s.quantity == SimQuantity::h0 || s.quantity == SimQuantity::tau)
      os << (what == "simulation" ? " (input)" : " (command)");
    os << "; the state is kept at t = " << time_ << " s";
    const SpeedRatio r = speed_ratio();
    if (r.ratio > 1.0) {
      const bool linear = r.axis < 3;
      os << ", where body " << r.body << " moves at " << r.speed << (linear ? " m/s" : " rad/s")
         << " on axis " << r.axis << ", " << r.ratio << " times the stable limit " << r.limit
         << (linear ? " m/s" : " rad/s") << " of "
         << (scheme_ == Integrator::RK4 ? "rk4" : "semi_implicit_euler") << " at dt = " << dt_
         << " s (stable_speed_limits())";
    }
    return DivergenceError(os.str(), s, step);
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
  State last_finite_;  ///< the state before the step under way: restored when it diverges
  StepStatus last_status_;
  double dt_;
  Integrator scheme_;
  double time_ = 0.0;
};

}  // namespace uvms
