#pragma once
/// @file
/// One cycle of the real-time controller, the body that rt/fixed_rate_loop.hpp runs each period:
///   read the state from the plant → check it (missing: watchdog; non-finite; in-process plant
///   diverged) → control (ClosedLoop::control: faults, reference, IK, Eqs. (10)-(18)) →
///   saturate to h0_max / tau_max → check the command (non-finite) → write it to the plant →
///   log the row (sim/cycle_log.hpp).
/// A failed check sends the safe command (zero wrench and torques) instead; a non-finite state
/// or command, or a diverged in-process plant, is a fault and stops the loop; a missing state
/// sends the safe command and the watchdog stops the loop after `watchdog_cycles` in a row.
/// After a fault the in-process plant is not stepped again (the safe command is what a real
/// plant would hold); an external plant (`external_plant`) still receives it.
/// With thrusters (sim/thruster_loop.hpp) control() also allocates h₀ to the thrusters (timed:
/// the log's allocation_ns) and the command sent is the allocated thrust per thruster, which
/// the allocator keeps within the thrusters' limits (h₀ and τ are still saturated and sent; the
/// plant is pushed by the thrusts through its thruster model); the row carries the allocator's
/// report. The safe command is then zero thrusts, and its row a report of zero thrusts.
/// The cycle allocates nothing, locks nothing, throws nothing, prints nothing; the fault is
/// described (fault_message(), allocating) after the loop.

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

#include "uvms/control/allocation.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/thrusters.hpp"
#include "uvms/rt/fixed_rate_loop.hpp"
#include "uvms/rt/plant_interface.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/cycle_log.hpp"
#include "uvms/types.hpp"

namespace uvms::rt {

/// Where a run stands: running, or what stopped it (Completed and Signal are set by the caller
/// after the loop: the cycle itself only stops on a fault or the watchdog).
enum class RunStatus { Running, Completed, Signal, Fault, Watchdog };

/// Settings of the cycle.
struct CycleOptions {
  Vector6 h0_max = Vector6::Constant(std::numeric_limits<double>::infinity());
  VectorX tau_max;  ///< per joint; empty: no limit
  /// Cycles in a row without a state after which the watchdog stops the loop (≥ 1).
  std::int64_t watchdog_cycles = 1;
  /// The plant is external (write the safe command to it after a fault).
  bool external_plant = false;
  /// Testing: make the state read (q[0]) or the command (h0[0]) NaN at this cycle (-1: never).
  std::int64_t inject_nan_state_at = -1;
  std::int64_t inject_nan_command_at = -1;
};

/// Name and value of the first non-finite field of a state ("q[0] = nan"), or "". Allocates.
inline std::string non_finite_field(const State& x) {
  std::string out;
  auto check = [&out](const auto& v, const char* name) {
    for (Eigen::Index k = 0; k < v.size() && out.empty(); ++k)
      if (!std::isfinite(v(k)))
        out = std::string(name) + "[" + std::to_string(k) +
              "] = " + (std::isnan(v(k)) ? "nan" : (v(k) > 0 ? "inf" : "-inf"));
  };
  check(x.p0_W, "p0_W");
  check(x.Q0, "Q0");
  check(x.nu0, "nu0");
  check(x.q, "q");
  check(x.qdot, "qdot");
  return out;
}

/// The cycle: `operator()(const CycleInfo&)` is the loop body (returns false to stop). Clock
/// (rt/fixed_rate_loop.hpp's concept, now() only) times the controller.
template <typename Clock>
class RtCycle {
 public:
  /// @param loop   the controller half (control()) and, for the in-process plant, its simulator
  /// @param plant  where the state is read and the command written
  /// @param log    the rows (preallocated; one per cycle, a ring when the run is longer)
  RtCycle(ClosedLoop& loop, PlantInterface& plant, CycleLog& log, const CycleOptions& options,
          Clock& clock)
      : loop_(loop),
        plant_(plant),
        log_(log),
        clock_(clock),
        n_(loop.simulator().model().n_links()),
        x_(n_),
        h0_max_(options.h0_max),
        tau_max_(options.tau_max.size() == n_
                     ? options.tau_max
                     : VectorX::Constant(n_, std::numeric_limits<double>::infinity())),
        tau_cmd_(VectorX::Zero(n_)),
        thr_(loop.thrusters().active()),
        thrust_cmd_(VectorT::Zero(thr_ ? loop.thrusters().size() : 0)),
        watchdog_cycles_(options.watchdog_cycles < 1 ? 1 : options.watchdog_cycles),
        external_(options.external_plant),
        nan_state_at_(options.inject_nan_state_at),
        nan_command_at_(options.inject_nan_command_at) {
    safe_report_.thrust = thrust_cmd_;  // zeros; B u = 0, nothing unallocated of h₀ = 0
  }

