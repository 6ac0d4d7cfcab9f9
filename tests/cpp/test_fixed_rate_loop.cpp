// The fixed-rate scheduler (rt/fixed_rate_loop.hpp) driven by a fake clock: absolute deadlines
// on the period grid, overruns counted and realigned to the grid, the stop flag honoured.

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
/// optional wake-up latency); the body "computes" by advancing `t`.
struct FakeClock {
  std::int64_t t = 1000;  // arbitrary start
  std::int64_t latency = 0;
  std::vector<std::int64_t> sleeps;
  [[nodiscard]] std::int64_t now() const noexcept { return t; }
  void sleep_until(std::int64_t d) noexcept {
    sleeps.push_back(d);
    if (d > t) t = d;
    t += latency;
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

}  // namespace
}  // namespace fixed_rate_loop_test
