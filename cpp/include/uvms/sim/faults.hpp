#pragma once
/// @file
/// Faults injected into the closed loop of sim/closed_loop.hpp: what the paper's
/// Sec. 4 study does not model, to measure how the controller of Eqs. (10)-(18) copes.
///
///  - sensor faults act on the state the controller sees: white noise on p₀, the attitude, ν₀,
///    q and q̇, and a measurement delay of a whole number of control periods;
///  - actuator faults act on the command applied to the plant: saturation of h₀ and τ (the
///    limits are installed in the controller, which then knows it is saturated and adapts as
///    its options say: ControllerConfig::freeze_adaptation_when_saturated and
///    adaptation_scale_when_saturated), the loss of one actuation direction of the vehicle and
///    of one joint's torque from a given time;
///  - plant faults change the simulated model at a given time: an unknown payload picked up by
///    the end effector (mass and volume), a step of the ocean current, a buoyancy error of the
///    vehicle (its volume scaled by 1 + buoyancy_error). The controller's nominal model is left
///    as it is: the adaptation has to find the change.
///
/// A timed fault is active iff its time is finite (+inf, the default, means never). Everything
/// is built and validated at construction (the faulted plant models are precomputed and swapped
/// in at the fault time); the per-period calls allocate nothing, throw nothing and print
/// nothing. The noise is deterministic for a given seed: std::mt19937_64 (fully specified by
/// the C++ standard) with our own Box-Muller transform (std::normal_distribution is
/// implementation-defined).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "uvms/detail/validate.hpp"
#include "uvms/fields.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/sim/simulator.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// The faults of one run, as plain data (all off by default). Field names are the paths of the
/// scenario file's `faults:` section (see io/scenario.hpp).
struct FaultConfig {
  static constexpr double kNever = std::numeric_limits<double>::infinity();

  // --- sensors ---------------------------------------------------------------------------
  Vector3 noise_p0_W = Vector3::Zero();      ///< σ of the vehicle position, inertial [m]
  Vector3 noise_attitude = Vector3::Zero();  ///< σ of a small rotation about body axes [rad]
  Vector6 noise_nu0 = Vector6::Zero();       ///< σ of the vehicle twist [m/s, rad/s]
  VectorX noise_q;                           ///< σ of q (n, or empty = none) [rad]
  VectorX noise_qdot;                        ///< σ of q̇ (n, or empty = none) [rad/s]
  std::uint64_t seed = 1;                    ///< seed of the noise generator
  int delay_periods = 0;  ///< the controller sees the state of this many periods ago, ≥ 0

  // --- actuators -------------------------------------------------------------------------
  Vector6 h0_max = Vector6::Constant(kNever);   ///< actuator limits |h₀| [N, N m]
  VectorX tau_max;                              ///< actuator limits |τ| (n or empty) [N m]
  int lost_vehicle_direction = 0;               ///< index 0..5 of h₀ ([force; moment])
  double lost_vehicle_direction_time = kNever;  ///< from then on h₀[index] = 0 [s]
  int lost_joint = 1;                           ///< joint 1..n
  double lost_joint_time = kNever;              ///< from then on τ[lost_joint − 1] = 0 [s]

  // --- plant -----------------------------------------------------------------------------
  double payload_mass = 0.0;                 ///< point mass at the end-effector origin [kg], ≥ 0
  double payload_volume = 0.0;               ///< its displaced volume [m³], ≥ 0
  double payload_time = kNever;              ///< picked up at [s]
  Vector3 current_step_W = Vector3::Zero();  ///< the new current, inertial [m/s]
  double current_step_time = kNever;         ///< [s]
  double buoyancy_error = 0.0;               ///< relative error of the vehicle's volume, > −1
  double buoyancy_error_time = kNever;       ///< [s] (0: from the start)

  [[nodiscard]] bool has_noise() const {
    return !noise_p0_W.isZero(0.0) || !noise_attitude.isZero(0.0) || !noise_nu0.isZero(0.0) ||
           (noise_q.size() > 0 && !noise_q.isZero(0.0)) ||
           (noise_qdot.size() > 0 && !noise_qdot.isZero(0.0));
  }
  [[nodiscard]] bool has_saturation() const {
    return !(h0_max.array() == kNever).all() ||
           (tau_max.size() > 0 && !(tau_max.array() == kNever).all());
  }
  /// True if any fault is configured.
  [[nodiscard]] bool any() const {
    return has_noise() || delay_periods > 0 || has_saturation() ||
           std::isfinite(lost_vehicle_direction_time) || std::isfinite(lost_joint_time) ||
           std::isfinite(payload_time) || std::isfinite(current_step_time) ||
           std::isfinite(buoyancy_error_time);
  }

