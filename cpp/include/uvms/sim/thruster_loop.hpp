#pragma once
/// @file
/// Thrusters in the closed loop of sim/closed_loop.hpp: the controller's h₀ (Eq. (18)) is
/// allocated to the vehicle's thrusters every control period (control/allocation.hpp), the
/// plant's thruster model turns the thrust commands into the wrench on the vehicle
/// (model/thrusters.hpp), and thruster faults happen at given times, either told to the
/// allocator ("reconfigured": it re-solves with the new bounds and columns) or not ("unknown":
/// only the plant changes).
///
/// The allocator of every stage of the fault schedule is built at construction, so a fault
/// costs nothing in the loop (the index of the active allocator changes). The layout `ideal`
/// (no thrusters) turns all of this off: h₀ goes to the plant as it is.

#include <algorithm>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "uvms/control/allocation.hpp"
#include "uvms/detail/validate.hpp"
#include "uvms/fields.hpp"
#include "uvms/model/thrusters.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// One thruster fault of a run.
struct ThrusterFault {
  int thruster = 0;   ///< index 0..N−1
  double time = 0.0;  ///< from then on [s]
  ThrusterHealth health = ThrusterHealth::failed();
  bool allocator_informed = true;  ///< true: reconfigured; false: unknown to the allocator
};

/// The fields of a ThrusterFault (uvms/fields.hpp). In a scenario file the health's fields
/// (state, stuck_thrust?, efficiency?) sit in the fault's own entry (io/scenario_reader.hpp).
constexpr auto fields(Tag<ThrusterFault>) {
  using F = ThrusterFault;
  return std::make_tuple(
      field("thruster", &F::thruster, "index 0..N-1").range(0, kMaxThrusters - 1),
      field("time", &F::time, "from then on [s]"),
      field("health", &F::health, "the thruster's health from then on").optional().custom(),
      field("allocator_informed", &F::allocator_informed,
            "true: the allocator is reconfigured; false: it is not told")
          .defaulted());
}

/// The thrusters of a run, as plain data (the scenario file's `thrusters:` section).
struct ThrusterConfig {
  ThrusterLayout layout;      ///< `ideal` (default): no thrusters, h₀ applied as it is
  AllocatorConfig allocator;  ///< options of the allocator
  /// The allocator's limited degrees of freedom count as a saturation of those components of
  /// the controller's h₀: the vehicle's update law (16) is then frozen or slowed on the rows of
  /// its regressor of those degrees of freedom, as ControllerConfig says
  /// (freeze_adaptation_when_saturated, adaptation_scale_when_saturated;
  /// AdaptiveController::adapt).
  bool adaptation_follows_allocation = true;
  std::vector<ThrusterFault> faults;  ///< in any order

  [[nodiscard]] bool active() const noexcept { return !layout.ideal(); }

  /// Throws std::invalid_argument naming thrusters.<field> and the value.
  void validate() const {
    try {
      layout.validate();
      if (!active()) {
        if (!faults.empty())
          detail::fail("faults", "need a layout with thrusters", std::to_string(faults.size()));
        return;
      }
      allocator.validate(layout.size());
      for (std::size_t k = 0; k < faults.size(); ++k) {
        const ThrusterFault& f = faults[k];
        const std::string p = "faults[" + std::to_string(k) + "]";
        if (f.thruster < 0 || f.thruster >= layout.size())
          detail::fail(p + ".thruster", "must be in 0.." + std::to_string(layout.size() - 1),
                       std::to_string(f.thruster));
        detail::require_nonnegative(p + ".time", f.time);
        ThrusterHealthMask h(layout.size());
        h[f.thruster] = f.health;
        try {
          validate_health(layout, h);
        } catch (const std::invalid_argument& e) {
          const std::string msg = e.what();
          const std::string pre = "health[" + std::to_string(f.thruster) + "]";
          throw std::invalid_argument(p + ".health" + msg.substr(pre.size()));
        }
      }
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("thrusters.") + e.what());
    }
  }
};

