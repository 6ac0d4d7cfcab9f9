// The RT cycle (rt/cycle.hpp) in the fixed-rate loop with a virtual clock: its rows equal
// ClosedLoop::run_cycles bit for bit on the in-process plant; against a fake plant, the safe
// stop on a non-finite state or command, the watchdog on lost states, the saturation of the
// command and the timings it logs.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "support/fake_plant.hpp"
#include "uvms/rt/cycle.hpp"
#include "uvms/rt/fixed_rate_loop.hpp"
#include "uvms/rt/plant_interface.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/cycle_log.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/sim/scenario.hpp"

namespace uvms::rt_cycle_test {
namespace {

using rt::CycleOptions;
using rt::RunStatus;
using test::FakePlant;
using test::TickClock;

constexpr std::int64_t kPeriod = 1000000;  // 1 ms, the case study's

std::size_t col(const char* name) { return static_cast<std::size_t>(cycle_column_index(name)); }

/// A run of n cycles of `cycle` in the fixed-rate loop on virtual time.
template <typename Cycle>
rt::LoopStats run(Cycle& cycle, std::int64_t n) {
  rt::VirtualClock clock;
  rt::FixedRateLoop<rt::VirtualClock> loop(clock, kPeriod);
  std::atomic<bool> stop{false};
  return loop.run(n, stop, [&cycle](const rt::CycleInfo& c) { return cycle(c); });
}

CycleOptions options_of(const Scenario& cs) {
  CycleOptions o;
  o.h0_max = cs.controller.h0_max;
  o.tau_max = cs.controller.tau_max;
  return o;
}

TEST(RtCycle, InProcessRowsEqualClosedLoopRunCyclesBitForBit) {
  const Scenario cs = paper_scenario();
  constexpr std::int64_t kN = 300;
  ClosedLoop a = make_closed_loop(cs);
  rt::SimulatorPlant plant(a.simulator(), cs.plant_substeps);
  CycleLog rows(a.simulator().model().n_links(), kN);
  TickClock tick;
  rt::RtCycle<TickClock> cycle(a, plant, rows, options_of(cs), tick);
  const rt::LoopStats s = run(cycle, kN);
  EXPECT_EQ(s.cycles, kN);
  EXPECT_EQ(cycle.status(), RunStatus::Running);
  EXPECT_EQ(cycle.safe_commands(), 0);

  ClosedLoop b = make_closed_loop(cs);
  CycleLog ref;
  b.run_cycles(kN, ref);
  ASSERT_EQ(rows.size(), kN);
  ASSERT_EQ(ref.size(), kN);
  for (std::size_t c = 0; c < kCycleColumns.size(); ++c) {
    if (kCycleColumns[c].timing) continue;
    const std::vector<double> x = rows.column<double>(c), y = ref.column<double>(c);
    ASSERT_EQ(x.size(), y.size());
    EXPECT_EQ(std::memcmp(x.data(), y.data(), sizeof(double) * x.size()), 0)
        << kCycleColumns[c].name;
  }
  // row k is what cycle k read: the initial state first, at t = 0, then one period apart
  const int n = a.simulator().model().n_links();
  for (int j = 0; j < n; ++j) EXPECT_EQ(rows.at(col("q"), 0, j), cs.initial.q[j]);
  EXPECT_EQ(rows.at(col("t"), 0), 0.0);
  for (std::int64_t k = 1; k < kN; ++k)
    EXPECT_NEAR(rows.at(col("t"), k) - rows.at(col("t"), k - 1), cs.dt, 1e-12) << k;
  // the plant state after the last period is the next read: equal to the simulator's
  EXPECT_TRUE(cycle.read_final_state(kN));
  EXPECT_EQ(cycle.state().q, b.simulator().state().q);
  EXPECT_EQ(cycle.time(), b.time());
}

TEST(RtCycle, LogsTheControllerTimeAndTheLoopsTimings) {
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  FakePlant plant(cs.initial, cs.dt, 20);
  CycleLog rows(loop.simulator().model().n_links(), 20);
  TickClock tick;
  tick.tick = 321;
  rt::RtCycle<TickClock> cycle(loop, plant, rows, options_of(cs), tick);
  run(cycle, 20);
  const auto ctrl = rows.column<std::int64_t>(col("controller_ns"));
  const auto plant_ns = rows.column<std::int64_t>(col("plant_ns"));
  const auto period = rows.column<std::int64_t>(col("period_ns"));
  const auto latency = rows.column<std::int64_t>(col("wakeup_latency_ns"));
  const auto flags = rows.column<std::int64_t>(col("flags"));
  for (std::size_t k = 0; k < 20; ++k) {
    EXPECT_EQ(ctrl[k], 321) << k;  // two readings around the controller, one tick apart
    EXPECT_EQ(plant_ns[k], 777) << k;
    EXPECT_EQ(period[k], k == 0 ? 0 : kPeriod) << k;  // virtual time: on the grid
    EXPECT_EQ(latency[k], 0) << k;
    EXPECT_EQ(flags[k], 0) << k;
  }
  EXPECT_EQ(plant.written(), 20u);
}

TEST(RtCycle, SaturatesTheCommandToTheLimits) {
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  State x = cs.initial;
  x.p0_W += Vector3(0.5, -0.3, 0.2);  // far from the reference: large commands
  FakePlant plant(x, cs.dt, 10);
  const int n = loop.simulator().model().n_links();
  CycleLog rows(n, 10);
  CycleOptions o;
  o.h0_max = Vector6::Constant(1e-3);
  o.tau_max = VectorX::Constant(n, 2e-3);
  TickClock tick;
  rt::RtCycle<TickClock> cycle(loop, plant, rows, o, tick);
  run(cycle, 10);
  bool hit = false;
  for (std::size_t k = 0; k < plant.written(); ++k) {
    const FakePlant::Command& c = plant.command(k);
    EXPECT_LE(c.h0.cwiseAbs().maxCoeff(), 1e-3) << k;
    EXPECT_LE(std::abs(c.tau0), 2e-3) << k;
    hit = hit || c.h0.cwiseAbs().maxCoeff() == 1e-3;
  }
  EXPECT_TRUE(hit) << "the test's commands should reach the limit";
  // the logged command is the one sent, the unsaturated one is the controller's
  EXPECT_EQ(rows.at(col("h0"), 9, 0), plant.command(9).h0[0]);
  EXPECT_EQ(cycle.h0_command(), plant.command(9).h0);
  EXPECT_GT(loop.h0_command().cwiseAbs().maxCoeff(), 1e-3);
}

/// A run of up to 100 cycles against the fake plant (go(options) returns how it ended).
struct FakeRun {
  Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  FakePlant plant{cs.initial, cs.dt, 100};
  CycleLog rows{loop.simulator().model().n_links(), 100};
  TickClock tick;
  rt::LoopStats stats;