  /// Throws std::invalid_argument naming the field (`faults.<field>`) and the value for a
  /// configuration that does not fit an n-link chain or holds a bad value.
  void validate(int n) const {
    using namespace detail;
    auto sigma = [&](const std::string& f, const VectorX& s, bool may_be_empty) {
      if (!(may_be_empty && s.size() == 0) && s.size() != n)
        fail("faults." + f, "must have size n = " + std::to_string(n) + " (or be empty)",
             std::to_string(s.size()));
      require_nonnegative("faults." + f, s);
    };
    require_nonnegative("faults.noise_p0_W", noise_p0_W);
    require_nonnegative("faults.noise_attitude", noise_attitude);
    require_nonnegative("faults.noise_nu0", noise_nu0);
    sigma("noise_q", noise_q, true);
    sigma("noise_qdot", noise_qdot, true);
    if (delay_periods < 0 || delay_periods > kMaxDelayPeriods)
      fail("faults.delay_periods", "must be in [0, " + std::to_string(kMaxDelayPeriods) + "]",
           std::to_string(delay_periods));
    if (h0_max.array().isNaN().any() || (h0_max.array() <= 0.0).any())
      fail("faults.h0_max", "entries must be > 0 (inf for no limit)", format_value(h0_max));
    if (tau_max.size() != 0 && tau_max.size() != n)
      fail("faults.tau_max", "must have size n = " + std::to_string(n) + " (or be empty)",
           std::to_string(tau_max.size()));
    if (tau_max.array().isNaN().any() || (tau_max.array() <= 0.0).any())
      fail("faults.tau_max", "entries must be > 0 (inf for no limit)", format_value(tau_max));
    auto time = [&](const std::string& f, double t) {
      if (std::isnan(t) || t < 0.0 || t == -kNever)
        fail("faults." + f, "must be >= 0 (inf for never)", format_value(t));
    };
    time("lost_vehicle_direction_time", lost_vehicle_direction_time);
    time("lost_joint_time", lost_joint_time);
    time("payload_time", payload_time);
    time("current_step_time", current_step_time);
    time("buoyancy_error_time", buoyancy_error_time);
    if (lost_vehicle_direction < 0 || lost_vehicle_direction > 5)
      fail("faults.lost_vehicle_direction", "must be in [0, 5] (index of h0 [force; moment])",
           std::to_string(lost_vehicle_direction));
    if (std::isfinite(lost_joint_time) && (lost_joint < 1 || lost_joint > n))
      fail("faults.lost_joint", "must be in [1, n = " + std::to_string(n) + "]",
           std::to_string(lost_joint));
    require_nonnegative("faults.payload_mass", payload_mass);
    require_nonnegative("faults.payload_volume", payload_volume);
    if (std::isfinite(payload_time) && n == 0)
      fail("faults.payload_time", "needs an arm (n >= 1) to carry the payload", "n = 0");
    require_finite("faults.current_step_W", current_step_W);
    require_finite("faults.buoyancy_error", buoyancy_error);
    if (!(buoyancy_error > -1.0 && buoyancy_error <= 1.0))
      fail("faults.buoyancy_error", "must be in (-1, 1] (relative error of the vehicle volume)",
           format_value(buoyancy_error));
  }

  /// Largest measurement delay accepted [control periods].
  static constexpr int kMaxDelayPeriods = 10000;
};

