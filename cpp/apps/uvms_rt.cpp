/// @file
/// uvms-rt: the standalone fixed-rate controller. The trajectory, the
/// inverse kinematics and the modular adaptive controller of Eqs. (10)-(18) run at a fixed rate
/// against a plant: the in-process simulator (software in the loop) or an external plant over UDP
/// on loopback. Modes: realtime (absolute deadlines on CLOCK_MONOTONIC) and lockstep (as fast as
/// possible; the log then equals the Python run of the same scenario bit for bit).
///
///   uvms-rt [--scenario FILE] [--duration S] [--rate-hz R] [--mode realtime|lockstep]
///           [--plant sim|udp://127.0.0.1:PORT] [--log FILE] [--rt off|try|require] [--json]
///           [--spin-us N [--warm]]
///
/// Between cycles the loop sleeps until the next deadline; with --spin-us N it wakes N µs early
/// and busy-waits the rest (rt/fixed_rate_loop.hpp), and with --warm it first runs the next
/// control computation dry on scratch copies of the IK and the controller (copying reads the
/// live ones' whole state back into the caches; the computation runs the same code). Both trade
/// N µs of busy CPU per period for a shorter wake-up latency and a warm controller.
/// "uvms-rt: ready" on stderr says that the signal handlers are installed and the loop starts.
///
/// The scenario's faults (sim/faults.hpp) act inside ClosedLoop::control: sensor faults on the
/// state read, actuator faults on the command sent, plant faults on the in-process simulator
/// only (an external plant over UDP is not changed).
/// Safety: commands are saturated to the scenario's h0_max / tau_max before they are sent; a
/// non-finite state or command, or a diverged in-process plant, sends the safe command (zero
/// wrench and torques), stops the loop and exits 3 with a message saying what and when; the
/// watchdog stops the loop (exit 4) when the plant has not answered for --watchdog-ms.
/// SIGINT/SIGTERM stop the loop cleanly (exit 0).
/// Exit codes: 0 done, 2 bad arguments or scenario, 3 non-finite value, 4 watchdog, 5 --rt
/// require refused, 6 plant unreachable.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "uvms/dynamics/kinematics.hpp"
#include "uvms/rt/fixed_rate_loop.hpp"
#include "uvms/rt/plant_interface.hpp"
#include "uvms/rt/realtime_setup.hpp"
#include "uvms/rt/ring_log.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/spatial/quaternion.hpp"
#ifdef UVMS_HAVE_YAML
#include "uvms/io/scenario.hpp"
#endif

namespace {

using namespace uvms;
using rt::CycleInfo;

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true, std::memory_order_relaxed); }

constexpr const char* kUsage =
    "usage: uvms-rt [--scenario FILE] [--duration S] [--rate-hz R] [--mode realtime|lockstep]\n"
    "               [--plant sim|udp://127.0.0.1:PORT] [--log FILE] [--rt off|try|require]\n"
    "               [--json] [options]\n"
    "\n"
    "Fixed-rate controller of an underwater vehicle-manipulator system (trajectory, inverse\n"
    "kinematics and the modular adaptive controller) against the in-process simulator or an\n"
    "external plant over UDP (see `uvms plant-server`).\n"
    "\n"
    "  --scenario FILE     YAML scenario (default: the paper's case study, built in)\n"
    "  --duration S        run length [s] (default: the scenario's)\n"
    "  --rate-hz R         control rate [Hz], 1..100000 (default: 1/dt of the scenario)\n"
    "  --mode M            realtime (default) or lockstep (as fast as possible)\n"
    "  --plant P           sim (default, in-process) or udp://127.0.0.1:PORT\n"
    "  --log FILE          write the per-cycle log (binary, see uvms.read_rt_log)\n"
    "  --rt P              off (default), try or require: mlockall, SCHED_FIFO, CPU affinity\n"
    "  --priority P        SCHED_FIFO priority (default 80)\n"
    "  --cpu N             CPU to pin to (default: the last one)\n"
    "  --json              print one JSON summary object on stdout\n"
    "  --plant-timeout-ms T  UDP receive timeout per cycle (default: half a period)\n"
    "  --watchdog-ms T     stop when the plant has not answered for T ms (default 100)\n"
    "  --log-capacity N    rows kept in memory (default: all cycles, at most 2^21)\n"
    "  --spin-us N         realtime mode: wake N us before each deadline and busy-wait\n"
    "                      until it (0 <= N < the period; default 0: sleep until it)\n"
    "  --warm              in the spin window, run the control computation dry on scratch\n"
    "                      copies (caches and branch predictors warm; needs --spin-us > 0)\n"
    "  --inject-fault F@K  testing: nan-state@K or nan-command@K at cycle K\n"
    "  -h, --help          this help\n"
    "  --version           print the version (the Python package's) and exit\n"
    "\n"
    "Exit codes: 0 done (or stopped by SIGINT/SIGTERM), 2 bad arguments or scenario,\n"
    "3 non-finite state or command, 4 watchdog, 5 --rt require refused, 6 plant unreachable.\n"
    "'uvms-rt: ready' on stderr: the signal handlers are installed and the loop starts.\n";

