// Timing of the thruster allocator (control/allocation.hpp) on the BlueROV2 Heavy layout
// (8 thrusters), against the controller's control step (Eqs. (10)-(18), the paper's case study)
// timed in the same process. Every call is timed alone with steady_clock (its ~20-30 ns overhead
// included, and measured: clock_overhead_ns, the median of an empty pair of clock reads); and
// the same calls are timed in batches of kBatch consecutive calls (ns per call of each batch:
// batch_p50_ns, batch_p99_ns), as the control step is, so that the two compare without the
// clock's overhead. Demands: a smooth random wrench sequence with a jump every 500 calls, scaled so
// that it stays unsaturated, and scaled so that most calls saturate; warm and cold starts.
// Prints one JSON object: per case p50/p99/max [ns], mean and max iterations, the worst
// per-iteration time times the iteration cap (the bound of a call at the cap), the batched
// p50/p99, and the median control step [ns].

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "uvms/control/allocation.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/model/thrusters.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/paper.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using uvms::Vector6;

volatile double g_sink = 0.0;

std::vector<Vector6> demands(double force, double moment, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<Vector6> out;
  Vector6 h = Vector6::Zero(), target = Vector6::Zero();
  for (int t = 0; t < count; ++t) {
    if (t % 500 == 0)
      for (int k = 0; k < 6; ++k) target[k] = (k < 3 ? force : moment) * N(rng);
    h += 0.05 * (target - h);
    for (int k = 0; k < 6; ++k) h[k] += 0.01 * (k < 3 ? force : moment) * N(rng);
    out.push_back(h);
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

// calls per batch of the batched timing: short (about 0.2-10 us), so that an interruption
// of the shared machine spoils few batches, long enough that the ~20 ns clock overhead is 2 ns
constexpr std::size_t kBatch = 10;

double clock_overhead_ns() {
  std::vector<double> ns;
  for (int k = 0; k < 20000; ++k) {
    const auto t0 = Clock::now();
    const auto t1 = Clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
  }
  return quantile(ns, 0.5);
}

std::string run_case(const char* name, bool warm, const std::vector<Vector6>& hs, int cap = 0) {
  uvms::AllocatorConfig c;
  c.warm_start = warm;
  c.max_iterations = cap;
  uvms::Allocator al(uvms::bluerov2_heavy_thrusters(), c);
  for (int rep = 0; rep < 2; ++rep)  // warm the caches
    for (const Vector6& h : hs) g_sink = g_sink + al.allocate(h).thrust[0];
  al.reset();
  std::vector<double> ns, per_it, at_cap;
  ns.reserve(hs.size());
  double it_sum = 0.0;
  int it_max = 0, saturated = 0, unconverged = 0;
  for (const Vector6& h : hs) {
    const auto t0 = Clock::now();
    const uvms::AllocationReport& r = al.allocate(h);
    const auto t1 = Clock::now();
    const double d = std::chrono::duration<double, std::nano>(t1 - t0).count();
    g_sink = g_sink + r.thrust[0];
    ns.push_back(d);
    it_sum += r.iterations;
    it_max = std::max(it_max, r.iterations);
    if (r.iterations > 0) per_it.push_back(d / r.iterations);
    saturated += r.thrusters_limited != 0;
    unconverged += !r.converged;
    if (!r.converged) at_cap.push_back(d);
  }
  const double per_it_p99 = per_it.empty() ? 0.0 : quantile(per_it, 0.99);
  // the same sequence again, timed kBatch calls at a time (the same warm/cold state sequence)
  al.reset();
  std::vector<double> batch;
  for (std::size_t b = 0; b + kBatch <= hs.size(); b += kBatch) {
    const auto t0 = Clock::now();
    for (std::size_t k = b; k < b + kBatch; ++k) g_sink = g_sink + al.allocate(hs[k]).thrust[0];
    const auto t1 = Clock::now();
    batch.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / kBatch);
  }
  char buf[1200];
  std::snprintf(buf, sizeof buf,
                "\"%s\": {\"calls\": %zu, \"saturated\": %d, \"unconverged\": %d, "
                "\"p50_ns\": %.1f, \"p99_ns\": %.1f, \"max_ns\": %.1f, \"mean_iterations\": %.3f, "
                "\"max_iterations\": %d, \"iteration_cap\": %d, \"per_iteration_p99_ns\": %.1f, "
                "\"cap_bound_ns\": %.1f, \"batch\": %zu, \"batch_p50_ns\": %.1f, "
                "\"batch_p99_ns\": %.1f, \"at_cap_calls\": %zu, \"at_cap_p50_ns\": %.1f, "
                "\"at_cap_p99_ns\": %.1f}",
                name, hs.size(), saturated, unconverged, quantile(ns, 0.5), quantile(ns, 0.99),
                *std::max_element(ns.begin(), ns.end()), it_sum / hs.size(), it_max,
                al.max_iterations(), per_it_p99, per_it_p99 * al.max_iterations(), kBatch,
                quantile(batch, 0.5), quantile(batch, 0.99), at_cap.size(),
                at_cap.empty() ? 0.0 : quantile(at_cap, 0.5),
                at_cap.empty() ? 0.0 : quantile(at_cap, 0.99));
  return buf;
}

double control_step_ns() {
  const uvms::Scenario cs = uvms::paper_scenario();
  uvms::ClosedLoop loop = uvms::make_closed_loop(cs);
  for (int k = 0; k < 200; ++k) (void)loop.step();  // a state away from the start
  uvms::AdaptiveController ctrl = loop.controller();
  const uvms::State x = loop.simulator().state();
  const uvms::Desired d = loop.inverse_kinematics().desired();
  std::vector<double> ns;
  for (int s = 0; s < 31; ++s) {
    const int iters = 2000;
    const auto t0 = Clock::now();
    for (int k = 0; k < iters; ++k) {
      ctrl.step(x, d, 0.0);
      g_sink = g_sink + ctrl.h0()[0];
    }
    const auto t1 = Clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / iters);
  }
  return quantile(ns, 0.5);
}

