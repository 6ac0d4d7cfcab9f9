#pragma once
/// @file
/// Thruster layouts as data, the allocation matrix built from their geometry, thruster health,
/// and the plant-side thruster model (command clamp, rotor-speed setpoint, first-order rotor
/// lag, asymmetric thrust map with a dead band).
///
/// The paper's h₀ (Eq. (18)) is the generalized force on the vehicle, [force; moment] in the
/// body frame. A vehicle with N thrusters produces h₀ = B u, u ∈ ℝᴺ the thrusts [N], with
///     B = [d₁ … d_N; r₁ × d₁ … r_N × d_N]                                       (6 × N)
/// where r_i is thruster i's position and d_i its unit axis (the direction of the force of a
/// positive thrust), both in the body frame (x forward, y starboard, z down). B is always built
/// here from the geometry, never typed by hand. The layout `ideal` (no thrusters) is the
/// paper's ideal 6-DOF actuator: h₀ is applied as it is.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "uvms/detail/validate.hpp"
#include "uvms/fields.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Largest number of thrusters of a layout: the compile-time bound of every fixed-size buffer
/// of the allocator and of the thruster model (no heap use in the step).
inline constexpr int kMaxThrusters = 12;

/// A vector with one entry per thruster (fixed maximum size, no heap).
using VectorT = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxThrusters, 1>;
/// The 6 × N allocation matrix B (fixed maximum size, no heap).
using Matrix6T = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxThrusters>;

/// Names of the six degrees of freedom of h₀, in its order [force; moment].
inline const char* dof_name(int k) {
  static const char* const names[6] = {"surge (Fx)", "sway (Fy)",  "heave (Fz)",
                                       "roll (Mx)",  "pitch (My)", "yaw (Mz)"};
  return (k >= 0 && k < 6) ? names[k] : "?";
}

/// One thruster: geometry, limits and dynamics.
struct Thruster {
  std::string name;                    ///< unique within the layout
  Vector3 position = Vector3::Zero();  ///< r_i, body frame [m]
  Vector3 axis = Vector3::UnitX();     ///< d_i, body frame (normalised when B is built)
  double max_forward = 50.0;           ///< largest positive thrust [N], > 0
  double max_reverse = 40.0;           ///< largest negative thrust in magnitude [N], > 0
  double dead_band = 0.0;              ///< |command| below this gives no thrust [N], ≥ 0
  double time_constant = 0.0;          ///< τ of the rotor-speed lag [s], ≥ 0 (0: none)
};

/// The fields of a Thruster (uvms/fields.hpp): body frame, x forward, z down.
constexpr auto fields(Tag<Thruster>) {
  using T = Thruster;
  return std::make_tuple(
      field("name", &T::name, "unique within the layout"),
      field("position", &T::position, "r_i, body frame [m]"),
      field("axis", &T::axis, "d_i, direction of a positive thrust (normalised when B is built)"),
      field("max_forward", &T::max_forward, "largest positive thrust [N], > 0"),
      field("max_reverse", &T::max_reverse, "largest negative thrust in magnitude [N], > 0"),
      field("dead_band", &T::dead_band, "|command| below it gives no thrust [N], >= 0").defaulted(),
      field("time_constant", &T::time_constant, "rotor-speed lag [s], >= 0 (0: none)").defaulted());
}

/// A vehicle's thrusters. No thrusters = the ideal 6-DOF actuator (the paper's case study).
struct ThrusterLayout {
  std::string name = "ideal";
  std::vector<Thruster> thrusters;

  [[nodiscard]] bool ideal() const noexcept { return thrusters.empty(); }
  [[nodiscard]] int size() const noexcept { return static_cast<int>(thrusters.size()); }

