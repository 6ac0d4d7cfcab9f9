// The fixed-rate scheduler (rt/fixed_rate_loop.hpp) driven by a fake clock: absolute deadlines
// on the period grid, overruns counted and realigned to the grid, the stop flag honoured, and
// the early wake-up with a spin window (sleep to deadline − spin, warm(), busy-wait).

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <vector>

#include "uvms/rt/fixed_rate_loop.hpp"

namespace fixed_rate_loop_test {
namespace {

using uvms::rt::CycleInfo;
using uvms::rt::FixedRateLoop;

/// A clock the test advances: sleep_until() records the deadline and jumps to it (plus an
/// optional wake-up latency); spin_until() records its target and jumps to it when it is
/// ahead (a busy-wait adds no latency); the body "computes" by advancing `t`.
struct FakeClock {
  std::int64_t t = 1000;  // arbitrary start
  std::int64_t latency = 0;
  std::vector<std::int64_t> sleeps;
  std::vector<std::int64_t> spins;
  [[nodiscard]] std::int64_t now() const noexcept { return t; }
  void sleep_until(std::int64_t d) noexcept {
    sleeps.push_back(d);
    if (d > t) t = d;
    t += latency;
  }
  void spin_until(std::int64_t d) noexcept {
    spins.push_back(d);
    if (d > t) t = d;
  }
};

constexpr std::int64_t kPeriod = 1000000;  // 1 ms

TEST(FixedRateLoop, DeadlinesAreOnThePeriodGrid) {
  FakeClock clock;
  clock.latency = 1234;  // late wake-ups do not shift the grid (absolute deadlines)
  const std::int64_t t0 = clock.t;
  FixedRateLoop<FakeClock> loop(clock, kPeriod);
  std::atomic<bool> stop{false};
  std::vector<CycleInfo> seen;
  const auto stats = loop.run(10, stop, [&](const CycleInfo& c) {
    seen.push_back(c);
    clock.t += 100000;  // 10 % of the period
    return true;
  });
  EXPECT_EQ(stats.cycles, 10);
  EXPECT_EQ(stats.overruns, 0);
  ASSERT_EQ(clock.sleeps.size(), 9u);  // no sleep after the last cycle
  for (std::size_t k = 0; k < clock.sleeps.size(); ++k)
    EXPECT_EQ(clock.sleeps[k], t0 + static_cast<std::int64_t>(k + 1) * kPeriod);
  for (std::size_t k = 0; k < seen.size(); ++k) {
    EXPECT_EQ(seen[k].cycle, static_cast<std::int64_t>(k));
    EXPECT_EQ(seen[k].deadline, t0 + static_cast<std::int64_t>(k) * kPeriod);
    if (k > 0) {
      EXPECT_EQ(seen[k].latency, 1234);
    }
    if (k > 1) {
      EXPECT_EQ(seen[k].period, kPeriod);  // wake-to-wake (cycle 0 woke on time)
    }
  }
}

TEST(FixedRateLoop, OverrunsAreCountedAndRealignToTheGrid) {
  FakeClock clock;
  const std::int64_t t0 = clock.t;
  FixedRateLoop<FakeClock> loop(clock, kPeriod);
  std::atomic<bool> stop{false};
  std::vector<std::int64_t> deadlines;
  const auto stats = loop.run(6, stop, [&](const CycleInfo& c) {
    deadlines.push_back(c.deadline);
    // cycle 2 takes 2.5 periods: the deadlines t0+3P and t0+4P are missed
    clock.t += c.cycle == 2 ? 5 * kPeriod / 2 : kPeriod / 10;
    return true;
  });
  EXPECT_EQ(stats.cycles, 6);
  EXPECT_EQ(stats.overruns, 2);
  // cycle 2 started at 2P and ended at 4.5P: the next one runs at 5P, on the grid
  const std::vector<std::int64_t> expected{
      t0, t0 + kPeriod, t0 + 2 * kPeriod, t0 + 5 * kPeriod, t0 + 6 * kPeriod, t0 + 7 * kPeriod};
  EXPECT_EQ(deadlines, expected);
  for (const std::int64_t s : clock.sleeps) EXPECT_EQ((s - t0) % kPeriod, 0);
}

TEST(FixedRateLoop, OverrunOfExactlyOnePeriodEndingOnAGridPoint) {
  FakeClock clock;
  const std::int64_t t0 = clock.t;
  FixedRateLoop<FakeClock> loop(clock, kPeriod);
  std::atomic<bool> stop{false};
  std::vector<std::int64_t> deadlines;
  const auto stats = loop.run(3, stop, [&](const CycleInfo& c) {
    deadlines.push_back(c.deadline);
    clock.t += c.cycle == 0 ? kPeriod + 1 : 10;  // one nanosecond late
    return true;
  });
  EXPECT_EQ(stats.overruns, 1);
  EXPECT_EQ(deadlines[1], t0 + 2 * kPeriod);
}

TEST(FixedRateLoop, StopFlagIsHonoured) {
  FakeClock clock;
  FixedRateLoop<FakeClock> loop(clock, kPeriod);
  std::atomic<bool> stop{false};
  const auto stats = loop.run(1000, stop, [&](const CycleInfo& c) {
    if (c.cycle == 5) stop.store(true);  // as the SIGINT handler does
    return true;
  });
  EXPECT_EQ(stats.cycles, 6);
  EXPECT_TRUE(stats.stopped_by_flag);
  EXPECT_FALSE(stats.stopped_by_body);

  std::atomic<bool> already{true};
  int calls = 0;
  const auto none = loop.run(10, already, [&](const CycleInfo&) { return ++calls > 0; });
  EXPECT_EQ(none.cycles, 0);
  EXPECT_EQ(calls, 0);
}

TEST(FixedRateLoop, BodyReturningFalseStopsTheLoop) {
  FakeClock clock;
  FixedRateLoop<FakeClock> loop(clock, kPeriod);
  std::atomic<bool> stop{false};
  const auto stats = loop.run(100, stop, [&](const CycleInfo& c) { return c.cycle < 3; });
  EXPECT_EQ(stats.cycles, 4);
  EXPECT_TRUE(stats.stopped_by_body);
}

TEST(FixedRateLoop, VirtualClockNeverOverruns) {
  uvms::rt::VirtualClock clock;
  FixedRateLoop<uvms::rt::VirtualClock> loop(clock, kPeriod);
  std::atomic<bool> stop{false};
  const auto stats = loop.run(50, stop, [](const CycleInfo&) { return true; });
  EXPECT_EQ(stats.cycles, 50);
  EXPECT_EQ(stats.overruns, 0);
  EXPECT_EQ(clock.now(), 49 * kPeriod);
}

TEST(FixedRateLoop, MonotonicClockKeepsTheRate) {
  uvms::rt::MonotonicClock clock;
  FixedRateLoop<uvms::rt::MonotonicClock> loop(clock, 200000);  // 5 kHz
  std::atomic<bool> stop{false};
  const std::int64_t t0 = clock.now();
  const auto stats = loop.run(100, stop, [](const CycleInfo&) { return true; });
  const std::int64_t elapsed = clock.now() - t0;
  EXPECT_EQ(stats.cycles, 100);
  EXPECT_GE(elapsed, 99 * 200000);  // absolute deadlines: never early
}

TEST(FixedRateLoop, SpinZeroIsAPlainSleepUntilTheDeadline) {
  // the default and an explicit spin of 0 behave alike: sleeps at the deadlines, no spin, no
  // warm(), sleep_latency equal to the wake-up latency
  for (const bool explicit_zero : {false, true}) {
    FakeClock clock;
    clock.latency = 777;
    const std::int64_t t0 = clock.t;
    FixedRateLoop<FakeClock> loop = explicit_zero ? FixedRateLoop<FakeClock>(clock, kPeriod, 0)
                                                  : FixedRateLoop<FakeClock>(clock, kPeriod);
    EXPECT_EQ(loop.spin(), 0);
    std::atomic<bool> stop{false};
    std::vector<CycleInfo> seen;
    int warms = 0;
    const auto stats = loop.run(
        5, stop,
        [&](const CycleInfo& c) {
          seen.push_back(c);
          clock.t += 1000;
          return true;
        },
        [&] { ++warms; });
    EXPECT_EQ(stats.cycles, 5);
    EXPECT_EQ(stats.overruns, 0);
    EXPECT_EQ(warms, 0);
    EXPECT_TRUE(clock.spins.empty());
    ASSERT_EQ(clock.sleeps.size(), 4u);
    for (std::size_t k = 0; k < clock.sleeps.size(); ++k)
      EXPECT_EQ(clock.sleeps[k], t0 + static_cast<std::int64_t>(k + 1) * kPeriod);
    EXPECT_EQ(seen[0].sleep_latency, 0);  // cycle 0 did not sleep
    for (std::size_t k = 1; k < seen.size(); ++k) {
      EXPECT_EQ(seen[k].latency, 777);
      EXPECT_EQ(seen[k].sleep_latency, 777);
    }
  }
}

TEST(FixedRateLoop, SpinWakesEarlyWarmsAndStartsAtTheDeadline) {
  constexpr std::int64_t kSpin = 200000;  // 20 % of the period
  FakeClock clock;
  clock.latency = 5000;  // the kernel wakes the thread 5 µs late: inside the spin window
  const std::int64_t t0 = clock.t;
  FixedRateLoop<FakeClock> loop(clock, kPeriod, kSpin);
  EXPECT_EQ(loop.spin(), kSpin);
  std::atomic<bool> stop{false};
  std::vector<CycleInfo> seen;
  std::vector<std::int64_t> warm_at;
  const auto stats = loop.run(
      6, stop,
      [&](const CycleInfo& c) {
        seen.push_back(c);
        clock.t += 100000;
        return true;
      },
      [&] { warm_at.push_back(clock.t); });
  EXPECT_EQ(stats.cycles, 6);
  EXPECT_EQ(stats.overruns, 0);
  ASSERT_EQ(clock.sleeps.size(), 5u);
  ASSERT_EQ(clock.spins.size(), 5u);
  ASSERT_EQ(warm_at.size(), 5u);
  for (std::size_t k = 0; k < clock.sleeps.size(); ++k) {
    const std::int64_t deadline = t0 + static_cast<std::int64_t>(k + 1) * kPeriod;
    EXPECT_EQ(clock.sleeps[k], deadline - kSpin);    // wakes at deadline − spin
    EXPECT_EQ(clock.spins[k], deadline);             // then busy-waits until the deadline
    EXPECT_EQ(warm_at[k], deadline - kSpin + 5000);  // warm() between the wake-up and the spin
  }
  for (std::size_t k = 0; k < seen.size(); ++k) {
    EXPECT_EQ(seen[k].deadline, t0 + static_cast<std::int64_t>(k) * kPeriod);
    EXPECT_GE(seen[k].wake, seen[k].deadline);            // never before the deadline
    EXPECT_EQ(seen[k].latency, 0);                        // the spin hides the 5 µs
    EXPECT_EQ(seen[k].sleep_latency, k == 0 ? 0 : 5000);  // ... which is still reported
  }
}

TEST(FixedRateLoop, SpinWindowShorterThanTheWakeUpLatency) {
  // the kernel wakes 30 µs late, the window is 10 µs: the cycle starts 20 µs late
  constexpr std::int64_t kSpin = 10000;
  FakeClock clock;
  clock.latency = 30000;
  FixedRateLoop<FakeClock> loop(clock, kPeriod, kSpin);
  std::atomic<bool> stop{false};
  std::vector<CycleInfo> seen;
  loop.run(3, stop, [&](const CycleInfo& c) {
    seen.push_back(c);
    return true;
  });
  for (std::size_t k = 1; k < seen.size(); ++k) {
    EXPECT_EQ(seen[k].latency, 20000);
    EXPECT_EQ(seen[k].sleep_latency, 30000);
    EXPECT_GE(seen[k].wake, seen[k].deadline);
  }
}

TEST(FixedRateLoop, CycleEndingInsideTheSpinWindowDoesNotSleep) {
  constexpr std::int64_t kSpin = 300000;
  FakeClock clock;
  const std::int64_t t0 = clock.t;
  FixedRateLoop<FakeClock> loop(clock, kPeriod, kSpin);
  std::atomic<bool> stop{false};
  std::vector<CycleInfo> seen;
  int warms = 0;
  const auto stats = loop.run(
      3, stop,
      [&](const CycleInfo& c) {
        seen.push_back(c);
        clock.t += c.cycle == 0 ? 9 * kPeriod / 10 : 1000;  // cycle 0 ends 0.1 P before 1 P
        return true;
      },
      [&] { ++warms; });
  EXPECT_EQ(stats.overruns, 0);
  EXPECT_EQ(warms, 2);
  ASSERT_EQ(clock.sleeps.size(), 1u);  // only after cycle 1
  EXPECT_EQ(clock.sleeps[0], t0 + 2 * kPeriod - kSpin);
  ASSERT_EQ(clock.spins.size(), 2u);
  EXPECT_EQ(clock.spins[0], t0 + kPeriod);
  EXPECT_EQ(seen[1].wake, t0 + kPeriod);
  EXPECT_EQ(seen[1].sleep_latency, 0);
}

TEST(FixedRateLoop, SpinIsClampedToThePeriod) {
  FakeClock clock;
  EXPECT_EQ(FixedRateLoop<FakeClock>(clock, kPeriod, -5).spin(), 0);
  EXPECT_EQ(FixedRateLoop<FakeClock>(clock, kPeriod, kPeriod).spin(), kPeriod - 1);
  EXPECT_EQ(FixedRateLoop<FakeClock>(clock, kPeriod, 5 * kPeriod).spin(), kPeriod - 1);
}

TEST(FixedRateLoop, MonotonicClockSpinNeverStartsEarly) {
  uvms::rt::MonotonicClock clock;
  const std::int64_t target = clock.now() + 50000;
  clock.spin_until(target);
  EXPECT_GE(clock.now(), target);

  // the real loop with a spin window: every cycle starts at or after its deadline
  FixedRateLoop<uvms::rt::MonotonicClock> loop(clock, 200000, 50000);  // 5 kHz, 50 µs spin
  std::atomic<bool> stop{false};
  int warms = 0;
  std::int64_t earliest = 0;
  const auto stats = loop.run(
      50, stop,
      [&](const CycleInfo& c) {
        if (c.latency < earliest) earliest = c.latency;
        return true;
      },
      [&] { ++warms; });
  EXPECT_EQ(stats.cycles, 50);
  EXPECT_GE(earliest, 0);
  EXPECT_EQ(warms, 49);
}

TEST(FixedRateLoop, VirtualClockSpinJumpsToTheDeadline) {
  uvms::rt::VirtualClock clock;
  FixedRateLoop<uvms::rt::VirtualClock> loop(clock, kPeriod, kPeriod / 4);
  std::atomic<bool> stop{false};
  std::vector<std::int64_t> latencies;
  const auto stats = loop.run(20, stop, [&](const CycleInfo& c) {
    latencies.push_back(c.latency);
    return true;
  });
  EXPECT_EQ(stats.overruns, 0);
  EXPECT_EQ(clock.now(), 19 * kPeriod);
  for (const std::int64_t l : latencies) EXPECT_EQ(l, 0);
}

}  // namespace
}  // namespace fixed_rate_loop_test