/// The fields of a FaultConfig (see uvms/fields.hpp): every one optional in a scenario file,
/// written only when set; times .inf = never.
constexpr auto fields(Tag<FaultConfig>) {
  using F = FaultConfig;
  return std::make_tuple(
      field("seed", &F::seed, "noise generator").optional(),
      field("noise_p0_W", &F::noise_p0_W, "std dev of the position, inertial [m]").optional(),
      field("noise_attitude", &F::noise_attitude, "std dev about the body axes [rad]").optional(),
      field("noise_nu0", &F::noise_nu0, "std dev of the body twist [m/s, rad/s]").optional(),
      field("noise_q", &F::noise_q, "std dev [rad]").per_joint_or_absent(),
      field("noise_qdot", &F::noise_qdot, "std dev [rad/s]").per_joint_or_absent(),
      field("delay_periods", &F::delay_periods, "measurement delay [periods]")
          .range(0, F::kMaxDelayPeriods)
          .optional(),
      field("h0_max", &F::h0_max, "actuator limits [N, N m]").inf().optional(),
      field("tau_max", &F::tau_max, "actuator limits [N m]").inf().per_joint_or_absent(),
      field("lost_vehicle_direction", &F::lost_vehicle_direction, "index of h0, [force; moment]")
          .range(0, 5)
          .optional(),
      field("lost_vehicle_direction_time", &F::lost_vehicle_direction_time, "[s]").inf().optional(),
      field("lost_joint", &F::lost_joint, "1..n").up_to_n(1).optional(),
      field("lost_joint_time", &F::lost_joint_time, "[s]").inf().optional(),
      field("payload_mass", &F::payload_mass, "[kg]").optional(),
      field("payload_volume", &F::payload_volume, "[m^3]").optional(),
      field("payload_time", &F::payload_time, "[s]").inf().optional(),
      field("current_step_W", &F::current_step_W, "new current, inertial [m/s]").optional(),
      field("current_step_time", &F::current_step_time, "[s]").inf().optional(),
      field("buoyancy_error", &F::buoyancy_error, "relative error of the vehicle volume")
          .optional(),
      field("buoyancy_error_time", &F::buoyancy_error_time, "[s]").inf().optional());
}

/// Link n's parameters with a point payload of mass m and volume V at the point r (frame n)
/// rigidly attached: combined mass, centre of gravity, inertia about the new centre (parallel
/// axis theorem), volume and centre of buoyancy. The payload's added mass and drag are neglected.
[[nodiscard]] inline BodyParameters with_point_payload(const BodyParameters& b, double m, double V,
                                                       const Vector3& r) {
  BodyParameters c = b;
  c.mass = b.mass + m;
  c.r_G = (b.mass * b.r_G + m * r) / c.mass;
  const auto steiner = [](double mass, const Vector3& d) -> Matrix3 {
    return mass * (d.squaredNorm() * Matrix3::Identity() - d * d.transpose());
  };
  c.I_G = b.I_G + steiner(b.mass, b.r_G - c.r_G) + steiner(m, r - c.r_G);
  c.volume = b.volume + V;
  c.r_B = (b.volume * b.r_B + V * r) / c.volume;
  return c;
}

