#pragma once
/// @file
/// Test doubles of the RT cycle (rt/cycle.hpp): a plant that integrates nothing and answers a
/// fixed state (with scripted lost states and non-finite values), and a clock that advances a
/// fixed tick at every reading. Neither allocates after construction.

#include <cstdint>
#include <limits>
#include <vector>

#include "uvms/model/chain.hpp"
#include "uvms/model/thrusters.hpp"
#include "uvms/rt/plant_interface.hpp"
#include "uvms/types.hpp"

namespace uvms::test {

/// A plant that holds one state (time = cycle · dt) and remembers what it was sent.
class FakePlant final : public rt::PlantInterface {
 public:
  struct Command {
    std::int64_t cycle = -1;
    Vector6 h0 = Vector6::Zero();
    double tau0 = 0.0;
    VectorT thrust;  ///< empty for the ideal actuator
    bool safe = false;
  };

  FakePlant(const State& x, double dt, std::int64_t max_cycles)
      : x_(x), dt_(dt), commands_(static_cast<std::size_t>(max_cycles)) {}

  /// Cycles [from, to) answer no state (a lost packet).
  void lose_states(std::int64_t from, std::int64_t to) noexcept {
    lost_from_ = from;
    lost_to_ = to;
  }
  /// At cycle k the state read holds `value` in qdot[0].
  void corrupt_state(std::int64_t k, double value) noexcept {
    corrupt_at_ = k;
    corrupt_value_ = value;
  }

  bool read_state(std::int64_t cycle, State& x, double& t) noexcept override {
    ++reads_;
    if (cycle >= lost_from_ && cycle < lost_to_) return false;
    x.p0_W = x_.p0_W;
    x.Q0 = x_.Q0;
    x.nu0 = x_.nu0;
    x.q = x_.q;
    x.qdot = x_.qdot;
    if (cycle == corrupt_at_) x.qdot[0] = corrupt_value_;
    t = static_cast<double>(cycle) * dt_;
    return true;
  }
  bool write_command(std::int64_t cycle, const Vector6& h0, const VectorX& tau,
                     const VectorT& thrust, bool safe) noexcept override {
    if (written_ < commands_.size()) {
      Command& c = commands_[written_++];
      c.cycle = cycle;
      c.h0 = h0;
      c.tau0 = tau.size() > 0 ? tau[0] : 0.0;
      c.thrust = thrust;  // fixed capacity: no allocation
      c.safe = safe;
    }
    return true;
  }
  [[nodiscard]] std::int64_t plant_ns() const noexcept override { return 777; }

  [[nodiscard]] std::size_t written() const noexcept { return written_; }
  [[nodiscard]] const Command& command(std::size_t k) const noexcept { return commands_[k]; }
  [[nodiscard]] std::int64_t reads() const noexcept { return reads_; }

 private:
  State x_;
  double dt_;
  std::vector<Command> commands_;
  std::size_t written_ = 0;
  std::int64_t reads_ = 0;
  std::int64_t lost_from_ = -1, lost_to_ = -1;
  std::int64_t corrupt_at_ = -1;
  double corrupt_value_ = std::numeric_limits<double>::quiet_NaN();
};

/// A clock whose every reading is `tick` ns after the previous one.
struct TickClock {
  std::int64_t t = 0;
  std::int64_t tick = 250;
  std::int64_t now() noexcept { return t += tick; }
};

}  // namespace uvms::test
