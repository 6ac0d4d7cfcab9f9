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
/// SIGINT/SIGTERM stop the loop cleanly (exit 0). The cycle itself is rt/cycle.hpp; this file
/// parses the arguments, sets up, runs the loop and reports. --log writes the per-cycle log
/// (sim/cycle_log.hpp) as an NPZ file after the loop (io/cycle_log_npz.hpp).
/// With thrusters (the scenario's thrusters: section, sim/thruster_loop.hpp) the controller
/// allocates h0 to the thrusters every cycle and sends the thrust commands; the in-process
/// plant applies them through its thruster model (with the scenario's thruster faults), the UDP
/// plant receives them in its COMMAND packets (rt/plant_interface.hpp; its thrusters stay
/// healthy: plant faults act on the in-process simulator only). The log and the JSON summary
/// ("allocation": its compute time and iterations) carry the allocator's report.
/// Exit codes: 0 done, 2 bad arguments or scenario, 3 non-finite value, 4 watchdog, 5 --rt
/// require refused, 6 plant unreachable (or it refused the run: another protocol version, chain
/// or thruster count).

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "uvms/dynamics/kinematics.hpp"
#include "uvms/io/cycle_log_npz.hpp"
#include "uvms/rt/cycle.hpp"
#include "uvms/rt/fixed_rate_loop.hpp"
#include "uvms/rt/plant_interface.hpp"
#include "uvms/rt/realtime_setup.hpp"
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
    "  --log FILE          write the per-cycle log (NPZ: numpy.load, uvms.read_log)\n"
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
    "3 non-finite state or command, 4 watchdog, 5 --rt require refused, 6 plant unreachable\n"
    "or refused the run (another chain or thruster count).\n"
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