  /// Throws std::invalid_argument naming the field (thrusters[i].<field>) and its value for a
  /// layout that cannot be used: too many thrusters, a duplicate or empty name, a non-finite
  /// position, a zero or non-finite axis, limits ≤ 0, a negative dead band or time constant.
  /// A layout whose B lacks rank is valid (see allocation.hpp's analyse_layout()).
  void validate() const {
    using detail::fail;
    using detail::format_value;
    if (size() > kMaxThrusters)
      fail("thrusters", "at most " + std::to_string(kMaxThrusters) + " thrusters",
           std::to_string(size()));
    for (int i = 0; i < size(); ++i) {
      const Thruster& t = thrusters[i];
      const std::string f = "thrusters[" + std::to_string(i) + "]";
      if (t.name.empty()) fail(f + ".name", "must not be empty", "''");
      for (int j = 0; j < i; ++j)
        if (thrusters[j].name == t.name)
          fail(f + ".name", "must be unique (also thrusters[" + std::to_string(j) + "])",
               "'" + t.name + "'");
      detail::require_finite(f + ".position", t.position);
      detail::require_finite(f + ".axis", t.axis);
      if (!(t.axis.norm() > 1e-9))
        fail(f + ".axis", "must be a nonzero direction", format_value(t.axis.transpose()));
      detail::require_positive(f + ".max_forward", t.max_forward);
      detail::require_positive(f + ".max_reverse", t.max_reverse);
      detail::require_nonnegative(f + ".dead_band", t.dead_band);
      if (!(t.dead_band < std::min(t.max_forward, t.max_reverse)))
        fail(f + ".dead_band", "must be below both limits", format_value(t.dead_band));
      detail::require_nonnegative(f + ".time_constant", t.time_constant);
    }
  }
};

/// B = [d; r × d] of a (validated) layout, one column per thruster: the wrench [force; moment]
/// about the body origin of a unit thrust; the axis is normalised first.
[[nodiscard]] inline Matrix6T allocation_matrix(const ThrusterLayout& layout) {
  layout.validate();
  Matrix6T B(6, layout.size());
  for (int i = 0; i < layout.size(); ++i) {
    const Thruster& t = layout.thrusters[i];
    const Vector3 d = t.axis / t.axis.norm();
    B.col(i).head<3>() = d;
    B.col(i).tail<3>() = t.position.cross(d);
  }
  return B;
}

/// The thrust limits [lower, upper] = [−max_reverse, max_forward] of every thruster.
inline void thrust_limits(const ThrusterLayout& layout, VectorT& lower, VectorT& upper) {
  lower.resize(layout.size());
  upper.resize(layout.size());
  for (int i = 0; i < layout.size(); ++i) {
    lower[i] = -layout.thrusters[i].max_reverse;
    upper[i] = layout.thrusters[i].max_forward;
  }
}

/// The fields of a ThrusterLayout (uvms/fields.hpp).
constexpr auto fields(Tag<ThrusterLayout>) {
  using L = ThrusterLayout;
  return std::make_tuple(field("name", &L::name, "the layout's name"),
                         field("thrusters", &L::thrusters, "the thrusters"));
}

/// The health of one thruster.
struct ThrusterHealth {
  enum class State : std::uint8_t {
    healthy,   ///< as designed
    failed,    ///< no thrust: bounds [0, 0]
    stuck,     ///< thrust held at stuck_thrust whatever the command: bounds [s, s]
    degraded,  ///< thrust scaled by efficiency η ∈ (0, 1]: B's column times η
  };
  State state = State::healthy;
  double stuck_thrust = 0.0;  ///< [N], within the limits (state stuck)
  double efficiency = 1.0;    ///< η (state degraded)

  [[nodiscard]] static ThrusterHealth failed() { return {State::failed, 0.0, 1.0}; }
  [[nodiscard]] static ThrusterHealth stuck(double s) { return {State::stuck, s, 1.0}; }
  [[nodiscard]] static ThrusterHealth degraded(double eta) { return {State::degraded, 0.0, eta}; }
  [[nodiscard]] bool operator==(const ThrusterHealth& o) const {
    return state == o.state && stuck_thrust == o.stuck_thrust && efficiency == o.efficiency;
  }
  [[nodiscard]] bool operator!=(const ThrusterHealth& o) const { return !(*this == o); }
};

/// Names of the health states in files and messages.
constexpr std::array<std::pair<const char*, ThrusterHealth::State>, 4> enum_names(
    Tag<ThrusterHealth::State>) {
  using S = ThrusterHealth::State;
  return {{{"healthy", S::healthy},
           {"failed", S::failed},
           {"stuck", S::stuck},
           {"degraded", S::degraded}}};
}