/// White Gaussian numbers, deterministic for a seed on every platform: std::mt19937_64 and the
/// Box-Muller transform. No allocation.
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed = 1) : eng_(seed) {}
  void seed(std::uint64_t s) noexcept {
    eng_.seed(s);
    has_spare_ = false;
  }
  /// A standard normal sample.
  double operator()() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    // u1 in (0, 1]: 53 random bits, never 0, so log(u1) is finite
    const double u1 = (static_cast<double>(eng_() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = static_cast<double>(eng_() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * 3.14159265358979323846 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  std::mt19937_64 eng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// The machinery of a FaultConfig for one closed loop: the noise source, the delay line (a ring
/// of delay_periods + 1 states, preallocated), the command faults and the precomputed faulted
/// plant models. Built once; measure(), command() and plant_events() allocate nothing.
class FaultInjector {
 public:
  FaultInjector() = default;
  /// @param plant the plant model before any fault (the plant faults are applied to copies)
  FaultInjector(const FaultConfig& config, const ChainModel& plant) : cfg_(config) {
    const int n = plant.n_links();
    cfg_.validate(n);
    if (cfg_.noise_q.size() == 0) cfg_.noise_q = VectorX::Zero(n);
    if (cfg_.noise_qdot.size() == 0) cfg_.noise_qdot = VectorX::Zero(n);
    if (cfg_.tau_max.size() == 0) cfg_.tau_max = VectorX::Constant(n, FaultConfig::kNever);
    noise_ = cfg_.has_noise();
    rng_.seed(cfg_.seed);
    ring_.assign(static_cast<std::size_t>(cfg_.delay_periods) + 1, State(n));
    noisy_ = State(n);
    // plant events, in time order, each model holding the faults of all earlier events
    struct Event {
      double t;
      int kind;
    };
    std::vector<Event> ev;
    if (std::isfinite(cfg_.buoyancy_error_time)) ev.push_back({cfg_.buoyancy_error_time, 0});
    if (std::isfinite(cfg_.payload_time)) ev.push_back({cfg_.payload_time, 1});
    if (std::isfinite(cfg_.current_step_time)) ev.push_back({cfg_.current_step_time, 2});
    std::stable_sort(ev.begin(), ev.end(),
                     [](const Event& a, const Event& b) { return a.t < b.t; });
    ChainParameters p = plant.parameters();
    for (const Event& e : ev) {
      if (e.kind == 0) p.vehicle.volume *= 1.0 + cfg_.buoyancy_error;
      if (e.kind == 1)
        p.links.back() =
            with_point_payload(p.links.back(), cfg_.payload_mass, cfg_.payload_volume, p.tool.r);
      if (e.kind == 2) p.environment.current_W = cfg_.current_step_W;
      event_time_.push_back(e.t);
      event_model_.emplace_back(p);
    }
  }

  [[nodiscard]] const FaultConfig& config() const noexcept { return cfg_; }

  /// Restart: the noise from its seed, an empty delay line, and the plant model before the
  /// faults (the events already applied to `sim` are undone). Outside the loop.
  void reset(Simulator& sim) {
    rng_.seed(cfg_.seed);
    pushed_ = 0;
    while (applied_ > 0) sim.swap_model(event_model_[static_cast<std::size_t>(--applied_)]);
  }

  /// The state the controller sees for the true state x: x with the sensor noise, delayed by
  /// delay_periods calls (the first calls see the first measurement). Returns x itself when no
  /// sensor fault is set. No allocation.
  [[nodiscard]] const State& measure(const State& x) noexcept {
    if (!noise_ && cfg_.delay_periods == 0) return x;
    const State* m = &x;
    if (noise_) {
      noisy_ = x;
      for (int k = 0; k < 3; ++k) noisy_.p0_W[k] += cfg_.noise_p0_W[k] * rng_();
      Vector4 dq;
      dq[0] = 1.0;
      for (int k = 0; k < 3; ++k) dq[k + 1] = 0.5 * cfg_.noise_attitude[k] * rng_();
      noisy_.Q0 = quat_multiply(x.Q0, dq);  // a small rotation about the body axes
      noisy_.Q0 /= noisy_.Q0.norm();
      for (int k = 0; k < 6; ++k) noisy_.nu0[k] += cfg_.noise_nu0[k] * rng_();
      for (Eigen::Index k = 0; k < noisy_.q.size(); ++k) noisy_.q[k] += cfg_.noise_q[k] * rng_();
      for (Eigen::Index k = 0; k < noisy_.qdot.size(); ++k)
        noisy_.qdot[k] += cfg_.noise_qdot[k] * rng_();
      m = &noisy_;
    }
    if (cfg_.delay_periods == 0) return *m;
    // the ring holds the last delay + 1 measurements; the output is the oldest of them
    const std::int64_t size = cfg_.delay_periods + 1;
    ring_[static_cast<std::size_t>(pushed_ % size)] = *m;
    const std::int64_t out = std::max<std::int64_t>(pushed_ - cfg_.delay_periods, 0) % size;
    ++pushed_;
    return ring_[static_cast<std::size_t>(out)];
  }

  /// The command the actuators apply at time t for the controller's h0 and tau (already within
  /// the actuator limits, which ClosedLoop installs in the controller): the lost vehicle
  /// direction and the lost joint give zero. No allocation.
  void command(double t, const Vector6& h0, const VectorX& tau, Vector6& h0_out,
               VectorX& tau_out) const noexcept {
    h0_out = h0;
    tau_out = tau;
    if (t >= cfg_.lost_vehicle_direction_time) h0_out[cfg_.lost_vehicle_direction] = 0.0;
    if (t >= cfg_.lost_joint_time) tau_out[cfg_.lost_joint - 1] = 0.0;
  }

  /// Apply to `sim` the plant faults whose time has come (t ≥ fault time): the precomputed
  /// faulted model is swapped in. No allocation.
  void plant_events(double t, Simulator& sim) noexcept {
    while (applied_ < static_cast<int>(event_time_.size()) &&
           t >= event_time_[static_cast<std::size_t>(applied_)])
      sim.swap_model(event_model_[static_cast<std::size_t>(applied_++)]);
  }

  /// Number of plant faults applied so far.
  [[nodiscard]] int plant_events_applied() const noexcept { return applied_; }

 private:
  FaultConfig cfg_;
  bool noise_ = false;
  NormalSource rng_;
  State noisy_;
  std::vector<State> ring_;
  std::int64_t pushed_ = 0;
  std::vector<double> event_time_;
  std::vector<ChainModel> event_model_;
  int applied_ = 0;
};

}  // namespace uvms
