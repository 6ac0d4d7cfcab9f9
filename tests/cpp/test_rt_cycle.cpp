// The RT cycle (rt/cycle.hpp) in the fixed-rate loop with a virtual clock: its rows equal
// ClosedLoop::run bit for bit on the in-process plant; against a fake plant, the safe
// stop on a non-finite state or command, the watchdog on lost states, the saturation of the
// command and the timings it logs; with thrusters, the same equality with the allocator's
// report in every row, the thrusts sent to the plant and the safe command's zero thrusts.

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
#include "uvms/sim/thruster_loop.hpp"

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
  b.run(kN, ref);
  ASSERT_EQ(rows.size(), kN);
  ASSERT_EQ(ref.size(), kN);
  for (std::size_t c = 0; c < kCycleColumns.size(); ++c) {
    // timing columns differ by design; a column of width 0 (the thruster columns of an ideal
    // layout) is absent from both logs
    if (kCycleColumns[c].timing || rows.width(c) == 0) continue;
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

// --- with thrusters ------------------------------------------------------------------------

/// The paper's case study with eight vectored thrusters (the BlueROV2 Heavy's geometry scaled
/// ×(10, 4, 3) to the hull; not a real vehicle), limits `lim` [N] (reverse 0.8 lim), lag 0.05 s,
/// and two faults early: thruster 2 fails at 0.1 s (told to the allocator), thruster 5 is
/// degraded to 60 % at 0.15 s (not told).
Scenario thruster_scenario(double lim) {
  Scenario cs = paper_scenario();
  ThrusterLayout L = bluerov2_heavy_thrusters();
  L.name = "paper_test";
  for (Thruster& t : L.thrusters) {
    t.position = t.position.cwiseProduct(Vector3(10.0, 4.0, 3.0));
    t.max_forward = lim;
    t.max_reverse = 0.8 * lim;
    t.time_constant = 0.05;
  }
  cs.thrusters.layout = L;
  ThrusterFault failed;
  failed.thruster = 2;
  failed.time = 0.1;
  ThrusterFault degraded;
  degraded.thruster = 5;
  degraded.time = 0.15;
  degraded.health = ThrusterHealth::degraded(0.6);
  degraded.allocator_informed = false;
  cs.thrusters.faults = {failed, degraded};
  return cs;
}

/// Column c of two logs equal byte for byte (its own type).
bool same_column(const CycleLog& a, const CycleLog& b, std::size_t c) {
  if (kCycleColumns[c].type == LogColumn::kFloat64) {
    const std::vector<double> x = a.column<double>(c), y = b.column<double>(c);
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), sizeof(double) * x.size()) == 0;
  }
  const std::vector<std::int64_t> x = a.column<std::int64_t>(c), y = b.column<std::int64_t>(c);
  return x == y;
}

TEST(RtCycle, WithThrustersInProcessRowsEqualClosedLoopRunCyclesBitForBit) {
  const Scenario cs = thruster_scenario(450.0);  // short in the first second: saturated
  constexpr std::int64_t kN = 400;
  constexpr int kM = 8;
  ClosedLoop a = make_closed_loop(cs);
  rt::SimulatorPlant plant(a.simulator(), cs.plant_substeps, &a.thrusters());
  CycleLog rows(a.simulator().model().n_links(), kN, kM);
  TickClock tick;
  tick.tick = 100;
  rt::RtCycle<TickClock> cycle(a, plant, rows, options_of(cs), tick);
  const rt::LoopStats s = run(cycle, kN);
  ASSERT_EQ(s.cycles, kN);
  ASSERT_EQ(cycle.status(), RunStatus::Running);
  EXPECT_EQ(cycle.thrust_command().size(), kM);

  ClosedLoop b = make_closed_loop(cs);
  CycleLog ref;
  b.run(kN, ref);
  ASSERT_EQ(ref.n_thrusters(), kM);
  ASSERT_EQ(rows.size(), kN);
  ASSERT_EQ(ref.size(), kN);
  int compared = 0;
  for (std::size_t c = 0; c < kCycleColumns.size(); ++c) {
    ASSERT_TRUE(rows.present(c) && ref.present(c)) << kCycleColumns[c].name;
    if (kCycleColumns[c].timing) continue;
    EXPECT_TRUE(same_column(rows, ref, c)) << kCycleColumns[c].name;
    ++compared;
  }
  // the 17 columns of the ideal actuator (the end effector's 4 among them) and 7 of the allocator
  EXPECT_EQ(compared, 24);
  // the plants moved alike (the in-process plant applied the thrusts through its model)
  EXPECT_EQ(a.simulator().state().p0_W, b.simulator().state().p0_W);
  EXPECT_EQ(a.simulator().state().q, b.simulator().state().q);

  // the allocator's columns against their definitions, independently of its report
  const Matrix6T B = allocation_matrix(cs.thrusters.layout);  // healthy columns
  const std::vector<double> u = rows.column<double>(col("thrust"));
  const std::vector<double> ach = rows.column<double>(col("h0_achieved"));
  const std::vector<double> una = rows.column<double>(col("h0_unallocated"));
  const std::vector<double> h0 = rows.column<double>(col("h0"));
  const auto tl = rows.column<std::int64_t>(col("thrusters_limited"));
  const auto dl = rows.column<std::int64_t>(col("dofs_limited"));
  const auto it = rows.column<std::int64_t>(col("alloc_iterations"));
  const auto conv = rows.column<std::int64_t>(col("alloc_converged"));
  const auto ans = rows.column<std::int64_t>(col("allocation_ns"));
  const auto ctrl = rows.column<std::int64_t>(col("controller_ns"));
  int limited_rows = 0, iterated_rows = 0;
  for (std::int64_t k = 0; k < kN; ++k) {
    const auto K = static_cast<std::size_t>(k);
    Eigen::Map<const Eigen::Matrix<double, kM, 1>> uk(u.data() + kM * K);
    Vector6 Bu = B * uk;
    for (int i = 0; i < kM; ++i) {
      const double lo = -0.8 * 450.0, hi = 450.0;
      const bool failed = i == 2 && rows.at(col("t"), k) >= 0.1;
      if (failed) {
        EXPECT_EQ(uk[i], 0.0) << k;  // the allocator knows: bounds [0, 0]
      } else {
        EXPECT_GE(uk[i], lo - 1e-9) << k << " " << i;
        EXPECT_LE(uk[i], hi + 1e-9) << k << " " << i;
        const bool at_bound = std::abs(uk[i] - lo) < 1e-6 || std::abs(uk[i] - hi) < 1e-6;
        EXPECT_EQ(((tl[K] >> i) & 1) != 0, at_bound) << k << " " << i << " " << uk[i];
      }
    }
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(ach[6 * K + j], Bu[j], 1e-9 * (1.0 + std::abs(Bu[j]))) << k << " " << j;
      // h0_unallocated = h0 − B u, h0 the command allocated (the RT's saturation changes
      // nothing here: the controller saturates to the same h0_max)
      EXPECT_NEAR(una[6 * K + j], h0[6 * K + j] - Bu[j], 1e-9 * (1.0 + std::abs(h0[6 * K + j])))
          << k << " " << j;
    }
    EXPECT_GE(it[K], 0);
    EXPECT_TRUE(conv[K] == 0 || conv[K] == 1) << k;
    if (it[K] < b.thrusters().allocator().max_iterations()) {
      EXPECT_EQ(conv[K], 1) << k;
    }
    limited_rows += dl[K] != 0 ? 1 : 0;
    iterated_rows += it[K] > 0 ? 1 : 0;
    // the allocation is timed inside the controller: one tick of the clock, of three
    EXPECT_EQ(ans[K], 100) << k;
    EXPECT_EQ(ctrl[K], 300) << k;
  }
  EXPECT_GT(limited_rows, 0);  // the run was saturated: the report says so in its rows
  EXPECT_GT(iterated_rows, 0);
  // the ideal actuator's log of the same cycle code has no allocator columns
  ClosedLoop ideal = make_closed_loop(paper_scenario());
  CycleLog ideal_rows;
  ideal.run(3, ideal_rows);
  EXPECT_EQ(ideal_rows.n_thrusters(), 0);
  EXPECT_FALSE(ideal_rows.present(col("thrust")));
  EXPECT_FALSE(ideal_rows.present(col("allocation_ns")));
}