// `--instructions K`: no timing, for `valgrind --tool=callgrind`: the saturated demands once
// cold and once warm, the allocator called K times per demand (K = 0: the same program without
// the calls); prints the calls and the iterations. (Ir(K = 1) − Ir(K = 0)) / iterations is the
// instruction count per iteration, call overhead included.
int instructions(int k) {
  const std::vector<Vector6> large = demands(150.0, 30.0, 20000, 2);
  long calls = 0, iterations = 0;
  for (bool warm : {false, true}) {
    uvms::AllocatorConfig c;
    c.warm_start = warm;
    uvms::Allocator al(uvms::bluerov2_heavy_thrusters(), c);
    for (const Vector6& h : large) {
      g_sink = g_sink + h[0];
      for (int j = 0; j < k; ++j) {
        const uvms::AllocationReport& r = al.allocate(h);
        g_sink = g_sink + r.thrust[0];
        ++calls;
        iterations += r.iterations;
      }
    }
  }
  std::printf("{\"calls\": %ld, \"iterations\": %ld}\n", calls, iterations);
  return g_sink == 12345.0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--instructions")
    return instructions(std::atoi(argv[2]));
  const int count = 20000;
  const std::vector<Vector6> small = demands(8.0, 1.5, count, 1);
  const std::vector<Vector6> large = demands(150.0, 30.0, count, 2);
  // the hardest demands (cold, oversized) with the cap forced low, so that many calls run to
  // it: the time of a call that stops at the cap (at_cap_p99_ns), besides cap × the p99 per
  // iteration
  const std::vector<Vector6> huge = demands(400.0, 80.0, count, 3);
  std::printf("{\"control_step_ns\": %.1f, \"clock_overhead_ns\": %.1f, %s, %s, %s, %s, %s, %s}\n",
              control_step_ns(), clock_overhead_ns(),
              run_case("unsaturated_warm", true, small).c_str(),
              run_case("saturated_warm", true, large).c_str(),
              run_case("saturated_cold", false, large).c_str(),
              run_case("unsaturated_cold", false, small).c_str(),
              run_case("capped_cold_3", false, huge, 3).c_str(),
              run_case("capped_cold_6", false, huge, 6).c_str());
  return g_sink == 12345.0;
}