/// The whole run: built before the loop (the only place that allocates); the cycle itself is
/// rt::RtCycle (rt/cycle.hpp).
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
        m_(loop_.thrusters().active() ? loop_.thrusters().size() : 0) {
    period_ns_ = static_cast<std::int64_t>(std::llround(cs_.dt * 1e9));
    spin_ns_ = static_cast<std::int64_t>(std::llround(args_.spin_us * 1e3));
    n_cycles_ = static_cast<std::int64_t>(std::llround(cs_.duration / cs_.dt));
    const std::int64_t cap = std::max<std::int64_t>(
        args_.log_capacity > 0 ? args_.log_capacity : std::min<std::int64_t>(n_cycles_, 1 << 21),
        1);
    log_ = std::make_unique<CycleLog>(n_, cap, m_);
    // what the log's reader needs to rebuild the model it ran (uvms animate): the scenario file
    // given, and the scenario itself as YAML (the file may change or move after the run)
    scenario_file_ =
        args_.scenario.empty()
            ? "null"
            : json_string(std::filesystem::absolute(args_.scenario).lexically_normal().string());
#ifdef UVMS_HAVE_YAML
    scenario_yaml_ = json_string(scenario_to_yaml(cs_));
#endif
    sleep_latency_.assign(static_cast<std::size_t>(cap), 0);
    if (args_.warm) {
      warm_ik_ = std::make_unique<InverseKinematics>(loop_.inverse_kinematics());
      warm_ctrl_ = std::make_unique<AdaptiveController>(loop_.controller());
      if (loop_.thrusters().active())
        warm_alloc_ = std::make_unique<Allocator>(loop_.thrusters().allocator());
    }
    rt::CycleOptions o;
    o.h0_max = cs_.controller.h0_max;
    o.tau_max = cs_.controller.tau_max;
    const double wd_cycles = args_.watchdog_ms * 1e-3 / cs_.dt;
    o.watchdog_cycles =
        std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(wd_cycles - 1e-9)));
    if (args_.fault == "nan-state") o.inject_nan_state_at = args_.fault_cycle;
    if (args_.fault == "nan-command") o.inject_nan_command_at = args_.fault_cycle;
    if (args_.plant == "sim") {
      plant_ = std::make_unique<rt::SimulatorPlant>(loop_.simulator(), cs_.plant_substeps,
                                                    &loop_.thrusters());
    } else {
      const int port = rt::UdpPlant::port_from_url(args_.plant);
      const double timeout_ms =
          args_.plant_timeout_ms > 0 ? args_.plant_timeout_ms : 0.5 * cs_.dt * 1e3;
      auto udp =
          std::make_unique<rt::UdpPlant>(port, n_, static_cast<std::int64_t>(timeout_ms * 1e6), m_);
      udp_ = udp.get();
      plant_ = std::move(udp);
      o.external_plant = true;
    }
    cycle_ = std::make_unique<rt::RtCycle<rt::MonotonicClock>>(loop_, *plant_, *log_, o, real_);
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
    auto body = [this](const CycleInfo& c) {
      sleep_latency_[static_cast<std::size_t>(log_->recorded() % log_->capacity())] =
          c.sleep_latency;
      return (*cycle_)(c);
    };
    if (lockstep) {
      spin_ns_ = 0;  // virtual time: nothing to wait for, no spin and no warm-up
      warm_ik_.reset();
      warm_ctrl_.reset();
      warm_alloc_.reset();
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

    cycle_->read_final_state(stats.cycles);  // after the last command, for the tracking errors
    if (udp_ != nullptr) udp_->bye(stats.cycles);
    if (cycle_->status() == rt::RunStatus::Running)
      cycle_->set_status(stats.stopped_by_flag ? rt::RunStatus::Signal : rt::RunStatus::Completed);

    const State& x = cycle_->state();
    double ep = std::numeric_limits<double>::quiet_NaN(), eo = ep;
    if (x.p0_W.allFinite() && x.Q0.allFinite() && x.q.allFinite()) {
      forward_kinematics(plant_model_, plant_data_, x.p0_W, x.Q0, x.q);
      const Transform& T = plant_data_.T_W[n_ + 1];
      const PoseReference ref = loop_.trajectory().evaluate(cycle_->time());
      ep = (ref.p - T.r).norm();
      eo = quat_error(rotation_to_quat(T.R), ref.Q).tail<3>().norm();
    }

    const std::string fault = cycle_->fault_message();
    if (!fault.empty()) std::cerr << "uvms-rt: fault: " << fault << "\n";
    const std::string json = summary_json(stats, wall_s, ep, eo, fault);
    if (!args_.log.empty()) {
      try {
        io::write_cycle_log(*log_, args_.log, meta_json(stats, json));
      } catch (const std::exception& e) {
        std::cerr << "uvms-rt: error: " << e.what() << "\n";
        return 2;
      }
    }
    if (args_.json)
      std::cout << json << std::endl;
    else
      summary_text(stats, wall_s, ep, eo);
    switch (cycle_->status()) {
      case rt::RunStatus::Fault:
        return 3;
      case rt::RunStatus::Watchdog:
        return 4;
      default:
        return 0;
    }
  }

 private:
  std::string mode() const { return args_.mode.empty() ? default_mode : args_.mode; }

  /// --warm, in the spin window before the deadline: the next control computation, dry, on
  /// scratch copies. Copy-assigning the live IK and controller onto same-size copies reads their
  /// whole state (their working set back in the caches) and allocates nothing; the computation
  /// runs the same code on the same numbers (instruction cache, branch predictors). The live
  /// objects, and so the log, are not changed. With thrusters the allocator too: a scratch
  /// copy of the live stage (its warm start included; same sizes, so the copy allocates
  /// nothing) allocates the dry h₀; the live allocator's warm start is not touched.
  void warm() noexcept {
    *warm_ik_ = loop_.inverse_kinematics();
    *warm_ctrl_ = loop_.controller();
    const PoseReference ref = loop_.trajectory().evaluate(cycle_->time() + cs_.dt);
    warm_ctrl_->compute(cycle_->state(), warm_ik_->step(ref, cs_.dt));
    if (warm_alloc_ != nullptr) {
      *warm_alloc_ = loop_.thrusters().allocator();
      (void)warm_alloc_->allocate(warm_ctrl_->h0());
    }
  }

  std::string stopped() const {
    switch (cycle_->status()) {
      case rt::RunStatus::Completed:
        return "completed";
      case rt::RunStatus::Signal:
        return "signal";
      case rt::RunStatus::Fault:
        return "fault";
      default:
        return "watchdog";
    }
  }

  /// The log's writer meta: the run's figures, the version and the summary.
  std::string meta_json(const rt::LoopStats& s, const std::string& summary) const {
    return "{\"scenario\": " + json_string(name_) + ", \"mode\": " + json_string(mode()) +
           ", \"plant\": " + json_string(args_.plant) + ", \"dt\": " + json_number(cs_.dt) +
           ", \"rate_hz\": " + json_number(1.0 / cs_.dt) +
           ", \"plant_substeps\": " + std::to_string(cs_.plant_substeps) +
           ", \"cycles\": " + std::to_string(s.cycles) +
           ", \"overruns\": " + std::to_string(s.overruns) +
           ", \"rows_dropped\": " + std::to_string(log_->recorded() - log_->size()) +
           ", \"writer\": \"uvms-rt\", \"uvms_version\": " + json_string(UVMS_VERSION) +
           ", \"scenario_file\": " + scenario_file_ + ", \"scenario_yaml\": " + scenario_yaml_ +
           ", \"summary\": " + summary + "}";
  }

  /// Percentiles of the retained rows of an integer column, without its first row when the
  /// whole run is retained and `skip_first` (cycle 0 has no period, no sleep).
  Percentiles column_percentiles(const char* name, bool skip_first) const {
    std::vector<std::int64_t> v =
        log_->column<std::int64_t>(static_cast<std::size_t>(cycle_column_index(name)));
    if (skip_first && !v.empty() && log_->recorded() == log_->size()) v.erase(v.begin());
    return percentiles(std::move(v));
  }
  /// Percentiles of an allocator column over the cycles that allocated (not the safe ones).
  Percentiles allocation_percentiles(const char* name) const {
    const std::vector<std::int64_t> v =
        log_->column<std::int64_t>(static_cast<std::size_t>(cycle_column_index(name)));
    const std::vector<std::int64_t> flags =
        log_->column<std::int64_t>(static_cast<std::size_t>(cycle_column_index("flags")));
    std::vector<std::int64_t> kept;
    for (std::size_t k = 0; k < v.size(); ++k)
      if ((flags[k] & kFlagSafeCommand) == 0) kept.push_back(v[k]);
    return percentiles(std::move(kept));
  }
  /// Cycles (allocated, retained rows) whose column `name` is nonzero.
  std::int64_t allocation_count(const char* name, bool nonzero) const {
    const std::vector<std::int64_t> v =
        log_->column<std::int64_t>(static_cast<std::size_t>(cycle_column_index(name)));
    const std::vector<std::int64_t> flags =
        log_->column<std::int64_t>(static_cast<std::size_t>(cycle_column_index("flags")));
    std::int64_t k = 0;
    for (std::size_t r = 0; r < v.size(); ++r)
      if ((flags[r] & kFlagSafeCommand) == 0 && (v[r] != 0) == nonzero) ++k;
    return k;
  }
  /// The summary's "allocation" object (null for the ideal actuator).
  std::string allocation_json() const {
    if (m_ == 0) return "null";
    return "{\"thrusters\": " + std::to_string(m_) +
           ", \"compute_ns\": " + json_percentiles(allocation_percentiles("allocation_ns")) +
           ", \"iterations\": " + json_percentiles(allocation_percentiles("alloc_iterations")) +
           ", \"limited_cycles\": " + std::to_string(allocation_count("dofs_limited", true)) +
           ", \"not_converged\": " + std::to_string(allocation_count("alloc_converged", false)) +
           "}";
  }

  Percentiles sleep_percentiles() const {
    std::vector<std::int64_t> sl(
        sleep_latency_.begin(), sleep_latency_.begin() + static_cast<std::ptrdiff_t>(log_->size()));
    if (!sl.empty() && log_->recorded() == log_->size()) sl.erase(sl.begin());  // no sleep
    return percentiles(std::move(sl));
  }

  std::string summary_json(const rt::LoopStats& s, double wall_s, double ep, double eo,
                           const std::string& fault) const {
    const rt::UdpStats us = udp_ != nullptr ? udp_->stats() : rt::UdpStats{};
    std::ostringstream j;
    j << "{\"cycles\": " << s.cycles << ", \"overruns\": " << s.overruns
      << ", \"mode\": " << json_string(mode()) << ", \"plant\": " << json_string(args_.plant)
      << ", \"scenario\": " << json_string(name_) << ", \"rate_hz\": " << json_number(1.0 / cs_.dt)
      << ", \"period_target_ns\": " << period_ns_ << ", \"cycles_planned\": " << n_cycles_
      << ", \"controller_compute_ns\": "
      << json_percentiles(column_percentiles("controller_ns", false))
      << ", \"allocation\": " << allocation_json()
      << ", \"plant_compute_ns\": " << json_percentiles(column_percentiles("plant_ns", false))
      << ", \"wakeup_latency_ns\": "
      << json_percentiles(column_percentiles("wakeup_latency_ns", false))
      << ", \"sleep_latency_ns\": " << json_percentiles(sleep_percentiles())
      << ", \"spin_us\": " << json_number(static_cast<double>(spin_ns_) / 1e3)
      << ", \"warm\": " << (warm_ctrl_ != nullptr ? "true" : "false")
      << ", \"period_ns\": " << json_percentiles(column_percentiles("period_ns", true))
      << ", \"ee_position_error_final_m\": " << json_number(ep)
      << ", \"ee_orientation_error_final\": " << json_number(eo)
      << ", \"final_time_s\": " << json_number(cycle_->time())
      << ", \"safe_commands\": " << cycle_->safe_commands()
      << ", \"states_missing\": " << us.states_missing << ", \"states_late\": " << us.states_late
      << ", \"bad_packets\": " << us.bad_packets << ", \"stopped\": " << json_string(stopped())
      << ", \"fault\": " << (fault.empty() ? "null" : json_string(fault))
      << ", \"wall_time_s\": " << json_number(wall_s)
      << ", \"rt\": {\"policy\": " << json_string(args_.rt)
      << ", \"memory_locked\": " << (rt_.memory_locked ? "true" : "false")
      << ", \"sched_fifo\": " << (rt_.fifo ? "true" : "false") << ", \"cpu\": " << rt_.cpu
      << "}, \"log\": " << (args_.log.empty() ? "null" : json_string(args_.log))
      << ", \"log_rows\": " << log_->size() << "}";
    return j.str();
  }

  void summary_text(const rt::LoopStats& s, double wall_s, double ep, double eo) const {
    const rt::UdpStats us = udp_ != nullptr ? udp_->stats() : rt::UdpStats{};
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
              << " (" << stopped() << "), " << s.overruns << " overruns, wall " << wall_s << " s";
    if (spin_ns_ > 0) std::cout << ", spin " << us_(static_cast<double>(spin_ns_)) << " us";
    if (warm_ctrl_ != nullptr) std::cout << ", warm";
    std::cout << "\n";
    line("controller compute", column_percentiles("controller_ns", false));
    if (m_ > 0) {
      line("  of it allocation", allocation_percentiles("allocation_ns"));
      const Percentiles it = allocation_percentiles("alloc_iterations");
      std::cout << "  allocation to " << m_ << " thrusters: iterations p50 " << it.p50 << ", p99 "
                << it.p99 << ", max " << it.max << "; limited cycles "
                << allocation_count("dofs_limited", true) << ", not converged "
                << allocation_count("alloc_converged", false) << "\n";
    }
    line("plant compute     ", column_percentiles("plant_ns", false));
    line("wake-up latency   ", column_percentiles("wakeup_latency_ns", false));
    if (spin_ns_ > 0) line("sleep latency     ", sleep_percentiles());
    line("period            ", column_percentiles("period_ns", true));
    std::cout << "  safe commands " << cycle_->safe_commands() << ", states missing "
              << us.states_missing << ", late " << us.states_late << "\n";
    std::cout << "  final end-effector error: position " << ep << " m, orientation " << eo << "\n";
    if (!args_.log.empty()) std::cout << "  log: " << args_.log << "\n";
  }

 public:
  std::string default_mode = "realtime";

 private:
  Args args_;
  Scenario cs_;
  std::string name_;
  std::string scenario_file_;           // JSON: the --scenario file's absolute path, or null
  std::string scenario_yaml_ = "null";  // JSON: the scenario run, as YAML (null without yaml-cpp)
  ClosedLoop loop_;
  ChainModel plant_model_;
  ChainData plant_data_;
  int n_;
  int m_;  // thrusters (0: the ideal actuator)
  std::int64_t period_ns_ = 1000000;
  std::int64_t spin_ns_ = 0;
  std::int64_t n_cycles_ = 0;
  std::unique_ptr<CycleLog> log_;
  std::vector<std::int64_t> sleep_latency_;     // CycleInfo::sleep_latency, indexed like the log
  std::unique_ptr<InverseKinematics> warm_ik_;  // --warm: the scratch copies
  std::unique_ptr<AdaptiveController> warm_ctrl_;
  std::unique_ptr<Allocator> warm_alloc_;  // --warm with thrusters
  std::unique_ptr<rt::PlantInterface> plant_;
  rt::UdpPlant* udp_ = nullptr;
  rt::RtSetupResult rt_;
  rt::MonotonicClock real_;
  std::unique_ptr<rt::RtCycle<rt::MonotonicClock>> cycle_;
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
