#pragma once
/// @file
/// A small benchmark harness made for a shared, noisy machine (bench/README.md, "Method"):
///  - every kernel is a batch function that makes `iters` calls; the batch is sized once, at
///    calibration, to take about `target_batch_ns` (0.2–1 ms), so that one sample is short and an
///    interruption spoils only that sample;
///  - within one run the samples are taken round-robin over every kernel (with the starting
///    kernel rotated each round), so a slow phase of the machine hits all kernels alike;
///  - per kernel and run: the median of the samples (ns per call); over runs: the median of those
///    medians, with their min and max; ratios are taken within one run and then summarised the
///    same way.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "flopcount/flopgrind.h"

namespace uvms_bench {

/// Keep `value` (and what it points into) alive: the compiler must assume the asm reads it.
template <class T>
inline void do_not_optimize(const T& value) noexcept {
  asm volatile("" : : "r,m"(value) : "memory");
}

/// Make the compiler assume that all memory may have been read and written.
inline void clobber_memory() noexcept { asm volatile("" : : : "memory"); }

/// Results leave through here, so no kernel is dead code.
inline volatile double g_sink = 0.0;

inline void sink(double v) noexcept { g_sink = v; }

using Clock = std::chrono::steady_clock;

/// One timed kernel on one model.
struct Kernel {
  std::string name;   ///< kernel name, e.g. "uvms_forward_dynamics"
  std::string model;  ///< model name, e.g. "paper"
  int n_links = 0;
  std::function<void(std::size_t)> batch;  ///< makes `iters` calls
  std::size_t iters = 1;                   ///< calls per sample, set by calibrate()
};

/// Summary of a set of values: median, min, max.
struct Summary {
  double median = NAN, min = NAN, max = NAN;
};

inline double median_of(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

inline Summary summarize(const std::vector<double>& v) {
  Summary s;
  if (v.empty()) return s;
  s.median = median_of(v);
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

/// The state of the upper halves of the ymm registers before every timed batch (the `--upper`
/// diagnostics): left as it is, set dirty (non-zero) or cleared by vzeroupper. Code compiled
/// without AVX (SSE2 encoding) runs slower while the upper halves are dirty (Intel: a false
/// dependency on the upper bits for every SSE instruction that writes an xmm register).
enum class Upper { Keep, Dirty, Clean };
inline Upper g_upper = Upper::Keep;

inline void set_upper_state(Upper u) noexcept {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (!avx2) return;
  if (u == Upper::Dirty) {
    asm volatile("vpcmpeqd %%ymm15, %%ymm15, %%ymm15" : : : "xmm15");
  } else if (u == Upper::Clean) {
    asm volatile("vzeroupper"
                 :
                 :
                 : "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9",
                   "xmm10", "xmm11", "xmm12", "xmm13", "xmm14", "xmm15");
  }
#else
  (void)u;
#endif
}

/// Wall time of one batch [ns].
inline double time_batch(Kernel& k, std::size_t iters) {
  set_upper_state(g_upper);
  clobber_memory();
  const auto t0 = Clock::now();
  k.batch(iters);
  clobber_memory();
  const auto t1 = Clock::now();
  return std::chrono::duration<double, std::nano>(t1 - t0).count();
}

/// Size the batch of `k` to about `target_ns`: double the count until a batch takes a quarter of
/// the target, then scale, taking the fastest of three trials against a spike.
inline void calibrate(Kernel& k, double target_ns) {
  k.batch(1);  // warm-up: first touch of the workspaces
  std::size_t iters = 1;
  double t = time_batch(k, iters);
  while (t < 0.25 * target_ns && iters < (std::size_t{1} << 30)) {
    iters *= 2;
    t = time_batch(k, iters);
  }
  double per_call = t / static_cast<double>(iters);
  for (int trial = 0; trial < 2; ++trial)
    per_call = std::min(per_call, time_batch(k, iters) / static_cast<double>(iters));
  k.iters = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(target_ns / per_call)));
}

/// Per-kernel results of one run.
struct RunResult {
  std::vector<double> median_ns;  ///< per kernel: median over the run's samples [ns per call]
  std::vector<double> best_ns;    ///< per kernel: fastest sample of the run [ns per call]
};

/// One sample as it was taken (the `--samples-out` diagnostics of the executables).
struct SampleRecord {
  int round = 0;           ///< round within the run
  std::size_t slot = 0;    ///< position within the round
  std::size_t kernel = 0;  ///< index into the kernel list
  double start_ns = 0.0;   ///< start of the batch, from the start of the run
  double ns_per_call = 0.0;
};

/// One run: `samples` rounds, each timing one batch of every kernel, round-robin. With `log`,
/// every sample is also appended there, in the order taken.
inline RunResult run_once(std::vector<Kernel>& kernels, int samples,
                          std::vector<SampleRecord>* log = nullptr) {
  const auto run0 = Clock::now();
  const std::size_t K = kernels.size();
  std::vector<std::vector<double>> per_call(K);
  for (auto& v : per_call) v.reserve(static_cast<std::size_t>(samples));
  for (int s = 0; s < samples; ++s) {
    for (std::size_t j = 0; j < K; ++j) {
      const std::size_t idx = (j + static_cast<std::size_t>(s)) % K;
      Kernel& k = kernels[idx];
      const double start = std::chrono::duration<double, std::nano>(Clock::now() - run0).count();
      per_call[idx].push_back(time_batch(k, k.iters) / static_cast<double>(k.iters));
      if (log != nullptr) log->push_back({s, j, idx, start, per_call[idx].back()});
    }
  }
  RunResult r;
  r.median_ns.resize(K);
  r.best_ns.resize(K);
  for (std::size_t i = 0; i < K; ++i) {
    r.median_ns[i] = median_of(per_call[i]);
    r.best_ns[i] = *std::min_element(per_call[i].begin(), per_call[i].end());
  }
  return r;
}

/// The first calls after an eviction (the `--cold` diagnostics of the executables): `repeats`
/// times, round-robin over the kernels, write and read `evict_bytes` of a buffer of their own
/// (an eviction of the caches of that size, as another program on the core would do), then time
/// the calls 1..`calls` one at a time. Returns per kernel and call index the median over the
/// repeats [ns, including one clock read, about 20 ns: see clock_overhead_ns()].
inline std::vector<std::vector<double>> cold_calls(std::vector<Kernel>& kernels,
                                                   std::size_t evict_bytes, int calls,
                                                   int repeats) {
  std::vector<unsigned char> buffer(std::max<std::size_t>(evict_bytes, 64));
  const std::size_t K = kernels.size(), C = static_cast<std::size_t>(calls);
  std::vector<std::vector<std::vector<double>>> t(K, std::vector<std::vector<double>>(C));
  double acc = 0.0;
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t j = 0; j < K; ++j) {
      Kernel& k = kernels[(j + static_cast<std::size_t>(r)) % K];
      if (evict_bytes > 0) {
        std::fill(buffer.begin(), buffer.end(), static_cast<unsigned char>(r));
        for (std::size_t b = 0; b < buffer.size(); b += 64) acc += buffer[b];
        do_not_optimize(acc);
      }
      for (std::size_t c = 0; c < C; ++c)
        t[(j + static_cast<std::size_t>(r)) % K][c].push_back(time_batch(k, 1));
    }
  }
  sink(acc);
  std::vector<std::vector<double>> med(K, std::vector<double>(C));
  for (std::size_t i = 0; i < K; ++i)
    for (std::size_t c = 0; c < C; ++c) med[i][c] = median_of(t[i][c]);
  return med;
}

/// The median cost of one empty time_batch-like clock pair [ns].
inline double clock_overhead_ns() {
  std::vector<double> v;
  for (int i = 0; i < 1001; ++i) {
    clobber_memory();
    const auto t0 = Clock::now();
    clobber_memory();
    const auto t1 = Clock::now();
    v.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
  }
  return median_of(v);
}

/// The flop-count mode (`--count-flops N`, run under `valgrind --tool=flopgrind`, see
/// bench/flopcount/): every kernel makes `iters` calls between the tool's start and stop
/// requests, labelled "name@model", after one untimed warm-up call. Outside Valgrind the requests
/// do nothing; run.py parses the tool's lines.
inline void count_flops(std::vector<Kernel>& kernels, std::size_t iters) {
  for (Kernel& k : kernels) {
    k.batch(1);
    const std::string label = k.name + "@" + k.model;
    FLOPGRIND_START();
    k.batch(iters);
    FLOPGRIND_STOP(label.c_str(), iters);
  }
}

}  // namespace uvms_bench
