#pragma once
/// @file
/// The fixed-rate scheduler of the RT executable (STYLE.md §5): absolute deadlines on a period
/// grid, overrun accounting that realigns to the grid (as ros2_control does), a stop flag, and an
/// injectable clock so that tests drive it with a fake one.
///
/// Waking early: with a spin window s > 0 the loop sleeps until deadline − s, runs an optional
/// `warm()` callback (e.g. a dry run of the controller on scratch copies, so that its code and
/// data are back in the caches), then busy-waits on the clock until the deadline. The thread's
/// CPU then does not idle through the last s of each period, which hides the kernel's wake-up
/// latency (as long as it is under s) and keeps the caches and branch predictors warm, at the
/// price of s of busy CPU time per period. s = 0 is a plain sleep until the deadline.
///
/// Clock concept: `std::int64_t now() noexcept` [ns], `void sleep_until(std::int64_t t_ns)
/// noexcept` and `void spin_until(std::int64_t t_ns) noexcept` (busy-wait until now() ≥ t_ns).
/// MonotonicClock is CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME); VirtualClock never
/// sleeps (lockstep: as fast as possible, time jumps to each deadline).

#include <time.h>

#include <atomic>
#include <cerrno>
#include <cstdint>

namespace uvms::rt {

/// A hint to the CPU inside a busy-wait (x86 `pause`, Arm `yield`): less power, and a sibling
/// hyper-thread gets the core's resources.
inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__) || defined(__arm__)
  __asm__ __volatile__("yield");
#endif
}

/// CLOCK_MONOTONIC in nanoseconds; sleep_until() is an absolute clock_nanosleep (restarted when a
/// signal interrupts it: the stop flag is checked at the next cycle).
struct MonotonicClock {
  [[nodiscard]] std::int64_t now() const noexcept {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
  }
  void sleep_until(std::int64_t t_ns) const noexcept {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(t_ns / 1000000000LL);
    ts.tv_nsec = static_cast<long>(t_ns % 1000000000LL);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  /// Busy-wait on the clock until t_ns (returns at or after it, never before).
  void spin_until(std::int64_t t_ns) const noexcept {
    while (now() < t_ns) cpu_relax();
  }
};

/// Lockstep: now() is a virtual time that sleep_until() sets to the deadline (never sleeps), so
/// the loop runs as fast as the body allows and never overruns.
struct VirtualClock {
  std::int64_t t = 0;
  [[nodiscard]] std::int64_t now() const noexcept { return t; }
  void sleep_until(std::int64_t t_ns) noexcept {
    if (t_ns > t) t = t_ns;
  }
  void spin_until(std::int64_t t_ns) noexcept { sleep_until(t_ns); }
};

/// What the body of a cycle is told about its timing [ns, on the loop's clock].
struct CycleInfo {
  std::int64_t cycle = 0;     ///< index of this executed cycle (0, 1, ...)
  std::int64_t deadline = 0;  ///< the grid point this cycle was scheduled for
  std::int64_t wake = 0;      ///< clock.now() when the cycle started
  std::int64_t latency = 0;   ///< wake − deadline (wake-up latency)
  /// How late the sleep before this cycle ended: the clock's time after sleep_until() minus the
  /// time asked for (deadline − spin). With spin = 0 it is `latency`; with spin > 0 it is what
  /// the spin window hides (if it is shorter than the window). 0 when the loop did not sleep
  /// (cycle 0, or the previous cycle ended inside the spin window).
  std::int64_t sleep_latency = 0;
  std::int64_t period = 0;    ///< wake − previous wake (0 for the first cycle)
  std::int64_t overruns = 0;  ///< deadlines missed so far
};

/// Counters of a run.
struct LoopStats {
  std::int64_t cycles = 0;       ///< cycles executed
  std::int64_t overruns = 0;     ///< deadlines missed (periods skipped to realign to the grid)
  bool stopped_by_flag = false;  ///< the stop flag ended the run
  bool stopped_by_body = false;  ///< the body returned false
};

/// Runs `body(const CycleInfo&) -> bool` every `period_ns` on absolute deadlines
/// t₀ + k·period (t₀ = clock.now() at the start) until n_cycles have run, the stop flag is set
/// or the body returns false. When a cycle ends after its next deadline, the missed deadlines
/// are counted as overruns and the loop realigns to the first grid point after now (the missed
/// periods are skipped, not caught up). Between cycles it sleeps until deadline − spin, calls
/// `warm()` (spin > 0 only) and busy-waits until the deadline (see the file's comment).
/// No allocation, no lock, no exception.
template <typename Clock>
class FixedRateLoop {
 public:
  /// @param spin_ns  the spin window before each deadline [ns], clamped to [0, period)
  FixedRateLoop(Clock& clock, std::int64_t period_ns, std::int64_t spin_ns = 0) noexcept
      : clock_(clock),
        period_(period_ns > 0 ? period_ns : 1),
        spin_(spin_ns < 0 ? 0 : (spin_ns < period_ ? spin_ns : period_ - 1)) {}

  [[nodiscard]] std::int64_t period() const noexcept { return period_; }
  [[nodiscard]] std::int64_t spin() const noexcept { return spin_; }

  template <typename Body>
  LoopStats run(std::int64_t n_cycles, const std::atomic<bool>& stop, Body&& body) noexcept {
    return run(n_cycles, stop, static_cast<Body&&>(body), [] {});
  }

  /// As run(n_cycles, stop, body), with `warm()` called once per cycle between the early
  /// wake-up and the spin (only when spin > 0).
  template <typename Body, typename Warm>
  LoopStats run(std::int64_t n_cycles, const std::atomic<bool>& stop, Body&& body,
                Warm&& warm) noexcept {
    LoopStats stats;
    CycleInfo info;
    std::int64_t next = clock_.now();
    std::int64_t prev_wake = next;
    while (stats.cycles < n_cycles) {
      if (stop.load(std::memory_order_relaxed)) {
        stats.stopped_by_flag = true;
        break;
      }
      const std::int64_t wake = clock_.now();
      info.cycle = stats.cycles;
      info.deadline = next;
      info.wake = wake;
      info.latency = wake - next;
      info.period = stats.cycles == 0 ? 0 : wake - prev_wake;
      if (spin_ == 0) info.sleep_latency = stats.cycles == 0 ? 0 : info.latency;
      info.overruns = stats.overruns;
      prev_wake = wake;
      const bool go_on = body(static_cast<const CycleInfo&>(info));
      ++stats.cycles;
      if (!go_on) {
        stats.stopped_by_body = true;
        break;
      }
      next += period_;
      const std::int64_t now = clock_.now();
      if (now > next) {  // deadline already missed
        const std::int64_t missed = (now - next) / period_ + 1;
        stats.overruns += missed;
        next += missed * period_;  // realign to the period grid
      }
      if (stats.cycles >= n_cycles) break;
      if (spin_ == 0) {
        clock_.sleep_until(next);
      } else {
        const std::int64_t early = next - spin_;
        info.sleep_latency = 0;
        if (now < early) {
          clock_.sleep_until(early);
          info.sleep_latency = clock_.now() - early;
        }
        warm();
        clock_.spin_until(next);
      }
    }
    return stats;
  }

 private:
  Clock& clock_;
  std::int64_t period_;
  std::int64_t spin_;
};

}  // namespace uvms::rt