struct Args {
  std::string scenario;
  double duration = -1.0;
  double rate_hz = -1.0;
  std::string mode;
  std::string plant = "sim";
  std::string log;
  std::string rt = "off";
  int priority = 80;
  int cpu = -1;
  bool json = false;
  double plant_timeout_ms = -1.0;
  double watchdog_ms = 100.0;
  std::int64_t log_capacity = -1;
  std::string fault;
  std::int64_t fault_cycle = -1;
  double spin_us = 0.0;
  bool warm = false;
};

std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "uvms-rt: error: " << msg << "\n" << kUsage;
  std::exit(2);
}

double parse_number(const std::string& opt, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x))
    usage_error(opt + ": must be a finite number (got '" + v + "')");
  return x;
}

Args parse_args(int argc, char** argv) {
  Args a;
  const std::vector<std::string> args(argv + 1, argv + argc);
  for (std::size_t k = 0; k < args.size(); ++k) {
    std::string opt = args[k], val;
    const auto eq = opt.find('=');
    bool has_val = false;
    if (opt.rfind("--", 0) == 0 && eq != std::string::npos) {
      val = opt.substr(eq + 1);
      opt = opt.substr(0, eq);
      has_val = true;
    }
    auto value = [&]() -> std::string {
      if (has_val) return val;
      if (k + 1 >= args.size()) usage_error(opt + ": needs a value");
      return args[++k];
    };
    if (opt == "-h" || opt == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (opt == "--version") {
      std::cout << "uvms-rt " UVMS_VERSION "\n";
      std::exit(0);
    } else if (opt == "--scenario") {
      a.scenario = value();
    } else if (opt == "--duration") {
      a.duration = parse_number(opt, value());
      if (!(a.duration > 0.0 && a.duration <= 1e6)) usage_error("--duration: must be in (0, 1e6]");
    } else if (opt == "--rate-hz") {
      a.rate_hz = parse_number(opt, value());
      if (!(a.rate_hz >= 1.0 && a.rate_hz <= 100000.0))
        usage_error("--rate-hz: must be in [1, 100000] (got " + std::to_string(a.rate_hz) + ")");
    } else if (opt == "--mode") {
      a.mode = value();
      if (a.mode != "realtime" && a.mode != "lockstep")
        usage_error("--mode: must be 'realtime' or 'lockstep' (got '" + a.mode + "')");
    } else if (opt == "--plant") {
      a.plant = value();
    } else if (opt == "--log") {
      a.log = value();
    } else if (opt == "--rt") {
      a.rt = value();
    } else if (opt == "--priority") {
      a.priority = static_cast<int>(parse_number(opt, value()));
      if (a.priority < 1 || a.priority > 99) usage_error("--priority: must be in [1, 99]");
    } else if (opt == "--cpu") {
      a.cpu = static_cast<int>(parse_number(opt, value()));
    } else if (opt == "--json") {
      a.json = true;
    } else if (opt == "--plant-timeout-ms") {
      a.plant_timeout_ms = parse_number(opt, value());
      if (!(a.plant_timeout_ms > 0.0)) usage_error("--plant-timeout-ms: must be > 0");
    } else if (opt == "--watchdog-ms") {
      a.watchdog_ms = parse_number(opt, value());
      if (!(a.watchdog_ms > 0.0)) usage_error("--watchdog-ms: must be > 0");
    } else if (opt == "--log-capacity") {
      a.log_capacity = static_cast<std::int64_t>(parse_number(opt, value()));
      if (a.log_capacity < 1) usage_error("--log-capacity: must be >= 1");
    } else if (opt == "--spin-us") {
      a.spin_us = parse_number(opt, value());
      if (!(a.spin_us >= 0.0))
        usage_error("--spin-us: must be >= 0 (got " + json_number(a.spin_us) + ")");
    } else if (opt == "--warm") {
      a.warm = true;
    } else if (opt == "--inject-fault") {
      const std::string f = value();
      const auto at = f.find('@');
      a.fault = f.substr(0, at);
      if (at == std::string::npos || (a.fault != "nan-state" && a.fault != "nan-command"))
        usage_error("--inject-fault: must be nan-state@K or nan-command@K (got '" + f + "')");
      a.fault_cycle = static_cast<std::int64_t>(parse_number(opt, f.substr(at + 1)));
    } else {
      usage_error("unknown argument '" + args[k] + "'");
    }
  }
  if (a.warm && std::llround(a.spin_us * 1e3) < 1)  // a window of at least 1 ns
    usage_error("--warm: needs --spin-us N > 0 (it runs in the spin window before the deadline)");
  return a;
}

/// Percentiles of a sample (nearest rank) [ns].
struct Percentiles {
  double p50 = 0, p99 = 0, p999 = 0, max = 0, mean = 0;
};
Percentiles percentiles(std::vector<std::int64_t> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    const auto idx = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
    return static_cast<double>(v[std::min(idx, v.size() - 1)]);
  };
  p.p50 = at(0.5);
  p.p99 = at(0.99);
  p.p999 = at(0.999);
  p.max = static_cast<double>(v.back());
  double s = 0;
  for (const auto x : v) s += static_cast<double>(x);
  p.mean = s / static_cast<double>(v.size());
  return p;
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}
std::string json_percentiles(const Percentiles& p) {
  return "{\"p50\": " + json_number(p.p50) + ", \"p99\": " + json_number(p.p99) +
         ", \"p999\": " + json_number(p.p999) + ", \"max\": " + json_number(p.max) +
         ", \"mean\": " + json_number(p.mean) + "}";
}