/// The fields of a ThrusterConfig (uvms/fields.hpp): the layout is a name or a table, the
/// faults' entries hold their health's fields (both read and written by io/).
constexpr auto fields(Tag<ThrusterConfig>) {
  using C = ThrusterConfig;
  return std::make_tuple(
      field("layout", &C::layout, "a named layout (ideal, bluerov2_heavy) or {name, thrusters}")
          .custom(),
      field("allocator", &C::allocator, "options of the allocator").optional(),
      field("adaptation_follows_allocation", &C::adaptation_follows_allocation,
            "limited DOFs count as saturation for Eq. (16)")
          .optional(),
      field("faults", &C::faults, "thruster faults, in any order").optional().custom());
}

/// The allocator stages and the plant's thrusters of a run.
class ThrusterLoop {
 public:
  ThrusterLoop() = default;
  explicit ThrusterLoop(const ThrusterConfig& config) : cfg_(config) {
    cfg_.validate();
    if (!cfg_.active()) return;
    std::stable_sort(
        cfg_.faults.begin(), cfg_.faults.end(),
        [](const ThrusterFault& a, const ThrusterFault& b) { return a.time < b.time; });
    bank_ = ThrusterBank(cfg_.layout);
    ThrusterHealthMask h(cfg_.layout.size());
    stages_.emplace_back(cfg_.layout, cfg_.allocator);
    for (const ThrusterFault& f : cfg_.faults) {
      if (!f.allocator_informed) continue;
      h[f.thruster] = f.health;
      stages_.push_back(stages_.back());
      stages_.back().set_health(h);
    }
    analysis_ = analyse_layout(cfg_.layout, h);  // after every informed fault
    command_.setZero(cfg_.layout.size());
    reset();
  }

  [[nodiscard]] bool active() const noexcept { return cfg_.active(); }
  [[nodiscard]] const ThrusterConfig& config() const noexcept { return cfg_; }
  [[nodiscard]] int size() const noexcept { return cfg_.layout.size(); }

  /// Back to the start: healthy plant, first allocator stage, rotors at rest.
  void reset() noexcept {
    if (!active()) return;
    next_fault_ = 0;
    stage_ = 0;
    for (Allocator& a : stages_) a.reset();
    for (int i = 0; i < size(); ++i) bank_.set_health(i, ThrusterHealth{});
    bank_.reset();
    command_.setZero();
  }

  /// The faults due at time t: the plant's thrusters change; an informed fault moves the
  /// allocator to its next stage. No allocation.
  void events(double t) noexcept {
    while (next_fault_ < cfg_.faults.size() && cfg_.faults[next_fault_].time <= t) {
      const ThrusterFault& f = cfg_.faults[next_fault_++];
      bank_.set_health(f.thruster, f.health);
      if (f.allocator_informed) ++stage_;
    }
  }

  /// Allocate h₀ with the current stage; the thrust commands are held for the plant steps.
  const AllocationReport& allocate(const Vector6& h0) noexcept {
    const AllocationReport& r = stages_[stage_].allocate(h0);
    command_ = r.thrust;
    return r;
  }

  /// One plant step: the thruster model with the held commands; returns the wrench B T.
  const Vector6& plant_step(double dt) noexcept { return bank_.step(command_, dt); }
  /// One plant step with the thrust commands u (size() entries) received by the plant, e.g. by
  /// the RT executable's in-process plant; returns the wrench B T. No allocation.
  const Vector6& plant_step(const Eigen::Ref<const VectorX>& u, double dt) noexcept {
    return bank_.step(u, dt);
  }

  [[nodiscard]] const Allocator& allocator() const noexcept { return stages_[stage_]; }
  [[nodiscard]] const AllocationReport& report() const noexcept { return stages_[stage_].report(); }
  [[nodiscard]] const ThrusterBank& plant() const noexcept { return bank_; }
  /// Rank and capacity after every fault told to the allocator (the last stage).
  [[nodiscard]] const LayoutAnalysis& analysis() const noexcept { return analysis_; }

 private:
  ThrusterConfig cfg_;
  std::vector<Allocator> stages_;
  ThrusterBank bank_;
  VectorX command_;
  LayoutAnalysis analysis_;
  std::size_t next_fault_ = 0;
  std::size_t stage_ = 0;
};

}  // namespace uvms