/// The fields of a ThrusterHealth (uvms/fields.hpp).
constexpr auto fields(Tag<ThrusterHealth>) {
  using H = ThrusterHealth;
  return std::make_tuple(
      field("state", &H::state, "healthy, failed, stuck or degraded"),
      field("stuck_thrust", &H::stuck_thrust, "[N], within the limits (state stuck)").optional(),
      field("efficiency", &H::efficiency, "eta in (0, 1] (state degraded)").optional());
}

/// Parses "healthy", "failed", "stuck", "degraded" (std::invalid_argument naming `field`).
inline ThrusterHealth::State health_state_from_string(const std::string& s,
                                                      const std::string& field = "state") {
  if (s == "healthy") return ThrusterHealth::State::healthy;
  if (s == "failed") return ThrusterHealth::State::failed;
  if (s == "stuck") return ThrusterHealth::State::stuck;
  if (s == "degraded") return ThrusterHealth::State::degraded;
  detail::fail(field, "must be one of healthy, failed, stuck, degraded", "'" + s + "'");
}

inline const char* to_string(ThrusterHealth::State s) {
  switch (s) {
    case ThrusterHealth::State::healthy:
      return "healthy";
    case ThrusterHealth::State::failed:
      return "failed";
    case ThrusterHealth::State::stuck:
      return "stuck";
    case ThrusterHealth::State::degraded:
      return "degraded";
  }
  return "?";
}

/// A health mask: one entry per thruster of a layout.
using ThrusterHealthMask = std::vector<ThrusterHealth>;

/// Throws std::invalid_argument naming health[i].<field> for a mask that does not fit the
/// layout: wrong size, a stuck thrust outside the thruster's limits, η outside (0, 1].
inline void validate_health(const ThrusterLayout& layout, const ThrusterHealthMask& health) {
  if (static_cast<int>(health.size()) != layout.size())
    detail::fail("health",
                 "must have one entry per thruster (" + std::to_string(layout.size()) + ")",
                 std::to_string(health.size()));
  for (int i = 0; i < layout.size(); ++i) {
    const std::string f = "health[" + std::to_string(i) + "]";
    const ThrusterHealth& h = health[i];
    const Thruster& t = layout.thrusters[i];
    if (h.state == ThrusterHealth::State::stuck &&
        !(h.stuck_thrust >= -t.max_reverse && h.stuck_thrust <= t.max_forward))
      detail::fail(f + ".stuck_thrust",
                   "must be within [-max_reverse, max_forward] = [" +
                       detail::format_value(-t.max_reverse) + ", " +
                       detail::format_value(t.max_forward) + "]",
                   detail::format_value(h.stuck_thrust));
    if (h.state == ThrusterHealth::State::degraded && !(h.efficiency > 0.0 && h.efficiency <= 1.0))
      detail::fail(f + ".efficiency", "must be in (0, 1]", detail::format_value(h.efficiency));
  }
}

/// The effect of a health mask on the allocation problem: the columns B_i η_i and the bounds
/// (failed [0, 0], stuck [s, s], otherwise the limits). Validates.
inline void apply_health(const ThrusterLayout& layout, const ThrusterHealthMask& health,
                         Matrix6T& B, VectorT& lower, VectorT& upper) {
  validate_health(layout, health);
  // column by column: GCC 12 warns falsely (-Wstringop-overflow) on a whole-matrix copy here
  const Matrix6T B_layout = allocation_matrix(layout);
  B.resize(6, B_layout.cols());
  for (Eigen::Index j = 0; j < B_layout.cols(); ++j) B.col(j) = B_layout.col(j);
  thrust_limits(layout, lower, upper);
  for (int i = 0; i < layout.size(); ++i) {
    const ThrusterHealth& h = health[i];
    switch (h.state) {
      case ThrusterHealth::State::healthy:
        break;
      case ThrusterHealth::State::failed:
        lower[i] = upper[i] = 0.0;
        break;
      case ThrusterHealth::State::stuck:
        lower[i] = upper[i] = h.stuck_thrust;
        break;
      case ThrusterHealth::State::degraded:
        B.col(i) *= h.efficiency;
        break;
    }
  }
}