TEST(RtCycle, WithThrustersTheThrustsGoToThePlantAndTheSafeCommandIsZeroThrust) {
  const Scenario cs = thruster_scenario(450.0);
  ClosedLoop loop = make_closed_loop(cs);
  FakePlant plant(cs.initial, cs.dt, 20);
  plant.lose_states(4, 6);
  CycleOptions o = options_of(cs);
  o.watchdog_cycles = 5;
  o.external_plant = true;
  CycleLog rows(loop.simulator().model().n_links(), 20, 8);
  TickClock tick;
  rt::RtCycle<TickClock> cycle(loop, plant, rows, o, tick);
  run(cycle, 20);
  ASSERT_EQ(cycle.status(), RunStatus::Running);
  ASSERT_EQ(plant.written(), 20u);
  const std::vector<double> u = rows.column<double>(col("thrust"));
  const auto it = rows.column<std::int64_t>(col("alloc_iterations"));
  const auto ans = rows.column<std::int64_t>(col("allocation_ns"));
  for (std::size_t k = 0; k < 20; ++k) {
    const FakePlant::Command& c = plant.command(k);
    ASSERT_EQ(c.thrust.size(), 8) << k;
    const bool safe = k == 4 || k == 5;
    EXPECT_EQ(c.safe, safe) << k;
    for (int i = 0; i < 8; ++i) EXPECT_EQ(c.thrust[i], u[8 * k + static_cast<std::size_t>(i)]);
    if (safe) {
      EXPECT_EQ(c.thrust.cwiseAbs().maxCoeff(), 0.0) << k;
      EXPECT_EQ(rows.at(col("h0_achieved"), static_cast<std::int64_t>(k), 2), 0.0);
      EXPECT_EQ(it[k], 0);
      EXPECT_EQ(ans[k], 0);  // no allocation in a safe cycle
    } else {
      EXPECT_GT(c.thrust.cwiseAbs().maxCoeff(), 0.0) << k;
      EXPECT_EQ(ans[k], 250) << k;
    }
  }
  // a non-finite command stops the loop with zero thrusts sent
  ClosedLoop loop2 = make_closed_loop(cs);
  FakePlant plant2(cs.initial, cs.dt, 20);
  o.inject_nan_command_at = 3;
  CycleLog rows2(loop2.simulator().model().n_links(), 20, 8);
  rt::RtCycle<TickClock> cycle2(loop2, plant2, rows2, o, tick);
  run(cycle2, 20);
  EXPECT_EQ(cycle2.status(), RunStatus::Fault);
  ASSERT_EQ(plant2.written(), 4u);
  EXPECT_TRUE(plant2.command(3).safe);
  EXPECT_EQ(plant2.command(3).thrust.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(plant2.command(2).thrust.cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace uvms::rt_cycle_test