  /// One cycle (see @file). No allocation, no exception.
  bool operator()(const CycleInfo& c) noexcept {
    CycleTiming tm;
    tm.wakeup_latency_ns = c.latency;
    tm.period_ns = c.period;
    const bool fresh = plant_.read_state(c.cycle, x_, t_);
    if (c.cycle == nan_state_at_) x_.q[0] = std::numeric_limits<double>::quiet_NaN();
    bool go_on = true;
    bool safe = false;
    if (!fresh) {
      tm.flags |= kFlagStateMissing;
      safe = true;
      if (++missing_in_row_ >= watchdog_cycles_ && status_ == RunStatus::Running) {
        stop(RunStatus::Watchdog, c.cycle, "watchdog");
        go_on = false;
      }
    } else {
      missing_in_row_ = 0;
      if (!loop_.simulator().last_status().ok()) {  // the in-process plant diverged
        safe = true;
        go_on = false;
        stop(RunStatus::Fault, c.cycle, "plant diverged");
      } else if (!(x_.p0_W.allFinite() && x_.Q0.allFinite() && x_.nu0.allFinite() &&
                   x_.q.allFinite() && x_.qdot.allFinite())) {
        safe = true;
        go_on = false;
        stop(RunStatus::Fault, c.cycle, "non-finite state");
      }
    }
    if (!safe) {
      const std::int64_t t0 = clock_.now();
      loop_.control(x_, t_, clock_, tm.allocation_ns);
      // the controller's command through the scenario's actuator faults (sim/faults.hpp)
      h0_cmd_ = loop_.h0_command().cwiseMax(-h0_max_).cwiseMin(h0_max_);
      tau_cmd_ = loop_.tau_command().cwiseMax(-tau_max_).cwiseMin(tau_max_);
      if (thr_) thrust_cmd_ = loop_.thrusters().report().thrust;  // same size: no allocation
      tm.controller_ns = clock_.now() - t0;
      if (c.cycle == nan_command_at_) h0_cmd_[0] = std::numeric_limits<double>::quiet_NaN();
      if (!(h0_cmd_.allFinite() && tau_cmd_.allFinite() && thrust_cmd_.allFinite())) {
        safe = true;
        go_on = false;
        stop(RunStatus::Fault, c.cycle, "non-finite command");
      }
    }
    if (safe) {
      h0_cmd_.setZero();
      tau_cmd_.setZero();
      thrust_cmd_.setZero();
      tm.flags |= kFlagSafeCommand;
      ++safe_commands_;
    }
    if (go_on || external_) plant_.write_command(c.cycle, h0_cmd_, tau_cmd_, thrust_cmd_, safe);
    tm.plant_ns = plant_.plant_ns();
    const AllocationReport* report = nullptr;
    if (thr_) report = safe ? &safe_report_ : &loop_.thrusters().report();
    log_.record(CycleRecord{t_, x_, loop_.reference(), loop_.track_end_effector(x_),
                            loop_.inverse_kinematics().desired(), h0_cmd_, tau_cmd_,
                            loop_.controller(), tm, report});
    return go_on;
  }

  [[nodiscard]] RunStatus status() const noexcept { return status_; }
  /// After the loop: Completed or Signal when no fault stopped it.
  void set_status(RunStatus s) noexcept { status_ = s; }
  /// The cycle that faulted or tripped the watchdog (-1: none).
  [[nodiscard]] std::int64_t fault_cycle() const noexcept { return fault_cycle_; }
  /// "non-finite state", "non-finite command", "plant diverged", "watchdog" or "".
  [[nodiscard]] const char* fault_what() const noexcept { return fault_what_; }
  [[nodiscard]] std::int64_t safe_commands() const noexcept { return safe_commands_; }
  [[nodiscard]] std::int64_t missing_in_row() const noexcept { return missing_in_row_; }
  /// The last state read and its time (updated by read_final_state()).
  [[nodiscard]] const State& state() const noexcept { return x_; }
  [[nodiscard]] double time() const noexcept { return t_; }
  [[nodiscard]] const Vector6& h0_command() const noexcept { return h0_cmd_; }
  [[nodiscard]] const VectorX& tau_command() const noexcept { return tau_cmd_; }
  /// The thrust per thruster sent last (empty for the ideal actuator).
  [[nodiscard]] const VectorT& thrust_command() const noexcept { return thrust_cmd_; }

  /// After the loop: read the state after the last command (cycle `cycles`), when no fault
  /// stopped the run. Returns whether a state was read.
  bool read_final_state(std::int64_t cycles) noexcept {
    if (status_ == RunStatus::Fault || status_ == RunStatus::Watchdog) return false;
    double t = t_;
    if (!plant_.read_state(cycles, x_, t)) return false;
    t_ = t;
    return true;
  }

  /// What stopped the run and when, for a person ("" when no fault). Allocates.
  [[nodiscard]] std::string fault_message() const {
    if (status_ != RunStatus::Fault && status_ != RunStatus::Watchdog) return "";
    std::string what = fault_what_;
    if (what == "non-finite state") what += " (" + non_finite_field(x_) + ")";
    if (what == "plant diverged")
      what += " (" + loop_.simulator().last_status().describe() +
              "; the simulator kept its last finite state)";
    if (what == "watchdog")
      what = "watchdog: no state from the plant for " + std::to_string(missing_in_row_) + " cycles";
    std::ostringstream os;
    os << what << " at cycle " << fault_cycle_ << " (t = " << t_
       << " s); safe command sent, loop stopped";
    return os.str();
  }

 private:
  void stop(RunStatus s, std::int64_t cycle, const char* what) noexcept {
    status_ = s;
    fault_cycle_ = cycle;
    fault_what_ = what;  // a literal: the message is built after the loop
  }

  ClosedLoop& loop_;
  PlantInterface& plant_;
  CycleLog& log_;
  Clock& clock_;
  int n_;
  State x_;
  double t_ = 0.0;
  Vector6 h0_max_;
  VectorX tau_max_;
  Vector6 h0_cmd_ = Vector6::Zero();
  VectorX tau_cmd_;
  bool thr_;
  VectorT thrust_cmd_;
  AllocationReport safe_report_;
  std::int64_t watchdog_cycles_;
  bool external_;
  std::int64_t nan_state_at_, nan_command_at_;
  std::int64_t missing_in_row_ = 0;
  std::int64_t safe_commands_ = 0;
  std::int64_t fault_cycle_ = -1;
  const char* fault_what_ = "";
  RunStatus status_ = RunStatus::Running;
};

}  // namespace uvms::rt