/// The thrusters of the plant: per thruster, every step of length dt,
///   1. the command u clamped to [−max_reverse, max_forward]; zero inside the dead band;
///   2. the rotor-speed setpoint ω* of the thrust map inverted (normalised speed: ω = ±1 gives
///      the limit thrust, k₊ = max_forward, k₋ = max_reverse):
///          T(ω) = k₊ ω|ω| (ω ≥ 0),  k₋ ω|ω| (ω < 0)
///   3. the first-order lag τ ω̇ = ω* − ω discretised exactly for a setpoint held over the
///      step: ω ← α ω + (1 − α) ω*, α = exp(−dt/τ) (stable for every dt; τ = 0: α = 0);
///   4. the thrust T(ω) through the plant's health (failed 0, stuck s, degraded η T);
/// and the wrench h₀ = B T on the vehicle. The health here is the plant's truth, which the
/// allocator may or may not know.
class ThrusterBank {
 public:
  ThrusterBank() = default;
  explicit ThrusterBank(const ThrusterLayout& layout)
      : layout_(layout), B_(uvms::allocation_matrix(layout)) {
    health_.assign(layout.size(), ThrusterHealth{});
    const int n = layout.size();
    kp_.resize(n);
    km_.resize(n);
    db_.resize(n);
    tau_.resize(n);
    for (int i = 0; i < n; ++i) {
      kp_[i] = layout.thrusters[i].max_forward;
      km_[i] = layout.thrusters[i].max_reverse;
      db_[i] = layout.thrusters[i].dead_band;
      tau_[i] = layout.thrusters[i].time_constant;
    }
    lower_ = -km_;
    upper_ = kp_;
    reset();
  }

  [[nodiscard]] const ThrusterLayout& layout() const noexcept { return layout_; }
  [[nodiscard]] int size() const noexcept { return layout_.size(); }
  [[nodiscard]] const Matrix6T& allocation_matrix() const noexcept { return B_; }

  /// Rotor speeds and thrusts to zero.
  void reset() noexcept {
    omega_.setZero(size());
    thrust_.setZero(size());
    setpoint_.setZero(size());
  }

  /// The plant's health (validated; outside the step).
  void set_health(const ThrusterHealthMask& health) {
    validate_health(layout_, health);
    health_ = health;
  }
  /// One thruster's health, with the same fixed-size storage (no allocation, no throw for a
  /// mask entry already validated by validate_health()).
  void set_health(int i, const ThrusterHealth& h) noexcept { health_[i] = h; }
  [[nodiscard]] const ThrusterHealthMask& health() const noexcept { return health_; }

  /// The rotor-speed setpoint of a thrust command: clamp, dead band, inverse thrust map.
  [[nodiscard]] double speed_setpoint(int i, double u) const noexcept {
    const double c = std::clamp(u, lower_[i], upper_[i]);
    if (std::abs(c) <= db_[i]) return 0.0;
    return c >= 0.0 ? std::sqrt(c / kp_[i]) : -std::sqrt(-c / km_[i]);
  }
  /// The thrust map T(ω) (healthy).
  [[nodiscard]] double thrust_of_speed(int i, double w) const noexcept {
    return w >= 0.0 ? kp_[i] * w * w : -km_[i] * w * w;
  }

  /// One plant step of length dt with the thrust commands u (N entries): updates the rotor
  /// speeds and the thrusts, returns the wrench B T on the vehicle. No allocation.
  const Vector6& step(const Eigen::Ref<const VectorX>& u, double dt) noexcept {
    for (int i = 0; i < size(); ++i) {
      setpoint_[i] = speed_setpoint(i, u[i]);
      const double a = tau_[i] > 0.0 ? std::exp(-dt / tau_[i]) : 0.0;
      omega_[i] = a * omega_[i] + (1.0 - a) * setpoint_[i];
      const ThrusterHealth& h = health_[i];
      double T = thrust_of_speed(i, omega_[i]);
      switch (h.state) {
        case ThrusterHealth::State::healthy:
          break;
        case ThrusterHealth::State::failed:
          T = 0.0;
          break;
        case ThrusterHealth::State::stuck:
          T = h.stuck_thrust;
          break;
        case ThrusterHealth::State::degraded:
          T *= h.efficiency;
          break;
      }
      thrust_[i] = T;
    }
    wrench_.noalias() = B_ * thrust_;
    return wrench_;
  }