/// Name of the first non-finite field of a state, or "".
std::string non_finite_field(const State& x) {
  auto check = [](const auto& v, const char* name, std::string& out) {
    for (Eigen::Index k = 0; k < v.size() && out.empty(); ++k)
      if (!std::isfinite(v(k)))
        out = std::string(name) + "[" + std::to_string(k) +
              "] = " + (std::isnan(v(k)) ? "nan" : (v(k) > 0 ? "inf" : "-inf"));
  };
  std::string out;
  check(x.p0_W, "p0_W", out);
  check(x.Q0, "Q0", out);
  check(x.nu0, "nu0", out);
  check(x.q, "q", out);
  check(x.qdot, "qdot", out);
  return out;
}

/// The whole run: built before the loop (the only place that allocates).
class Runner {
 public:
  Runner(const Args& a, Scenario cs, std::string scenario_name)
      : args_(a),
        cs_(std::move(cs)),
        name_(std::move(scenario_name)),
        loop_(make_closed_loop(cs_)),
        plant_model_(cs_.plant),
        plant_data_(plant_model_),
        n_(plant_model_.n_links()),
        x_(n_),
        tau_cmd_(VectorX::Zero(n_)),
        tau_zero_(VectorX::Zero(n_)),
        h0_max_(cs_.controller.h0_max),
        tau_max_(cs_.controller.tau_max.size() == n_
                     ? cs_.controller.tau_max
                     : VectorX::Constant(n_, std::numeric_limits<double>::infinity())) {
    period_ns_ = static_cast<std::int64_t>(std::llround(cs_.dt * 1e9));
    spin_ns_ = static_cast<std::int64_t>(std::llround(args_.spin_us * 1e3));
    inject_nan_state_ = args_.fault == "nan-state";
    inject_nan_command_ = args_.fault == "nan-command";
    n_cycles_ = static_cast<std::int64_t>(std::llround(cs_.duration / cs_.dt));
    const std::int64_t cap =
        args_.log_capacity > 0 ? args_.log_capacity : std::min<std::int64_t>(n_cycles_, 1 << 21);
    log_ = std::make_unique<rt::RingLog>(n_, std::max<std::int64_t>(cap, 1));
    sleep_latency_.assign(static_cast<std::size_t>(std::max<std::int64_t>(cap, 1)), 0);
    if (args_.warm) {
      warm_ik_ = std::make_unique<InverseKinematics>(loop_.inverse_kinematics());
      warm_ctrl_ = std::make_unique<AdaptiveController>(loop_.controller());
    }
    const double wd_cycles = args_.watchdog_ms * 1e-3 / cs_.dt;
    watchdog_cycles_ =
        std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(wd_cycles - 1e-9)));
    if (args_.plant == "sim") {
      plant_ = std::make_unique<rt::SimulatorPlant>(loop_.simulator(), cs_.plant_substeps);
    } else {
      const int port = rt::UdpPlant::port_from_url(args_.plant);
      const double timeout_ms =
          args_.plant_timeout_ms > 0 ? args_.plant_timeout_ms : 0.5 * cs_.dt * 1e3;
      auto udp =
          std::make_unique<rt::UdpPlant>(port, n_, static_cast<std::int64_t>(timeout_ms * 1e6));
      udp_ = udp.get();
      plant_ = std::move(udp);
    }
  }

  int run() {
    const bool lockstep = mode() == "lockstep";
    if (udp_ != nullptr) {
      try {
        udp_->handshake(3000000000LL);
      } catch (const std::exception& e) {
        std::cerr << "uvms-rt: error: " << e.what() << "\n";
        return 6;
      }
    }
    rt::RtSetupResult rt_res;
    try {
      rt::RtSetupOptions o;
      o.priority = args_.priority;
      o.cpu = args_.cpu;
      rt_res = rt::realtime_setup(rt::rt_policy_from_string(args_.rt), o);
    } catch (const std::invalid_argument& e) {
      std::cerr << "uvms-rt: error: " << e.what() << "\n";
      return 2;
    } catch (const std::runtime_error& e) {
      std::cerr << "uvms-rt: error: " << e.what() << "\n";
      return 5;
    }
    for (const std::string& w : rt_res.warnings)
      std::cerr << "uvms-rt: warning: --rt try: refused: " << w << " (going on)\n";
    rt_ = rt_res;

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::cerr << "uvms-rt: ready" << std::endl;  // for whoever waits to send SIGINT

    const std::int64_t wall0 = real_.now();
    rt::LoopStats stats;
    auto body = [this](const CycleInfo& c) { return cycle(c); };
    if (lockstep) {
      spin_ns_ = 0;  // virtual time: nothing to wait for, no spin and no warm-up
      warm_ik_.reset();
      warm_ctrl_.reset();
      rt::VirtualClock clock;
      rt::FixedRateLoop<rt::VirtualClock> fr(clock, period_ns_);
      stats = fr.run(n_cycles_, g_stop, body);
    } else {
      rt::MonotonicClock clock;
      rt::FixedRateLoop<rt::MonotonicClock> fr(clock, period_ns_, spin_ns_);
      if (warm_ctrl_ != nullptr)
        stats = fr.run(n_cycles_, g_stop, body, [this] { warm(); });
      else
        stats = fr.run(n_cycles_, g_stop, body);
    }
    const double wall_s = static_cast<double>(real_.now() - wall0) * 1e-9;

    // the final state (after the last command) for the tracking errors
    double t_final = t_;
    if (status_ == Status::Running || status_ == Status::Signal) {
      if (plant_->read_state(stats.cycles, x_, t_final)) t_ = t_final;
    }
    if (udp_ != nullptr) udp_->bye(stats.cycles);
    if (status_ == Status::Running && stats.stopped_by_flag) status_ = Status::Signal;
    if (status_ == Status::Running) status_ = Status::Completed;

    double ep = std::numeric_limits<double>::quiet_NaN(), eo = ep;
    if (x_.p0_W.allFinite() && x_.Q0.allFinite() && x_.q.allFinite()) {
      forward_kinematics(plant_model_, plant_data_, x_.p0_W, x_.Q0, x_.q);
      const Transform& T = plant_data_.T_W[n_ + 1];
      const PoseReference ref = loop_.trajectory().evaluate(t_);
      ep = (ref.p - T.r).norm();
      eo = quat_error(rotation_to_quat(T.R), ref.Q).tail<3>().norm();
    }

    if (!args_.log.empty()) {
      try {
        log_->write(args_.log, meta_json(stats));
      } catch (const std::exception& e) {
        std::cerr << "uvms-rt: error: " << e.what() << "\n";
        return 2;
      }
    }
    summary(stats, wall_s, ep, eo);
    switch (status_) {
      case Status::Fault:
        return 3;
      case Status::Watchdog:
        return 4;
      default:
        return 0;
    }
  }

 private:
  enum class Status { Running, Completed, Signal, Fault, Watchdog };

  std::string mode() const { return args_.mode.empty() ? default_mode : args_.mode; }

  /// --warm, in the spin window before the deadline: the next control computation, dry, on
  /// scratch copies. Copy-assigning the live IK and controller onto same-size copies reads their
  /// whole state (their working set back in the caches) and allocates nothing; the computation
  /// runs the same code on the same numbers (instruction cache, branch predictors). The live
  /// objects, and so the log, are not changed.
  void warm() noexcept {
    *warm_ik_ = loop_.inverse_kinematics();
    *warm_ctrl_ = loop_.controller();
    const PoseReference ref = loop_.trajectory().evaluate(t_ + cs_.dt);
    warm_ctrl_->compute(x_, warm_ik_->step(ref, cs_.dt));
  }

  /// One cycle: read → (checks) → control → saturate → (checks) → write → log. No allocation.
  bool cycle(const CycleInfo& c) noexcept {
    sleep_latency_[static_cast<std::size_t>(log_->recorded() % log_->capacity())] = c.sleep_latency;
    rt::CycleTiming tm;
    tm.wakeup_latency_ns = c.latency;
    tm.period_ns = c.period;
    const bool fresh = plant_->read_state(c.cycle, x_, t_);
    if (inject_nan_state_ && c.cycle == args_.fault_cycle)
      x_.q[0] = std::numeric_limits<double>::quiet_NaN();
    bool go_on = true;
    bool safe = false;
    if (!fresh) {
      tm.flags |= rt::kFlagStateMissing;
      safe = true;
      if (++missing_in_row_ >= watchdog_cycles_ && status_ == Status::Running) {
        status_ = Status::Watchdog;
        fault_cycle_ = c.cycle;
        fault_what_ = "watchdog";  // no allocation here: the message is built after the loop
        go_on = false;
      }
    } else {
      missing_in_row_ = 0;
      if (!loop_.simulator().last_status().ok()) {  // the in-process plant diverged
        safe = true;
        go_on = false;
        status_ = Status::Fault;
        fault_cycle_ = c.cycle;
        fault_what_ = "plant diverged";  // the value is named after the loop
      } else if (!(x_.p0_W.allFinite() && x_.Q0.allFinite() && x_.nu0.allFinite() &&
                   x_.q.allFinite() && x_.qdot.allFinite())) {
        safe = true;
        go_on = false;
        status_ = Status::Fault;
        fault_cycle_ = c.cycle;
        fault_what_ = "non-finite state";  // the field is named after the loop
      }
    }
    if (!safe) {
      const std::int64_t t0 = real_.now();
      loop_.control(x_, t_);
      // the controller's command through the scenario's actuator faults (sim/faults.hpp)
      h0_cmd_ = loop_.h0_command().cwiseMax(-h0_max_).cwiseMin(h0_max_);
      tau_cmd_ = loop_.tau_command().cwiseMax(-tau_max_).cwiseMin(tau_max_);
      tm.controller_ns = real_.now() - t0;
      if (inject_nan_command_ && c.cycle == args_.fault_cycle)
        h0_cmd_[0] = std::numeric_limits<double>::quiet_NaN();
      if (!(h0_cmd_.allFinite() && tau_cmd_.allFinite())) {
        safe = true;
        go_on = false;
        status_ = Status::Fault;
        fault_cycle_ = c.cycle;
        fault_what_ = "non-finite command";
      }
    }
    if (safe) {
      h0_cmd_.setZero();
      tau_cmd_.setZero();
      tm.flags |= rt::kFlagSafeCommand;
      ++safe_commands_;
    }
    // after a fault the in-process plant is not stepped again: the safe command is what a
    // real plant would hold; the external plant receives it
    if (go_on || udp_ != nullptr) plant_->write_command(c.cycle, h0_cmd_, tau_cmd_, safe);
    tm.plant_ns = plant_->plant_ns();
    log_->record(t_, x_, loop_.reference(), loop_.inverse_kinematics().desired(), h0_cmd_, tau_cmd_,
                 loop_.controller(), tm);
    return go_on;
  }

  std::string meta_json(const rt::LoopStats& s) const {
    return "{\"scenario\": " + json_string(name_) + ", \"mode\": " + json_string(mode()) +
           ", \"plant\": " + json_string(args_.plant) + ", \"dt\": " + json_number(cs_.dt) +
           ", \"rate_hz\": " + json_number(1.0 / cs_.dt) +
           ", \"plant_substeps\": " + std::to_string(cs_.plant_substeps) +
           ", \"cycles\": " + std::to_string(s.cycles) +
           ", \"overruns\": " + std::to_string(s.overruns) +
           ", \"rows_dropped\": " + std::to_string(log_->recorded() - log_->size()) +
           ", \"writer\": \"uvms-rt\"}";
  }

  void summary(const rt::LoopStats& s, double wall_s, double ep, double eo) {
    const Percentiles ctrl = percentiles(log_->int_column(0));
    const Percentiles plant = percentiles(log_->int_column(1));
    const Percentiles lat = percentiles(log_->int_column(2));
    std::vector<std::int64_t> sl(
        sleep_latency_.begin(), sleep_latency_.begin() + static_cast<std::ptrdiff_t>(log_->size()));
    if (!sl.empty() && log_->recorded() == log_->size()) sl.erase(sl.begin());  // no sleep
    const Percentiles sleep_lat = percentiles(sl);
    std::vector<std::int64_t> per = log_->int_column(3);
    if (!per.empty() && log_->recorded() == log_->size()) per.erase(per.begin());  // cycle 0
    const Percentiles period = percentiles(per);
    std::string stopped = status_ == Status::Completed ? "completed"
                          : status_ == Status::Signal  ? "signal"
                          : status_ == Status::Fault   ? "fault"
                                                       : "watchdog";
    std::string fault;
    if (status_ == Status::Fault || status_ == Status::Watchdog) {
      std::string what = fault_what_;
      if (what == "non-finite state") what += " (" + non_finite_field(x_) + ")";
      if (what == "plant diverged")
        what += " (" + loop_.simulator().last_status().describe() +
                "; the simulator kept its last finite state)";
      if (what == "watchdog")
        what =
            "watchdog: no state from the plant for " + std::to_string(missing_in_row_) + " cycles";
      std::ostringstream os;
      os << what << " at cycle " << fault_cycle_ << " (t = " << t_
         << " s); safe command sent, loop stopped";
      fault = os.str();
      std::cerr << "uvms-rt: fault: " << fault << "\n";
    }
    const rt::UdpStats us = udp_ != nullptr ? udp_->stats() : rt::UdpStats{};
    if (args_.json) {
      std::ostringstream j;
      j << "{\"cycles\": " << s.cycles << ", \"overruns\": " << s.overruns
        << ", \"mode\": " << json_string(mode()) << ", \"plant\": " << json_string(args_.plant)
        << ", \"scenario\": " << json_string(name_)
        << ", \"rate_hz\": " << json_number(1.0 / cs_.dt)
        << ", \"period_target_ns\": " << period_ns_ << ", \"cycles_planned\": " << n_cycles_
        << ", \"controller_compute_ns\": " << json_percentiles(ctrl)
        << ", \"plant_compute_ns\": " << json_percentiles(plant)
        << ", \"wakeup_latency_ns\": " << json_percentiles(lat)
        << ", \"sleep_latency_ns\": " << json_percentiles(sleep_lat)
        << ", \"spin_us\": " << json_number(static_cast<double>(spin_ns_) / 1e3)
        << ", \"warm\": " << (warm_ctrl_ != nullptr ? "true" : "false")
        << ", \"period_ns\": " << json_percentiles(period)
        << ", \"ee_position_error_final_m\": " << json_number(ep)
        << ", \"ee_orientation_error_final\": " << json_number(eo)
        << ", \"final_time_s\": " << json_number(t_) << ", \"safe_commands\": " << safe_commands_
        << ", \"states_missing\": " << us.states_missing << ", \"states_late\": " << us.states_late
        << ", \"bad_packets\": " << us.bad_packets << ", \"stopped\": " << json_string(stopped)
        << ", \"fault\": " << (fault.empty() ? "null" : json_string(fault))
        << ", \"wall_time_s\": " << json_number(wall_s)
        << ", \"rt\": {\"policy\": " << json_string(args_.rt)
        << ", \"memory_locked\": " << (rt_.memory_locked ? "true" : "false")
        << ", \"sched_fifo\": " << (rt_.fifo ? "true" : "false") << ", \"cpu\": " << rt_.cpu
        << "}, \"log\": " << (args_.log.empty() ? "null" : json_string(args_.log))
        << ", \"log_rows\": " << log_->size() << "}";
      std::cout << j.str() << std::endl;
    } else {
      auto us_ = [](double ns) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.1f", ns / 1000.0);
        return std::string(buf);
      };
      auto line = [&](const char* name, const Percentiles& p) {
        std::cout << "  " << name << " [us]: p50 " << us_(p.p50) << ", p99 " << us_(p.p99)
                  << ", p99.9 " << us_(p.p999) << ", max " << us_(p.max) << "\n";
      };
      std::cout << "uvms-rt: " << name_ << ", " << mode() << ", plant " << args_.plant << ", "
                << json_number(1.0 / cs_.dt) << " Hz: " << s.cycles << " cycles of " << n_cycles_
                << " (" << stopped << "), " << s.overruns << " overruns, wall " << wall_s << " s";
      if (spin_ns_ > 0) std::cout << ", spin " << us_(static_cast<double>(spin_ns_)) << " us";
      if (warm_ctrl_ != nullptr) std::cout << ", warm";
      std::cout << "\n";
      line("controller compute", ctrl);
      line("plant compute     ", plant);
      line("wake-up latency   ", lat);
      if (spin_ns_ > 0) line("sleep latency     ", sleep_lat);
      line("period            ", period);
      std::cout << "  safe commands " << safe_commands_ << ", states missing " << us.states_missing
                << ", late " << us.states_late << "\n";
      std::cout << "  final end-effector error: position " << ep << " m, orientation " << eo
                << "\n";
      if (!args_.log.empty()) std::cout << "  log: " << args_.log << "\n";
    }
  }

 public:
  std::string default_mode = "realtime";

 private:
  Args args_;
  Scenario cs_;
  std::string name_;
  ClosedLoop loop_;
  ChainModel plant_model_;
  ChainData plant_data_;
  int n_;
  State x_;
  double t_ = 0.0;
  Vector6 h0_cmd_ = Vector6::Zero();
  VectorX tau_cmd_, tau_zero_;
  Vector6 h0_max_;
  VectorX tau_max_;
  std::int64_t period_ns_ = 1000000;
  std::int64_t spin_ns_ = 0;
  std::int64_t n_cycles_ = 0;
  std::int64_t watchdog_cycles_ = 1;
  std::int64_t missing_in_row_ = 0;
  std::int64_t safe_commands_ = 0;
  std::int64_t fault_cycle_ = -1;
  const char* fault_what_ = "";
  bool inject_nan_state_ = false, inject_nan_command_ = false;
  Status status_ = Status::Running;
  std::unique_ptr<rt::RingLog> log_;
  std::vector<std::int64_t> sleep_latency_;     // CycleInfo::sleep_latency, indexed like the log
  std::unique_ptr<InverseKinematics> warm_ik_;  // --warm: the scratch copies
  std::unique_ptr<AdaptiveController> warm_ctrl_;
  std::unique_ptr<rt::PlantInterface> plant_;
  rt::UdpPlant* udp_ = nullptr;
  rt::RtSetupResult rt_;
  rt::MonotonicClock real_;
};

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse_args(argc, argv);
  Scenario cs;
  std::string name = "paper";
  std::string mode = "realtime";
  try {
    if (args.scenario.empty()) {
      cs = paper_scenario();
    } else {
#ifdef UVMS_HAVE_YAML
      cs = load_scenario_file(args.scenario);
      name = cs.name;
      mode = cs.mode;
      // its plant interface carries h0, not thrusts: refuse rather than bypass the thrusters
      if (cs.thrusters.active())
        throw std::invalid_argument(args.scenario +
                                    ": thrusters: not supported by uvms-rt yet (layout '" +
                                    cs.thrusters.layout.name + "'); run it with `uvms run`");
#else
      throw std::invalid_argument("--scenario: this uvms-rt was built without yaml-cpp");
#endif
    }
    if (args.rate_hz > 0) cs.dt = 1.0 / args.rate_hz;
    if (args.duration > 0) cs.duration = args.duration;
    if (std::llround(args.spin_us * 1e3) >= std::llround(cs.dt * 1e9)) {
      std::ostringstream os;
      os << "--spin-us: must be less than the period (" << cs.dt * 1e6 << " us at " << 1.0 / cs.dt
         << " Hz) (got " << args.spin_us << ")";
      throw std::invalid_argument(os.str());
    }
    if (cs.duration < cs.dt)
      throw std::invalid_argument("--duration: must be at least one period (got " +
                                  std::to_string(cs.duration) + " s)");
    Runner runner(args, std::move(cs), name);
    runner.default_mode = mode;
    return runner.run();
  } catch (const std::invalid_argument& e) {
    std::cerr << "uvms-rt: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "uvms-rt: error: " << e.what() << "\n";
    return 6;
  }
}
