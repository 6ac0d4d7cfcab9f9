// No heap allocation in the RT cycle (rt/cycle.hpp) run by the fixed-rate loop: on the
// in-process plant (normal cycles, the log a ring shorter than the run), against a fake plant
// that loses states (safe commands, the watchdog) and sends a non-finite one (the safe stop);
// and ClosedLoop::run into a preallocated log; the same with thrusters (the allocator
// and the plant's thruster model in the cycle, the allocator's columns in the log).
//
// The guards are defined in noalloc_test_simulator.cpp (support/alloc_counter.hpp).

// clang-format off
#include "support/alloc_counter.hpp"
// clang-format on

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <limits>
#include <string>

#include "support/fake_plant.hpp"
#include "uvms/model/thrusters.hpp"
#include "uvms/rt/cycle.hpp"
#include "uvms/rt/fixed_rate_loop.hpp"
#include "uvms/rt/plant_interface.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/cycle_log.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/sim/scenario.hpp"
#include "uvms/sim/thruster_loop.hpp"

namespace uvms {
namespace {

using test::expect_no_allocation;

/// The case study with eight thrusters (a test layout), tight limits (saturated: the active
/// set iterates) and a failure told to the allocator at 20 ms (its next stage).
Scenario thruster_scenario() {
  Scenario cs = paper_scenario();
  ThrusterLayout L = bluerov2_heavy_thrusters();
  L.name = "paper_test";
  for (Thruster& t : L.thrusters) {
    t.position = t.position.cwiseProduct(Vector3(10.0, 4.0, 3.0));
    t.max_forward = 450.0;
    t.max_reverse = 360.0;
    t.time_constant = 0.05;
  }
  cs.thrusters.layout = L;
  ThrusterFault f;
  f.thruster = 1;
  f.time = 0.02;
  cs.thrusters.faults = {f};
  return cs;
}

rt::CycleOptions options_of(const Scenario& cs) {
  rt::CycleOptions o;
  o.h0_max = cs.controller.h0_max;
  o.tau_max = cs.controller.tau_max;
  return o;
}

TEST(NoAlloc, RtCycleOnTheInProcessPlant) {
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  rt::SimulatorPlant plant(loop.simulator(), cs.plant_substeps);
  CycleLog log(loop.simulator().model().n_links(), 20);  // 50 cycles: the ring wraps
  rt::MonotonicClock clock;
  rt::RtCycle<rt::MonotonicClock> cycle(loop, plant, log, options_of(cs), clock);
  rt::VirtualClock vclock;
  rt::FixedRateLoop<rt::VirtualClock> fr(vclock, 1000000);
  std::atomic<bool> stop{false};
  rt::LoopStats s;
  expect_no_allocation("RtCycle, in-process plant", [&] {
    s = fr.run(50, stop, [&](const rt::CycleInfo& c) { return cycle(c); });
  });
  EXPECT_EQ(s.cycles, 50);
  EXPECT_EQ(log.recorded(), 50);
  expect_no_allocation("RtCycle::read_final_state", [&] { cycle.read_final_state(50); });
}

TEST(NoAlloc, RtCycleSafeCommandsWatchdogAndSafeStop) {
  const Scenario cs = paper_scenario();
  for (int variant = 0; variant < 3; ++variant) {
    ClosedLoop loop = make_closed_loop(cs);
    test::FakePlant plant(cs.initial, cs.dt, 60);
    rt::CycleOptions o = options_of(cs);
    o.external_plant = true;
    o.watchdog_cycles = 5;
    if (variant == 0) plant.lose_states(10, 13);     // safe commands, then fresh states
    if (variant == 1) plant.lose_states(20, 1000);   // the watchdog
    if (variant == 2) o.inject_nan_command_at = 30;  // the safe stop
    if (variant == 2) plant.lose_states(3, 4);
    CycleLog log(loop.simulator().model().n_links(), 60);
    test::TickClock tick;
    rt::RtCycle<test::TickClock> cycle(loop, plant, log, o, tick);
    rt::VirtualClock vclock;
    rt::FixedRateLoop<rt::VirtualClock> fr(vclock, 1000000);
    std::atomic<bool> stop{false};
    expect_no_allocation("RtCycle, fake plant, variant " + std::to_string(variant), [&] {
      fr.run(60, stop, [&](const rt::CycleInfo& c) { return cycle(c); });
    });
    EXPECT_EQ(cycle.status(), variant == 0   ? rt::RunStatus::Running
                              : variant == 1 ? rt::RunStatus::Watchdog
                                             : rt::RunStatus::Fault)
        << variant;
    EXPECT_GT(cycle.safe_commands(), 0) << variant;
  }
}

TEST(NoAlloc, ClosedLoopRunIntoAPreallocatedLog) {
  const Scenario cs = paper_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  CycleLog log(loop.simulator().model().n_links(), 50);
  expect_no_allocation("ClosedLoop::run", [&] { loop.run(50, log); });
  EXPECT_EQ(log.size(), 50);
}

TEST(NoAlloc, RtCycleWithThrusters) {
  const Scenario cs = thruster_scenario();
  {  // in-process plant: allocation, thruster model, the ring wraps
    ClosedLoop loop = make_closed_loop(cs);
    rt::SimulatorPlant plant(loop.simulator(), cs.plant_substeps, &loop.thrusters());
    CycleLog log(loop.simulator().model().n_links(), 20, 8);
    rt::MonotonicClock clock;
    rt::RtCycle<rt::MonotonicClock> cycle(loop, plant, log, options_of(cs), clock);
    rt::VirtualClock vclock;
    rt::FixedRateLoop<rt::VirtualClock> fr(vclock, 1000000);
    std::atomic<bool> stop{false};
    rt::LoopStats s;
    expect_no_allocation("RtCycle with thrusters, in-process plant", [&] {
      s = fr.run(50, stop, [&](const rt::CycleInfo& c) { return cycle(c); });
    });
    EXPECT_EQ(s.cycles, 50);
    EXPECT_EQ(log.recorded(), 50);
    const auto it =
        log.column<std::int64_t>(static_cast<std::size_t>(cycle_column_index("alloc_iterations")));
    std::int64_t iterations = 0;
    for (const std::int64_t k : it) iterations += k;
    EXPECT_GT(iterations, 0);  // the active set did iterate in the measured cycles
  }
  {  // fake plant: lost states (safe commands, zero thrusts) and a non-finite command
    ClosedLoop loop = make_closed_loop(cs);
    test::FakePlant plant(cs.initial, cs.dt, 60);
    plant.lose_states(10, 13);
    rt::CycleOptions o = options_of(cs);
    o.external_plant = true;
    o.watchdog_cycles = 5;
    o.inject_nan_command_at = 40;
    CycleLog log(loop.simulator().model().n_links(), 60, 8);
    test::TickClock tick;
    rt::RtCycle<test::TickClock> cycle(loop, plant, log, o, tick);
    rt::VirtualClock vclock;
    rt::FixedRateLoop<rt::VirtualClock> fr(vclock, 1000000);
    std::atomic<bool> stop{false};
    expect_no_allocation("RtCycle with thrusters, fake plant", [&] {
      fr.run(60, stop, [&](const rt::CycleInfo& c) { return cycle(c); });
    });
    EXPECT_EQ(cycle.status(), rt::RunStatus::Fault);
    EXPECT_EQ(cycle.safe_commands(), 4);
  }
}

TEST(NoAlloc, ClosedLoopRunWithThrustersIntoAPreallocatedLog) {
  const Scenario cs = thruster_scenario();
  ClosedLoop loop = make_closed_loop(cs);
  CycleLog log(loop.simulator().model().n_links(), 50, 8);
  expect_no_allocation("ClosedLoop::run with thrusters", [&] { loop.run(50, log); });
  EXPECT_EQ(log.size(), 50);
  EXPECT_EQ(log.n_thrusters(), 8);
  expect_no_allocation("ClosedLoop::run with thrusters, log_every 4",
                       [&] { loop.run(50, log, 4); });
  EXPECT_EQ(log.size(), 13);
}

}  // namespace
}  // namespace uvms