  [[nodiscard]] const VectorT& rotor_speed() const noexcept { return omega_; }
  [[nodiscard]] const VectorT& speed_setpoint() const noexcept { return setpoint_; }
  [[nodiscard]] const VectorT& thrust() const noexcept { return thrust_; }
  [[nodiscard]] const Vector6& wrench() const noexcept { return wrench_; }

 private:
  ThrusterLayout layout_;
  Matrix6T B_;
  ThrusterHealthMask health_;
  VectorT kp_, km_, db_, tau_, lower_, upper_;
  VectorT omega_, setpoint_, thrust_;
  Vector6 wrench_ = Vector6::Zero();
};

/// The BlueROV2 Heavy (vectored 6-DOF frame, 8 Blue Robotics T200), thruster i = ArduSub's
/// motor i, a positive thrust = the T200's forward thrust.
///  - positions: von Benzon, Sørensen, Uth, Ouerghi, Blanke, Pettersen, "An open-source
///    benchmark simulator: control of a BlueROV2 underwater robot", J. Mar. Sci. Eng. 10(12)
///    1898, 2022, doi:10.3390/jmse10121898: horizontal thrusters at (±0.156, ±0.111, 0.085) m,
///    vertical ones at (±0.120, ±0.218, 0) m, body x forward, y starboard, z down;
///  - axes: the horizontal thrusters at ±45° in the x-y plane, the vertical ones along +z, with
///    the signs of ArduSub's VECTORED_6DOF frame factors (ArduPilot libraries/AP_Motors/
///    AP_Motors6DOF.cpp; tests/cpp/test_thrusters.cpp checks B's signs against them): the front
///    horizontal thrusters push backward and outward, the rear ones forward and outward;
///  - limits: T200 at 16 V, 5.1 kgf forward / 4.1 kgf reverse = 50.0 N / 40.2 N (Blue Robotics
///    T200 technical details); time constant 0.02 s (the 63 % rise of von Benzon's third-order
///    thruster model); no dead band (the electronic speed controller's PWM dead band belongs to
///    the hardware adapter).
[[nodiscard]] inline ThrusterLayout bluerov2_heavy_thrusters() {
  const double c = std::sqrt(0.5);
  struct Row {
    const char* name;
    double x, y, z, dx, dy, dz;
  };
  const Row rows[8] = {
      {"front_right_horizontal", 0.156, 0.111, 0.085, -c, c, 0.0},
      {"front_left_horizontal", 0.156, -0.111, 0.085, -c, -c, 0.0},
      {"rear_right_horizontal", -0.156, 0.111, 0.085, c, c, 0.0},
      {"rear_left_horizontal", -0.156, -0.111, 0.085, c, -c, 0.0},
      {"front_right_vertical", 0.120, 0.218, 0.0, 0.0, 0.0, 1.0},
      {"front_left_vertical", 0.120, -0.218, 0.0, 0.0, 0.0, 1.0},
      {"rear_right_vertical", -0.120, 0.218, 0.0, 0.0, 0.0, 1.0},
      {"rear_left_vertical", -0.120, -0.218, 0.0, 0.0, 0.0, 1.0},
  };
  ThrusterLayout L;
  L.name = "bluerov2_heavy";
  for (const Row& r : rows) {
    Thruster t;
    t.name = r.name;
    t.position = Vector3(r.x, r.y, r.z);
    t.axis = Vector3(r.dx, r.dy, r.dz);
    t.max_forward = 5.1 * 9.80665;
    t.max_reverse = 4.1 * 9.80665;
    t.dead_band = 0.0;
    t.time_constant = 0.02;
    L.thrusters.push_back(t);
  }
  return L;
}

/// A named layout: "ideal" (none) or "bluerov2_heavy" (std::invalid_argument otherwise).
[[nodiscard]] inline ThrusterLayout thruster_layout(const std::string& name,
                                                    const std::string& field = "layout") {
  if (name == "ideal") return ThrusterLayout{};
  if (name == "bluerov2_heavy") return bluerov2_heavy_thrusters();
  detail::fail(field, "must be 'ideal' or 'bluerov2_heavy'", "'" + name + "'");
}

}  // namespace uvms
