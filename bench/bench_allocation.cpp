// Timing of the thruster allocator (control/allocation.hpp) on the BlueROV2 Heavy layout
// (8 thrusters), against the controller's control step (Eqs. (10)-(18)) timed in the same
// process, in the same harness, for the paper's case study and for the BlueROV2 + Alpha 5 (the
// one with the smaller median is the reference of the ratios). Every call, of the allocator and
// of the control step alike, is timed alone with steady_clock (its ~20 ns overhead included, and
// measured: clock_overhead_ns, the median of an empty pair of clock reads), and the same calls
// are timed in batches of kBatch consecutive calls (ns per call of each batch: batch_p50_ns,
// batch_p99_ns), so that a percentile of the allocator compares with the same percentile of the
// control step timed the same way (p50 with p50, p99 with p99). Demands: a smooth random wrench
// sequence with a jump every 500 calls, scaled so that it stays unsaturated, and scaled so that
// most calls saturate; warm and cold starts; a slow ramp into saturation (warm, as the control
// loop's h₀ moves). What the iteration cap costs, per case, from an untimed second pass beside an
// allocator without a cap on the same demands: the calls stopped at the cap, the relative objective
// gap of their answers to the optimum, and the longest run of consecutive capped calls (the periods
// the warm-started iteration needs to reach the optimum again). Calls forced to stop at the cap
// (the hardest demands, cold) are timed for real, at the default cap and over a sweep of caps.
// Prints one JSON object.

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
#include "uvms/model/bluerov2_alpha5.hpp"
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

// A slow ramp into saturation: the direction turning slowly, the size rising from 0 to `peak`
// over the first half and staying there (the control loop's h₀ moving at 1 kHz).
std::vector<Vector6> ramp(double force, double moment, int count) {
  std::vector<Vector6> out;
  for (int t = 0; t < count; ++t) {
    const double a = 2e-3 * t, size = std::min(1.0, 2.0 * t / count);
    Vector6 d;
    d << std::cos(a), std::sin(a), 0.5 * std::cos(0.7 * a), 0.3 * std::sin(1.3 * a),
        0.4 * std::cos(0.9 * a), std::sin(0.5 * a);
    for (int k = 0; k < 6; ++k) d[k] *= size * (k < 3 ? force : moment);
    out.push_back(d);
  }
  return out;
}

// The allocator's objective ‖W_v (B u − h₀)‖² + ε ‖W_u (u − u_p)‖² (default W_u = 1, u_p = 0).
double objective(const uvms::Allocator& al, const Vector6& h, const uvms::VectorT& u) {
  const uvms::AllocatorConfig& c = al.config();
  const Vector6 r = c.dof_weights.cwiseProduct(al.allocation_matrix() * u - h);
  return r.squaredNorm() +
         c.regularization *
             (c.thrust_weights.cwiseProduct(u - c.preferred_thrust.head(u.size()))).squaredNorm();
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
  // untimed: what the cap costs, against an allocator without one (its optimum is unique)
  al.reset();
  uvms::AllocatorConfig c_opt = c;
  c_opt.max_iterations = 1000;
  uvms::Allocator opt(uvms::bluerov2_heavy_thrusters(), c_opt);
  std::vector<double> gap;
  int run = 0, run_max = 0, runs = 0, opt_it_max = 0;
  for (const Vector6& h : hs) {
    const uvms::AllocationReport& r = al.allocate(h);
    const uvms::AllocationReport& o = opt.allocate(h);
    opt_it_max = std::max(opt_it_max, o.iterations);
    if (!r.converged) {
      const double jo = objective(opt, h, o.thrust);
      gap.push_back((objective(al, h, r.thrust) - jo) / jo);
      runs += run == 0;
      run_max = std::max(run_max, ++run);
    } else {
      run = 0;
    }
  }
  char buf[2000];
  std::snprintf(
      buf, sizeof buf,
      "\"%s\": {\"calls\": %zu, \"saturated\": %d, \"unconverged\": %d, "
      "\"p50_ns\": %.1f, \"p99_ns\": %.1f, \"max_ns\": %.1f, \"mean_iterations\": %.3f, "
      "\"max_iterations\": %d, \"iteration_cap\": %d, \"per_iteration_p99_ns\": %.1f, "
      "\"cap_bound_ns\": %.1f, \"batch\": %zu, \"batch_p50_ns\": %.1f, "
      "\"batch_p99_ns\": %.1f, \"at_cap_calls\": %zu, \"at_cap_p50_ns\": %.1f, "
      "\"at_cap_p99_ns\": %.1f, \"at_cap_fraction\": %.5f, \"at_cap_gap_p50\": %.3g, "
      "\"at_cap_gap_p99\": %.3g, \"at_cap_gap_max\": %.3g, \"capped_runs\": %d, "
      "\"capped_run_max\": %d, \"uncapped_max_iterations\": %d}",
      name, hs.size(), saturated, unconverged, quantile(ns, 0.5), quantile(ns, 0.99),
      *std::max_element(ns.begin(), ns.end()), it_sum / hs.size(), it_max, al.max_iterations(),
      per_it_p99, per_it_p99 * al.max_iterations(), kBatch, quantile(batch, 0.5),
      quantile(batch, 0.99), at_cap.size(), at_cap.empty() ? 0.0 : quantile(at_cap, 0.5),
      at_cap.empty() ? 0.0 : quantile(at_cap, 0.99),
      static_cast<double>(at_cap.size()) / static_cast<double>(hs.size()),
      gap.empty() ? 0.0 : quantile(gap, 0.5), gap.empty() ? 0.0 : quantile(gap, 0.99),
      gap.empty() ? 0.0 : *std::max_element(gap.begin(), gap.end()), runs, run_max, opt_it_max);
  return buf;
}

