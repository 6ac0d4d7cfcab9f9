#pragma once
/// @file
/// Real-time setup of the process before the loop (STYLE.md §5): mlockall, SCHED_FIFO priority,
/// CPU affinity and a 1 ns timer slack. `--rt off|try|require`: off does none of it, try warns
/// and goes on when one is refused (containers, no CAP_SYS_NICE), require fails. Linux only.

#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace uvms::rt {

enum class RtPolicy { Off, Try, Require };

/// Parse "off" / "try" / "require"; throws std::invalid_argument naming the value.
[[nodiscard]] inline RtPolicy rt_policy_from_string(const std::string& s) {
  if (s == "off") return RtPolicy::Off;
  if (s == "try") return RtPolicy::Try;
  if (s == "require") return RtPolicy::Require;
  throw std::invalid_argument("--rt: must be 'off', 'try' or 'require' (got '" + s + "')");
}

/// What the setup obtained, and the warnings of the refused steps.
struct RtSetupResult {
  bool memory_locked = false;
  bool fifo = false;
  int priority = 0;
  int cpu = -1;
  std::vector<std::string> warnings;
};

/// Options: SCHED_FIFO priority (1..99) and the CPU to pin to (−1: the last online CPU).
struct RtSetupOptions {
  int priority = 80;
  int cpu = -1;
};

/// Apply the policy to the calling thread/process. Under Require any refused step throws
/// std::runtime_error naming it and errno; under Try it becomes a warning. Call before the loop:
/// it allocates (prefaults the stack and the heap already in use).
inline RtSetupResult realtime_setup(RtPolicy policy, const RtSetupOptions& opt = {}) {
  RtSetupResult res;
  // a small timer slack helps even without SCHED_FIFO (the default slack is 50 µs)
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  if (policy == RtPolicy::Off) return res;
  auto refused = [&](const std::string& what) {
    const std::string msg = what + ": " + std::strerror(errno);
    if (policy == RtPolicy::Require) throw std::runtime_error("--rt require: " + msg);
    res.warnings.push_back(msg);
  };
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    res.memory_locked = true;
    volatile unsigned char stack[256 * 1024];  // prefault the stack
    for (std::size_t k = 0; k < sizeof stack; k += 4096) stack[k] = 0;
  } else {
    refused("mlockall(MCL_CURRENT | MCL_FUTURE)");
  }
  const long n_cpu = sysconf(_SC_NPROCESSORS_ONLN);
  const int cpu = opt.cpu >= 0 ? opt.cpu : static_cast<int>(n_cpu > 0 ? n_cpu - 1 : 0);
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof set, &set) == 0) {
    res.cpu = cpu;
  } else {
    refused("sched_setaffinity(cpu " + std::to_string(cpu) + ")");
  }
  sched_param sp{};
  sp.sched_priority = opt.priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
    res.fifo = true;
    res.priority = opt.priority;
  } else {
    refused("sched_setscheduler(SCHED_FIFO, priority " + std::to_string(opt.priority) + ")");
  }
  return res;
}

}  // namespace uvms::rt
