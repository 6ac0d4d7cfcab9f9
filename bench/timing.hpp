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

/// Wall time of one batch [ns].
inline double time_batch(Kernel& k, std::size_t iters) {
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

/// One run: `samples` rounds, each timing one batch of every kernel, round-robin.
inline RunResult run_once(std::vector<Kernel>& kernels, int samples) {
  const std::size_t K = kernels.size();
  std::vector<std::vector<double>> per_call(K);
  for (auto& v : per_call) v.reserve(static_cast<std::size_t>(samples));
  for (int s = 0; s < samples; ++s) {
    for (std::size_t j = 0; j < K; ++j) {
      const std::size_t idx = (j + static_cast<std::size_t>(s)) % K;
      Kernel& k = kernels[idx];
      per_call[idx].push_back(time_batch(k, k.iters) / static_cast<double>(k.iters));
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