// The calls that stop at each cap of a sweep (the hardest demands, warm as in the control loop
// or cold): their p50/p99 time (timed alone, clock included), so that the default cap is
// chosen from a measured time.
std::string cap_sweep(const std::vector<Vector6>& hs, bool warm) {
  std::string out = warm ? "\"cap_sweep_warm\": {" : "\"cap_sweep_cold\": {";
  for (int cap = 1; cap <= 10; ++cap) {
    uvms::AllocatorConfig c;
    c.warm_start = warm;
    c.max_iterations = cap;
    uvms::Allocator al(uvms::bluerov2_heavy_thrusters(), c);
    for (const Vector6& h : hs) g_sink = g_sink + al.allocate(h).thrust[0];  // warm the caches
    al.reset();
    std::vector<double> at_cap;
    for (const Vector6& h : hs) {
      const auto t0 = Clock::now();
      const uvms::AllocationReport& r = al.allocate(h);
      const auto t1 = Clock::now();
      g_sink = g_sink + r.thrust[0];
      if (!r.converged) at_cap.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    }
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s\"%d\": {\"calls\": %zu, \"p50_ns\": %.1f, \"p99_ns\": %.1f}",
                  cap == 1 ? "" : ", ", cap, at_cap.size(),
                  at_cap.empty() ? 0.0 : quantile(at_cap, 0.5),
                  at_cap.empty() ? 0.0 : quantile(at_cap, 0.99));
    out += buf;
  }
  return out + "}";
}

// The control step timed in the allocator's harness, so that the ratios compare like with like:
// `median_ns`, the median of 31 loops of 2000 calls (the figure of earlier runs, kept for
// continuity); `p50_ns`/`p99_ns`, each of `kCalls` calls timed alone with the same clock as an
// allocate() call (its overhead included); `batch_p50_ns`/`batch_p99_ns`, the same calls in
// batches of kBatch (ns per call), as the allocator's batched figures.
struct StepTiming {
  double median_ns, p50_ns, p99_ns, batch_p50_ns, batch_p99_ns;
};

StepTiming time_control_step(uvms::AdaptiveController ctrl, const uvms::State& x,
                             const uvms::Desired& d) {
  StepTiming t{};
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
  t.median_ns = quantile(ns, 0.5);
  const int calls = 20000;  // as many as the allocator's cases
  ns.clear();
  for (int k = 0; k < calls; ++k) {
    const auto t0 = Clock::now();
    ctrl.step(x, d, 0.0);
    const auto t1 = Clock::now();
    g_sink = g_sink + ctrl.h0()[0];
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
  }
  t.p50_ns = quantile(ns, 0.5);
  t.p99_ns = quantile(ns, 0.99);
  ns.clear();
  for (int b = 0; b + static_cast<int>(kBatch) <= calls; b += static_cast<int>(kBatch)) {
    const auto t0 = Clock::now();
    for (std::size_t k = 0; k < kBatch; ++k) {
      ctrl.step(x, d, 0.0);
      g_sink = g_sink + ctrl.h0()[0];
    }
    const auto t1 = Clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / kBatch);
  }
  t.batch_p50_ns = quantile(ns, 0.5);
  t.batch_p99_ns = quantile(ns, 0.99);
  return t;
}

// The paper's case study, 200 steps into its closed loop.
StepTiming control_step_paper() {
  const uvms::Scenario cs = uvms::paper_scenario();
  uvms::ClosedLoop loop = uvms::make_closed_loop(cs);
  for (int k = 0; k < 200; ++k) (void)loop.step();  // a state away from the start
  return time_control_step(loop.controller(), loop.simulator().state(),
                           loop.inverse_kinematics().desired());
}

// The control step of the BlueROV2 Heavy + Reach Alpha 5 (as bench_controller.cpp's
// uvms_control_step@bluerov2_alpha5: the case study's gains on that model, its scenario's
// posture, a desired state near it).
StepTiming control_step_bluerov2() {
  const uvms::ChainModel model(uvms::bluerov2_alpha5_parameters());
  const int n = model.n_links();
  uvms::State x(n);
  x.q = uvms::Vector4(3.141592653589793, 1.0, 2.0, 1.5);
  x.p0_W = uvms::Vector3(1.0, -2.0, 10.0);
  x.nu0 << 0.02, -0.01, 0.03, 0.01, -0.02, 0.01;
  x.qdot.setConstant(0.02);
  uvms::Desired d(n);
  d.p0_W = x.p0_W + uvms::Vector3(0.01, 0.0, -0.01);
  d.q = x.q.array() + 0.01;
  return time_control_step(uvms::AdaptiveController(model, uvms::paper_controller_config(model)), x,
                           d);
}