  RunStatus go(const CycleOptions& o) {
    cycle_ = std::make_unique<rt::RtCycle<TickClock>>(loop, plant, rows, o, tick);
    stats = run(*cycle_, 100);
    return cycle_->status();
  }
  rt::RtCycle<TickClock>& cycle() { return *cycle_; }
  std::int64_t flags(std::int64_t k) const {
    return rows.column<std::int64_t>(col("flags"))[static_cast<std::size_t>(k)];
  }

 private:
  std::unique_ptr<rt::RtCycle<TickClock>> cycle_;
};

TEST(RtCycle, NonFiniteStateSendsTheSafeCommandAndStops) {
  FakeRun r;
  r.plant.corrupt_state(5, std::numeric_limits<double>::infinity());
  CycleOptions o = options_of(r.cs);
  o.external_plant = true;
  EXPECT_EQ(r.go(o), RunStatus::Fault);
  EXPECT_EQ(r.stats.cycles, 6);
  EXPECT_TRUE(r.stats.stopped_by_body);
  EXPECT_EQ(r.cycle().fault_cycle(), 5);
  EXPECT_STREQ(r.cycle().fault_what(), "non-finite state");
  EXPECT_EQ(r.cycle().fault_message(),
            "non-finite state (qdot[0] = inf) at cycle 5 (t = 0.005 s); safe command sent, loop "
            "stopped");
  ASSERT_EQ(r.plant.written(), 6u);  // the external plant gets the safe command
  const FakePlant::Command& last = r.plant.command(5);
  EXPECT_TRUE(last.safe);
  EXPECT_EQ(last.h0, Vector6::Zero());
  EXPECT_EQ(last.tau0, 0.0);
  for (std::size_t k = 0; k < 5; ++k) EXPECT_FALSE(r.plant.command(k).safe) << k;
  ASSERT_EQ(r.rows.size(), 6);
  EXPECT_EQ(r.flags(5), kFlagSafeCommand);
  EXPECT_EQ(r.rows.at(col("h0"), 5, 0), 0.0);
  EXPECT_EQ(r.cycle().safe_commands(), 1);
  EXPECT_FALSE(r.cycle().read_final_state(6));  // after a fault: no final state
}

TEST(RtCycle, AfterAFaultTheInProcessPlantIsNotSteppedAgain) {
  FakeRun r;
  r.plant.corrupt_state(3, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(r.go(options_of(r.cs)), RunStatus::Fault);  // not external
  EXPECT_EQ(r.plant.written(), 3u);
  EXPECT_NE(r.cycle().fault_message().find("(qdot[0] = nan) at cycle 3"), std::string::npos);
}

TEST(RtCycle, NonFiniteCommandSendsTheSafeCommandAndStops) {
  FakeRun r;
  CycleOptions o = options_of(r.cs);
  o.external_plant = true;
  o.inject_nan_command_at = 7;
  EXPECT_EQ(r.go(o), RunStatus::Fault);
  EXPECT_EQ(r.stats.cycles, 8);
  EXPECT_STREQ(r.cycle().fault_what(), "non-finite command");
  EXPECT_EQ(r.cycle().fault_message(),
            "non-finite command at cycle 7 (t = 0.007 s); safe command sent, loop stopped");
  ASSERT_EQ(r.plant.written(), 8u);
  EXPECT_TRUE(r.plant.command(7).safe);
  EXPECT_EQ(r.plant.command(7).h0, Vector6::Zero());  // never the NaN
  EXPECT_EQ(r.flags(7), kFlagSafeCommand);
}

TEST(RtCycle, InjectedNonFiniteStateIsCaught) {
  FakeRun r;
  CycleOptions o = options_of(r.cs);
  o.inject_nan_state_at = 2;
  EXPECT_EQ(r.go(o), RunStatus::Fault);
  EXPECT_EQ(r.cycle().fault_cycle(), 2);
  EXPECT_NE(r.cycle().fault_message().find("non-finite state (q[0] = nan)"), std::string::npos);
}

TEST(RtCycle, WatchdogStopsAfterLostStatesInARow) {
  FakeRun r;
  r.plant.lose_states(10, 1000);
  CycleOptions o = options_of(r.cs);
  o.watchdog_cycles = 3;
  o.external_plant = true;
  EXPECT_EQ(r.go(o), RunStatus::Watchdog);
  EXPECT_EQ(r.stats.cycles, 13);
  EXPECT_EQ(r.cycle().fault_cycle(), 12);
  EXPECT_EQ(r.cycle().missing_in_row(), 3);
  EXPECT_EQ(r.cycle().safe_commands(), 3);
  // t is the last state's (cycle 9)
  EXPECT_EQ(r.cycle().fault_message(),
            "watchdog: no state from the plant for 3 cycles at cycle 12 (t = 0.009 s); safe "
            "command sent, loop stopped");
  for (std::int64_t k = 10; k < 13; ++k) {
    EXPECT_EQ(r.flags(k), kFlagSafeCommand | kFlagStateMissing) << k;
    EXPECT_TRUE(r.plant.command(static_cast<std::size_t>(k)).safe) << k;
  }
  EXPECT_EQ(r.flags(9), 0);
}

TEST(RtCycle, AFreshStateResetsTheWatchdog) {
  FakeRun r;
  r.plant.lose_states(4, 6);  // two lost, then fresh again
  CycleOptions o = options_of(r.cs);
  o.watchdog_cycles = 3;
  EXPECT_EQ(r.go(o), RunStatus::Running);  // the loop ran to its end
  EXPECT_EQ(r.stats.cycles, 100);
  EXPECT_EQ(r.cycle().safe_commands(), 2);
  EXPECT_EQ(r.cycle().fault_message(), "");
  EXPECT_EQ(r.flags(4), kFlagSafeCommand | kFlagStateMissing);
  EXPECT_EQ(r.flags(6), 0);
  EXPECT_EQ(r.plant.written(), 100u);  // the safe command went to the (in-process) plant too
  EXPECT_TRUE(r.plant.command(5).safe);
}

TEST(RtCycle, ALongRunKeepsTheLastRowsInOrder) {
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  FakePlant plant(cs.initial, cs.dt, 50);
  CycleLog rows(loop.simulator().model().n_links(), 7);  // a ring of 7 rows
  TickClock tick;
  rt::RtCycle<TickClock> cycle(loop, plant, rows, options_of(cs), tick);
  run(cycle, 50);
  EXPECT_EQ(rows.recorded(), 50);
  ASSERT_EQ(rows.size(), 7);
  const std::vector<double> t = rows.column<double>(col("t"));
  for (std::size_t k = 0; k < 7; ++k)
    EXPECT_DOUBLE_EQ(t[k], static_cast<double>(43 + k) * cs.dt) << k;
}

TEST(RtCycle, ADivergedInProcessPlantStopsTheLoop) {
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  rt::SimulatorPlant plant(loop.simulator(), cs.plant_substeps);
  Vector6 bad = Vector6::Zero();
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  const VectorX tau = VectorX::Zero(loop.simulator().model().n_links());
  ASSERT_FALSE(loop.simulator().step(bad, tau).ok());  // the plant refused a step
  CycleLog rows(loop.simulator().model().n_links(), 10);
  TickClock tick;
  rt::RtCycle<TickClock> cycle(loop, plant, rows, options_of(cs), tick);
  const rt::LoopStats s = run(cycle, 10);
  EXPECT_EQ(cycle.status(), RunStatus::Fault);
  EXPECT_EQ(s.cycles, 1);
  EXPECT_STREQ(cycle.fault_what(), "plant diverged");
  const std::string m = cycle.fault_message();
  EXPECT_EQ(m.rfind("plant diverged (", 0), 0u) << m;
  EXPECT_NE(m.find("; the simulator kept its last finite state) at cycle 0"), std::string::npos)
      << m;
  EXPECT_EQ(rows.size(), 1);
  EXPECT_EQ(rows.column<std::int64_t>(col("flags"))[0], kFlagSafeCommand);
}

TEST(RtCycle, NonFiniteFieldNamesTheFirstOne) {
  State x(2);
  EXPECT_EQ(rt::non_finite_field(x), "");
  x.qdot[1] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(rt::non_finite_field(x), "qdot[1] = -inf");
  x.Q0[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(rt::non_finite_field(x), "Q0[2] = nan");
}

}  // namespace
}  // namespace uvms::rt_cycle_test