std::string step_json(const char* name, const StepTiming& t) {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "\"%s\": {\"median_ns\": %.1f, \"p50_ns\": %.1f, \"p99_ns\": %.1f, "
                "\"batch\": %zu, \"batch_p50_ns\": %.1f, \"batch_p99_ns\": %.1f}",
                name, t.median_ns, t.p50_ns, t.p99_ns, kBatch, t.batch_p50_ns, t.batch_p99_ns);
  return buf;
}

// `--instructions K [CAP]`: no timing, for `valgrind --tool=callgrind`: the saturated demands
// once cold and once warm, to the optimum (cap 50), the allocator called K times per demand (K = 0:
// the same program without the calls); prints the calls and the iterations. (Ir(K = 1) − Ir(K = 0))
// / iterations is the instruction count per iteration, call overhead included. With CAP: the
// hardest demands, cold, the cap CAP (most calls stop at it): the difference of Ir between two caps
// over the difference of their iterations is the cost of one more iteration, call overhead
// excluded; with CAP = 1 (the default), (Ir(K = 1) − Ir(K = 0)) / calls is the cost of a call at
// the cap, all included. `--instructions-unsaturated K`: the unsaturated demands, warm, K calls
// each (the pseudo-inverse's path: (Ir(K = 1) − Ir(K = 0)) / calls per call).
int instructions(int k, int cap, bool unsaturated = false) {
  const std::vector<Vector6> hs = unsaturated ? demands(8.0, 1.5, 20000, 1)
                                  : cap > 0   ? demands(400.0, 80.0, 20000, 3)
                                              : demands(150.0, 30.0, 20000, 2);
  long calls = 0, iterations = 0, unconverged = 0;
  for (bool warm : {false, true}) {
    if ((cap > 0 && warm) || (unsaturated && !warm)) continue;
    uvms::AllocatorConfig c;
    c.warm_start = warm;
    c.max_iterations = cap > 0 ? cap : 50;  // without CAP: to the optimum
    uvms::Allocator al(uvms::bluerov2_heavy_thrusters(), c);
    for (const Vector6& h : hs) {
      g_sink = g_sink + h[0];
      for (int j = 0; j < k; ++j) {
        const uvms::AllocationReport& r = al.allocate(h);
        g_sink = g_sink + r.thrust[0];
        ++calls;
        iterations += r.iterations;
        unconverged += !r.converged;
      }
    }
  }
  std::printf("{\"calls\": %ld, \"iterations\": %ld, \"unconverged\": %ld}\n", calls, iterations,
              unconverged);
  return g_sink == 12345.0;
}

}  // namespace

int main(int argc, char** argv) {
  if ((argc == 3 || argc == 4) && std::string(argv[1]) == "--instructions")
    return instructions(std::atoi(argv[2]), argc == 4 ? std::atoi(argv[3]) : 0);
  if (argc == 3 && std::string(argv[1]) == "--instructions-unsaturated")
    return instructions(std::atoi(argv[2]), 0, true);
  const int count = 20000;
  const std::vector<Vector6> small = demands(8.0, 1.5, count, 1);
  const std::vector<Vector6> large = demands(150.0, 30.0, count, 2);
  // the hardest demands (cold, oversized), so that many calls run to the cap: the time of a
  // call that stops at it (at_cap_p99_ns), besides cap × the p99 per iteration
  const std::vector<Vector6> huge = demands(400.0, 80.0, count, 3);
  const std::vector<Vector6> slow = ramp(300.0, 60.0, count);
  const StepTiming paper = control_step_paper(), bluerov2 = control_step_bluerov2();
  // the reference of the ratios: the model with the smaller control step (its median)
  const bool ref_bluerov2 = bluerov2.median_ns <= paper.median_ns;
  std::printf(
      "{\"control_step_ns\": %.1f, \"control_step_paper_ns\": %.1f, "
      "\"control_step_bluerov2_alpha5_ns\": %.1f, \"control_step_reference\": \"%s\", %s, %s, "
      "\"clock_overhead_ns\": %.1f, %s, %s, %s, %s, %s, %s, %s, %s, %s}\n",
      std::min(paper.median_ns, bluerov2.median_ns), paper.median_ns, bluerov2.median_ns,
      ref_bluerov2 ? "bluerov2_alpha5" : "paper", step_json("control_step_paper", paper).c_str(),
      step_json("control_step_bluerov2_alpha5", bluerov2).c_str(), clock_overhead_ns(),
      run_case("unsaturated_warm", true, small).c_str(),
      run_case("saturated_warm", true, large).c_str(),
      run_case("saturated_cold", false, large).c_str(),
      run_case("unsaturated_cold", false, small).c_str(), run_case("ramp_warm", true, slow).c_str(),
      run_case("capped_warm", true, huge).c_str(), run_case("capped_cold", false, huge).c_str(),
      cap_sweep(huge, true).c_str(), cap_sweep(huge, false).c_str());
  return g_sink == 12345.0;
}
