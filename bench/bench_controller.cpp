/// @file
/// The controller's cost (paper Sec. 3, Eqs. (10)-(18)) next to Pinocchio in one process, with the
/// harness of timing.hpp (method: bench/README.md). Usage:
///
///     uvms_bench_controller [--quick] [--json FILE] [--runs N] [--samples N] [--target-us T]
///                           [--sim-time S] [--chains N,N,...] [--only PATTERN,...]
///                           [--samples-out FILE] [--cold CALLS --evict-kb KB]
///                           [--upper keep|dirty|clean]
///     uvms_bench_controller --count-flops N   (under valgrind --tool=flopgrind: flop counts)
///     uvms_bench_controller --callgrind N [--only PATTERN,...]
///         (under valgrind --tool=callgrind: one dump per kernel of N calls, after one warm call,
///          named KERNEL@MODEL; instructions per call = the dump's Ir / N)
///
/// Kernels, per model (the case study and the NPS AUV II with chains of 1..64 links):
///  - uvms_control_step: AdaptiveController::step (compute + adapt), paper configuration;
///  - uvms_control_compute: AdaptiveController::compute alone (no update law);
///  - uvms_inverse_kinematics_step: InverseKinematics::step (ArmOnly CLIK with DLS);
///  - uvms_control_ik_step: InverseKinematics::step followed by AdaptiveController::step;
///  - pinocchio_rnea_ctrl: pinocchio::rnea on the dry model, timed in this run;
///  - pinocchio_joint_space_law(_nosolve): the classical whole-system model-based law
///    τ = M(q)(ζ̇_d + K_d ė + K_p e) + b(q, ζ) on Pinocchio's CRBA and RNEA, with (without) the
///    LLT factorisation of the (6+n)² mass matrix and one solve;
/// and on the case study only uvms_closed_loop_step (ClosedLoop::step: trajectory, IK, control,
/// one RK4 plant step) and uvms_simulator_step (Simulator::step, the C++ side of Python's
/// Simulator.step()). Two probes measure the machine's scalar peak: fma_probe (independent
/// vfmadd213sd on 12 accumulators) and muladd_probe (mulsd + addsd, what the -O3 build without
/// -march emits). Once per run, the whole case study (30 s at 1 kHz, ClosedLoop::run) is timed.
///
/// Before timing: Pinocchio's RNEA must equal uvms::inverse_dynamics on the dry model, and the
/// joint-space law must equal pinocchio::rnea(q, ζ, a_cmd), to 1e-9 relative (else exit 2).

#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#if defined(__has_include)
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define UVMS_BENCH_HAVE_CALLGRIND 1
#endif
#endif
#ifndef UVMS_BENCH_HAVE_CALLGRIND
#define UVMS_BENCH_HAVE_CALLGRIND 0
#endif

#include "peers.hpp"
#include "timing.hpp"
#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/uvms.hpp"  // does not include control/ and sim/{paper,closed_loop}

#ifndef UVMS_BENCH_CXX_FLAGS
#define UVMS_BENCH_CXX_FLAGS "unknown"
#endif

namespace {

using uvms::Matrix3;
using uvms::State;
using uvms::Vector3;
using uvms::Vector4;
using uvms::Vector6;
using uvms::VectorX;
using uvms_bench::Kernel;
using uvms_bench::Summary;

constexpr std::size_t kPool = 16;  // states cycled through, so consecutive calls differ
constexpr double kVerifyTol = 1e-9;
constexpr double kDt = 1e-3;  // control period of the case study [s]

// ------------------------------------------------------------------------------------------------
// Options

struct Options {
  bool quick = false;
  std::string json;
  long count_flops = 0;  // > 0: the flop-count mode (timing.hpp count_flops) with that many calls
  long callgrind = 0;    // > 0: the callgrind mode (one dump per kernel) with that many calls
  int runs = 5;
  int samples = 31;
  double target_ns = 5e5;         // 0.5 ms per sample
  double sim_time = NAN;          // the whole case study [s]; default: its duration
  std::vector<int> chains;        // chain lengths; empty: those of the mode (chain_lengths)
  std::vector<std::string> only;  // kept kernels: "name@model" contains one of these; empty: all
  std::string samples_out;        // every sample, in the order taken (CSV); empty: none
  int cold = 0;           // > 0: the cold-call diagnostics (timing.hpp cold_calls), that many calls
  double evict_kb = 0.0;  // the eviction before them [KiB]
};

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

[[noreturn]] void usage(const std::string& why) {
  std::cerr
      << "uvms_bench_controller: " << why << "\n"
      << "usage: uvms_bench_controller [--quick] [--json FILE] [--runs N] [--samples N]\n"
      << "                             [--target-us T] [--sim-time S] [--chains N,N,...]\n"
      << "                             [--only PATTERN,...] [--samples-out FILE]\n"
      << "                             [--cold CALLS --evict-kb KB] [--upper keep|dirty|clean]\n"
      << "       valgrind --tool=flopgrind uvms_bench_controller --count-flops N  (run.py)\n"
      << "       valgrind --tool=callgrind uvms_bench_controller --callgrind N [--only ...]\n";
  std::exit(64);
}

Options parse_options(int argc, char** argv) {
  Options o;
  bool runs_set = false, samples_set = false, target_set = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--quick") {
      o.quick = true;
    } else if (a == "--count-flops") {
      o.count_flops = std::stol(value());
      if (o.count_flops < 1) usage("--count-flops needs a count >= 1");
    } else if (a == "--callgrind") {
      o.callgrind = std::stol(value());
      if (o.callgrind < 1) usage("--callgrind needs a count >= 1");
    } else if (a == "--json") {
      o.json = value();
    } else if (a == "--runs") {
      o.runs = std::stoi(value());
      runs_set = true;
    } else if (a == "--samples") {
      o.samples = std::stoi(value());
      samples_set = true;
    } else if (a == "--target-us") {
      o.target_ns = 1e3 * std::stod(value());
      target_set = true;
    } else if (a == "--sim-time") {
      o.sim_time = std::stod(value());
    } else if (a == "--chains") {
      for (const std::string& c : split_commas(value())) o.chains.push_back(std::stoi(c));
      for (const int c : o.chains)
        if (c < 1) usage("--chains needs link counts >= 1");
    } else if (a == "--only") {
      o.only = split_commas(value());
    } else if (a == "--samples-out") {
      o.samples_out = value();
    } else if (a == "--upper") {
      const std::string u = value();
      if (u == "keep") {
        uvms_bench::g_upper = uvms_bench::Upper::Keep;
      } else if (u == "dirty") {
        uvms_bench::g_upper = uvms_bench::Upper::Dirty;
      } else if (u == "clean") {
        uvms_bench::g_upper = uvms_bench::Upper::Clean;
      } else {
        usage("--upper needs keep, dirty or clean");
      }
    } else if (a == "--cold") {
      o.cold = std::stoi(value());
      if (o.cold < 1) usage("--cold needs a call count >= 1");
    } else if (a == "--evict-kb") {
      o.evict_kb = std::stod(value());
      if (!(o.evict_kb >= 0.0)) usage("--evict-kb needs a size >= 0");
    } else if (a == "-h" || a == "--help") {
      usage("help");
    } else {
      usage("unknown argument '" + a + "'");
    }
  }
  if (o.quick) {
    if (!runs_set) o.runs = 2;
    if (!samples_set) o.samples = 5;
    if (!target_set) o.target_ns = 2e5;
  }
  if (std::isnan(o.sim_time)) o.sim_time = uvms::paper_scenario().duration;
  if (o.runs < 1 || o.samples < 1 || !(o.target_ns > 0.0) || !(o.sim_time > 0.0))
    usage("runs, samples, target, sim-time > 0");
  return o;
}

std::vector<int> chain_lengths(bool quick) {
  if (quick) return {1, 6, 8, 64};
  return {1, 2, 4, 6, 8, 16, 32, 64};
}

// ------------------------------------------------------------------------------------------------
// Flop count of AdaptiveController::step (compute + adapt) by analysis, paper configuration
// (feed-forward off, adaptation on for every body, no finite saturation limits). Multiplies and
// adds counted one flop each, from the code as written (K_v s and K_θ⁻¹ Yᵀ s take the diagonal
// path: Eq. (20)'s gains are diagonal, see BodyController); operations on the structural zeros
// and ones of Identity()/skew() and comparisons (clamps, projection, the quaternion sign test)
// are not counted; sin/cos are listed apart (1 sincos per link in dh_transform: cos/sin α are
// cached by ChainModel) and not counted as flops. Primitives: cross product 9, 3×3
// matrix-vector 15, 3×3 matrix-matrix 45, Transform composition 63,
// transport_twist / transport_wrench 42 each. bench/README.md explains every entry.

struct FlopBlock {
  const char* name;
  const char* where;
  long per_call;  // once per step
  long per_link;  // times n
  long per_body;  // times n + 1
};

const std::vector<FlopBlock>& control_step_flop_blocks() {
  static const std::vector<FlopBlock> blocks = {
      {"fk_vehicle_rotation", "R_0 = quat_to_rotation(Q0)", 28, 0, 0},
      {"fk_dh_transform", "joint_transform: dh_transform (+ 1 sincos per link)", 0, 7, 0},
      {"fk_mount", "joint_transform: mount * A_1", 63, 0, 0},
      {"fk_rotation", "R_i = R_{i-1} R_{i-1,i} (rotations only: the law needs no positions)", 0, 45,
       0},
      {"e0_quat_error", "Eq. (11): quat_error = Q0^-1 (x) Q_d0", 28, 0, 0},
      {"e0_rotation", "Eq. (11): quat_to_rotation(Q_err)", 28, 0, 0},
      {"e0_position", "Eq. (11): R0^T (p_d - p)", 18, 0, 0},
      {"nu_d0", "desired twist to the actual frame: R_err nu_d0 (two 3-vectors)", 30, 0, 0},
      {"nu_ref0", "Eq. (10): nu_ref0 = nu_d0 + Lambda0 e0", 12, 0, 0},
      {"s0", "Eq. (12): s_0 = nu_ref0 - nu_0", 6, 0, 0},
      {"qdot_ref", "Eq. (10): qdot_ref = qdot_d + lambda (q_d - q)", 0, 3, 0},
      {"s_q", "Eq. (12): s_q = qdot_ref - qdot", 0, 1, 0},
      {"s_transport", "Eqs. (2), (10), (12): s_i = U^T s_{i-1} (one recursion for s)", 0, 42, 0},
      {"s_joint_axis", "Eqs. (2), (10), (12): += s_q z_i", 0, 12, 0},
      {"regressor_times", "Eq. (13)-(14): Y(R) theta_hat", 0, 0, 42},
      {"K_v_s", "Eq. (13): += K_v s (diagonal K_v)", 0, 0, 12},
      {"transport_wrench", "Eq. (15): U h_c,i+1 and the sum", 0, 48, 0},
      {"tau", "Eq. (17): z^T h_c (6-vector dot)", 0, 11, 0},
      {"regressor_transpose_times", "Eq. (16): Y(R)^T s", 0, 0, 39},
      {"K_theta_inv", "Eq. (16): K_theta^-1 (Y^T s) (diagonal K_theta)", 0, 0, 9},
      {"theta_euler", "Eq. (16): theta_hat += dt theta_dot", 0, 0, 18},
  };
  return blocks;
}

long control_step_flops(int n) {
  long f = 0;
  for (const FlopBlock& b : control_step_flop_blocks())
    f += b.per_call + b.per_link * n + b.per_body * (n + 1);
  return f;
}

/// "a n + b" of control_step_flops.
std::pair<long, long> control_step_flop_formula() {
  const long b = control_step_flops(0);
  return {control_step_flops(1) - b, b};
}

// ------------------------------------------------------------------------------------------------
// Peak probes: independent scalar multiply-adds on 12 accumulators (enough to cover the latency
// of the FMA units: 4-5 cycles × 2 per cycle on current x86-64), in inline assembly so that the
// compiler can neither vectorise nor contract them. One call = kProbeIters × 12 operations.
// The loop over kProbeIters is inside the assembly too: with one asm statement per round the
// compiler stored the 12 accumulators to the stack after every round, and that capped the probe
// at a third of the FMA peak (5.2 instead of 14.5 Gflop/s on the Zen 4 VM of bench/README.md).

constexpr int kProbeIters = 64;
constexpr int kProbeAcc = 12;
constexpr double kProbeFlopsPerCall = 2.0 * kProbeIters * kProbeAcc;  // FMA or mul + add = 2

bool have_fma() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  return __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define UVMS_BENCH_X86_PROBES 1
// acc = a * acc + b (vfmadd213sd: dst = src2 * dst + src3; AT&T operands reversed)
#define UVMS_FMA(k) "vfmadd213sd %[b], %[a], %[x" #k "]\n\t"
#define UVMS_MULADD(k) "mulsd %[a], %[x" #k "]\n\taddsd %[b], %[x" #k "]\n\t"
#define UVMS_PROBE_BODY(OP) \
  OP(0) OP(1) OP(2) OP(3) OP(4) OP(5) OP(6) OP(7) OP(8) OP(9) OP(10) OP(11)
// kProbeIters rounds: the counter and the 12 accumulators stay in registers throughout
#define UVMS_PROBE_LOOP(OP) \
  "mov %[iters], %[n]\n\t" \
  "1:\n\t" UVMS_PROBE_BODY(OP) "dec %[n]\n\t" \
  "jnz 1b\n\t"
#define UVMS_PROBE_OPERANDS                                                              \
  : [x0] "+x"(x[0]), [x1] "+x"(x[1]), [x2] "+x"(x[2]), [x3] "+x"(x[3]), [x4] "+x"(x[4]),      \
    [x5] "+x"(x[5]), [x6] "+x"(x[6]), [x7] "+x"(x[7]), [x8] "+x"(x[8]), [x9] "+x"(x[9]),      \
    [x10] "+x"(x[10]), [x11] "+x"(x[11]), [n] "=&r"(counter)                                  \
  : [a] "x"(a), [b] "x"(b), [iters] "i"(kProbeIters)                                         \
  : "cc"
#else
#define UVMS_BENCH_X86_PROBES 0
#endif

/// `fma`: vfmadd213sd (needs the FMA extension); otherwise mulsd + addsd.
void probe_batch(std::size_t iters, bool fma) {
  double x[kProbeAcc];
  for (int k = 0; k < kProbeAcc; ++k) x[k] = 0.5 + 0.01 * k;
  const double a = 0.999999, b = 1e-6;  // x → b / (1 − a) = 1: no overflow, no denormals
#if UVMS_BENCH_X86_PROBES
  long counter = 0;
  for (std::size_t c = 0; c < iters; ++c) {
    if (fma) {
      asm volatile(UVMS_PROBE_LOOP(UVMS_FMA) UVMS_PROBE_OPERANDS);
    } else {
      asm volatile(UVMS_PROBE_LOOP(UVMS_MULADD) UVMS_PROBE_OPERANDS);
    }
  }
#else
  (void)fma;
  for (std::size_t c = 0; c < iters; ++c)
    for (int i = 0; i < kProbeIters; ++i)
      for (int k = 0; k < kProbeAcc; ++k) {
        x[k] = a * x[k] + b;
        uvms_bench::do_not_optimize(x[k]);
      }
#endif
  double s = 0.0;
  for (int k = 0; k < kProbeAcc; ++k) s += x[k];
  uvms_bench::sink(s);
}

// ------------------------------------------------------------------------------------------------
// States

double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

Vector3 random3(std::mt19937& rng, double s) {
  return Vector3(uniform(rng, -s, s), uniform(rng, -s, s), uniform(rng, -s, s));
}

Vector6 random6(std::mt19937& rng, double s) {
  Vector6 v;
  for (int k = 0; k < 6; ++k) v[k] = uniform(rng, -s, s);
  return v;
}

VectorX randomX(std::mt19937& rng, Eigen::Index n, double s) {
  VectorX v(n);
  for (Eigen::Index k = 0; k < n; ++k) v[k] = uniform(rng, -s, s);
  return v;
}

Vector4 perturbed_quat(std::mt19937& rng, const Vector4& Q, double s) {
  Vector4 P = Q + s * Vector4(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1),
                              uniform(rng, -1, 1));
  return P / P.norm();
}

[[maybe_unused]] double rel_err(const VectorX& a, const VectorX& ref) {
  return (a - ref).norm() / std::max(ref.norm(), 1e-300);
}

// ------------------------------------------------------------------------------------------------
// One model size with everything the kernels need (stable address: kernels capture pointers).

struct Models {
  int n = 0;
  std::string name;
  uvms::ChainParameters params, dry_params;
  std::unique_ptr<uvms::ChainModel> model;
  uvms::ControllerConfig config;
  std::unique_ptr<uvms::AdaptiveController> ctrl, ctrl_compute, ctrl_ik;
  std::unique_ptr<uvms::InverseKinematics> ik, ik_alone;
  std::vector<State> states;
  std::vector<uvms::Desired> desired;
  std::vector<uvms::PoseReference> refs;
  std::map<std::string, double> verification;
#if UVMS_BENCH_HAVE_PINOCCHIO
  pinocchio::Model pin;
  std::unique_ptr<pinocchio::Data> pin_data, law_data;
  std::vector<Eigen::VectorXd> pin_q, pin_v, pin_a, zeta_d, zeta_d_dot;
  Eigen::VectorXd Kp, Kd, e, a_cmd, tau, y, zero;
  std::unique_ptr<Eigen::LLT<Eigen::MatrixXd, Eigen::Upper>> llt;
#endif
};

/// Gains of the joint-space law: the case-study gains Λ of Eq. (20) as the position gain, and a
/// critically damped velocity gain (K_d = 2 √K_p): the values do not change the cost.
[[maybe_unused]] void joint_space_gains(int n, Eigen::VectorXd& Kp, Eigen::VectorXd& Kd) {
  Kp = Eigen::VectorXd::Constant(6 + n, 0.9);
  Kp.head<3>().setConstant(0.4);
  Kp.segment<3>(3).setConstant(0.6);
  Kd = 2.0 * Kp.cwiseSqrt();
}

std::unique_ptr<Models> build_models(const uvms::ChainParameters& params, std::mt19937& rng) {
  auto m = std::make_unique<Models>();
  const int n = static_cast<int>(params.joints.size());
  m->n = n;
  m->params = params;
  m->dry_params = uvms::make_dry(m->params);
  m->name = m->params.name;
  m->model = std::make_unique<uvms::ChainModel>(m->params);
  m->config = uvms::paper_controller_config(*m->model);
  m->ctrl = std::make_unique<uvms::AdaptiveController>(*m->model, m->config);
  m->ctrl_compute = std::make_unique<uvms::AdaptiveController>(*m->model, m->config);
  m->ctrl_ik = std::make_unique<uvms::AdaptiveController>(*m->model, m->config);
  // the case study's IK (ArmOnly, K_p = K_o = 20 1/s); the second platform's 4-joint arm cannot
  // hold a 6-D pose alone, so its scenario (scenarios/bluerov2_alpha5.yaml) uses WholeSystem,
  // with the Alpha's 0.5 rad/s as qdot_max (its other IK entries are the defaults)
  uvms::IkConfig ik_config;
  const bool bluerov = m->name == "bluerov2_alpha5";
  if (bluerov) {
    ik_config.mode = uvms::IkMode::WholeSystem;
    ik_config.qdot_max = 0.5;
  }
  m->ik = std::make_unique<uvms::InverseKinematics>(*m->model, ik_config);
  m->ik_alone = std::make_unique<uvms::InverseKinematics>(*m->model, ik_config);

  // base state: the case study's initial posture for the paper model, the scenario's for the
  // second platform, else a random one; the pool is that state perturbed, with desired motions
  // and end-effector references near it
  State base(n);
  if (m->name == "paper") {
    base = uvms::paper_scenario().initial;
  } else if (bluerov) {
    base.q = Vector4(3.141592653589793, 1.0, 2.0, 1.5);  // the scenario's posture q0
  } else {
    base.q = randomX(rng, n, 1.0);
  }
  base.p0_W = Vector3(1.0, -2.0, 10.0);
  base.Q0 = perturbed_quat(rng, uvms::quat_identity(), 0.1);
  m->ik->reset(base.p0_W, base.Q0, base.q);
  m->ik_alone->reset(base.p0_W, base.Q0, base.q);
  const uvms::Pose ee = m->ik->end_effector_pose();
  for (std::size_t s = 0; s < kPool; ++s) {
    State x = base;
    x.p0_W += random3(rng, 0.01);
    x.Q0 = perturbed_quat(rng, base.Q0, 0.01);
    x.nu0 = random6(rng, 0.05);
    x.q += randomX(rng, n, 0.01);
    x.qdot = randomX(rng, n, 0.05);
    m->states.push_back(x);
    uvms::Desired d(n);
    d.p0_W = base.p0_W + random3(rng, 0.01);
    d.Q0 = perturbed_quat(rng, base.Q0, 0.01);
    d.nu0 = random6(rng, 0.01);
    d.nu0_dot = random6(rng, 0.01);
    d.q = base.q + randomX(rng, n, 0.01);
    d.qdot = randomX(rng, n, 0.05);
    d.qddot = randomX(rng, n, 0.05);
    m->desired.push_back(d);
    uvms::PoseReference r;
    r.p = ee.p + random3(rng, 0.005);
    r.Q = perturbed_quat(rng, ee.Q, 0.005);
    r.v = random3(rng, 0.05);
    r.a = random3(rng, 0.05);
    r.omega = random3(rng, 0.01);
    r.omega_dot = random3(rng, 0.01);
    m->refs.push_back(r);
  }
#if UVMS_BENCH_HAVE_PINOCCHIO
  m->pin = uvms_bench::build_pinocchio_model(m->dry_params);
  m->pin_data = std::make_unique<pinocchio::Data>(m->pin);
  m->law_data = std::make_unique<pinocchio::Data>(m->pin);
  for (std::size_t s = 0; s < kPool; ++s) {
    Eigen::VectorXd q, v;
    uvms_bench::to_pinocchio_state(m->states[s], q, v);
    m->pin_q.push_back(q);
    m->pin_v.push_back(v);
    m->pin_a.push_back(randomX(rng, 6 + n, 0.5));
    Eigen::VectorXd zd(6 + n), zdd(6 + n);
    zd << m->desired[s].nu0, m->desired[s].qdot;
    zdd << m->desired[s].nu0_dot, m->desired[s].qddot;
    m->zeta_d.push_back(zd);
    m->zeta_d_dot.push_back(zdd);
  }
  joint_space_gains(n, m->Kp, m->Kd);
  m->e = Eigen::VectorXd::Zero(6 + n);
  m->a_cmd = Eigen::VectorXd::Zero(6 + n);
  m->tau = Eigen::VectorXd::Zero(6 + n);
  m->y = Eigen::VectorXd::Zero(6 + n);
  m->zero = Eigen::VectorXd::Zero(6 + n);
  m->llt = std::make_unique<Eigen::LLT<Eigen::MatrixXd, Eigen::Upper>>(6 + n);
#endif
  return m;
}

// ------------------------------------------------------------------------------------------------
// The joint-space law τ = M(q)(ζ̇_d + K_d ė + K_p e) + b(q, ζ) for the whole system, on Pinocchio
// (dry model): e = [e₀ of Eq. (11); q_d − q], ė = ζ_d − ζ. With `solve`, also the LLT of M and
// one solve (y = M⁻¹ b): the O((6+n)³) factorisation any model-based whole-system law pays as soon
// as it needs M⁻¹ (task-space form, dynamically consistent inverse, acceleration prediction).

#if UVMS_BENCH_HAVE_PINOCCHIO
inline double joint_space_law(Models& m, std::size_t s, bool solve) {
  const int n = m.n;
  const State& x = m.states[s];
  const uvms::Desired& d = m.desired[s];
  const Matrix3 R0 = uvms::quat_to_rotation(x.Q0);
  m.e.head<3>().noalias() = R0.transpose() * (d.p0_W - x.p0_W);
  m.e.segment<3>(3) = uvms::quat_error(x.Q0, d.Q0).tail<3>();
  m.e.tail(n) = d.q - x.q;
  m.a_cmd = m.zeta_d_dot[s] + m.Kd.cwiseProduct(m.zeta_d[s] - m.pin_v[s]) + m.Kp.cwiseProduct(m.e);
  pinocchio::Data& data = *m.law_data;
  pinocchio::crba(m.pin, data, m.pin_q[s]);                      // M (upper triangle)
  pinocchio::rnea(m.pin, data, m.pin_q[s], m.pin_v[s], m.zero);  // b = C ζ + g (in data.tau)
  m.tau.noalias() = data.M.selfadjointView<Eigen::Upper>() * m.a_cmd;
  m.tau += data.tau;
  double out = m.tau[0];
  if (solve) {
    m.llt->compute(data.M);
    m.y = data.tau;
    m.llt->solveInPlace(m.y);
    out += m.y[0];
  }
  return out;
}
#endif

// ------------------------------------------------------------------------------------------------
// Start-up checks (not timed)

[[maybe_unused]] void check(Models& m, const std::string& what, double err) {
  m.verification[what] = err;
  if (!(err <= kVerifyTol)) {
    std::ostringstream s;
    s << "MISMATCH on " << m.name << ": " << what << " relative error " << err << " > "
      << kVerifyTol;
    throw std::runtime_error(s.str());
  }
}

void verify(Models& m, std::mt19937& rng) {
  const int n = m.n;
  // the controller and the IK run and give finite outputs
  uvms::AdaptiveController c(*m.model, m.config);
  c.step(m.states[0], m.desired[0], kDt);
  uvms::InverseKinematics ik(*m.model, uvms::IkConfig{});
  ik.reset(m.states[0].p0_W, m.states[0].Q0, m.states[0].q);
  const uvms::Desired& d = ik.step(m.refs[0], kDt);
  if (!c.h0().allFinite() || !c.tau().allFinite() || !d.qdot.allFinite() || !d.qddot.allFinite())
    throw std::runtime_error("non-finite controller or IK output on " + m.name);
#if UVMS_BENCH_HAVE_PINOCCHIO
  {
    // Pinocchio's model is the uvms dry model (as in bench_dynamics)
    const uvms::ChainModel dry(m.dry_params);
    uvms::ChainData data(dry);
    const State& x = m.states[1];
    const Vector6 nu0_dot = random6(rng, 1.0);
    const VectorX qddot = randomX(rng, n, 1.0);
    const VectorX id = uvms::inverse_dynamics(dry, data, x, nu0_dot, qddot);
    Eigen::VectorXd a(6 + n);
    a << nu0_dot, qddot;
    pinocchio::Data pd(m.pin);
    check(m, "pinocchio_rnea_vs_uvms_inverse_dynamics",
          rel_err(pinocchio::rnea(m.pin, pd, m.pin_q[1], m.pin_v[1], a), id));
    // the joint-space law is M a_cmd + b: it must equal RNEA at a_cmd; the solve, M y = b
    joint_space_law(m, 1, true);
    const Eigen::VectorXd ref = pinocchio::rnea(m.pin, pd, m.pin_q[1], m.pin_v[1], m.a_cmd);
    check(m, "joint_space_law_vs_pinocchio_rnea", rel_err(m.tau, ref));
    Eigen::MatrixXd M = pinocchio::crba(m.pin, pd, m.pin_q[1]);
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    const Eigen::VectorXd b = pinocchio::rnea(m.pin, pd, m.pin_q[1], m.pin_v[1], m.zero);
    check(m, "joint_space_law_llt_residual", rel_err(M * m.y, b));
  }
#else
  (void)rng;
  (void)n;
#endif
}

// ------------------------------------------------------------------------------------------------
// Kernels

void add_kernels(Models& mm, std::vector<Kernel>& ks) {
  Models* m = &mm;
  auto add = [&](const std::string& name, std::function<void(std::size_t)> f) {
    Kernel k;
    k.name = name;
    k.model = m->name;
    k.n_links = m->n;
    k.batch = std::move(f);
    ks.push_back(std::move(k));
  };
  // the estimates are restored at the start of every batch (9(n+1) doubles, < 0.1 % of a batch)
  // so that a million calls of the update law on the same 16 states do not drift them away
  auto restore = [m](uvms::AdaptiveController& c) {
    for (int i = 0; i <= m->n; ++i) c.body(i).set_theta_hat(m->config.theta_hat0[i]);
  };
  add("uvms_control_step", [m, restore](std::size_t iters) {
    restore(*m->ctrl);
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      m->ctrl->step(m->states[s], m->desired[s], kDt);
      acc += m->ctrl->h0()[0];
    }
    uvms_bench::sink(acc);
  });
  add("uvms_control_compute", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      m->ctrl_compute->compute(m->states[s], m->desired[s]);
      acc += m->ctrl_compute->h0()[0];
    }
    uvms_bench::sink(acc);
  });
  add("uvms_inverse_kinematics_step", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k)
      acc += m->ik_alone->step(m->refs[k % kPool], kDt).qdot[0];
    uvms_bench::sink(acc);
  });
  add("uvms_control_ik_step", [m, restore](std::size_t iters) {
    restore(*m->ctrl_ik);
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      const uvms::Desired& d = m->ik->step(m->refs[s], kDt);
      m->ctrl_ik->step(m->states[s], d, kDt);
      acc += m->ctrl_ik->h0()[0];
    }
    uvms_bench::sink(acc);
  });
#if UVMS_BENCH_HAVE_PINOCCHIO
  add("pinocchio_rnea_ctrl", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      acc += pinocchio::rnea(m->pin, *m->pin_data, m->pin_q[s], m->pin_v[s], m->pin_a[s])[0];
    }
    uvms_bench::sink(acc);
  });
  add("pinocchio_joint_space_law", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) acc += joint_space_law(*m, k % kPool, true);
    uvms_bench::sink(acc);
  });
  add("pinocchio_joint_space_law_nosolve", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) acc += joint_space_law(*m, k % kPool, false);
    uvms_bench::sink(acc);
  });
#endif
}

/// The case study's closed loop and plant (paper model only).
struct CaseStudyKernels {
  uvms::Scenario cs = uvms::paper_scenario();
  uvms::ClosedLoop loop = uvms::make_closed_loop(cs);
  uvms::Simulator sim{uvms::ChainModel(cs.plant), cs.dt};
  Vector6 h0 = Vector6::Zero();
  VectorX tau = VectorX::Zero(6);
};

void add_case_study_kernels(CaseStudyKernels& cc, std::vector<Kernel>& ks) {
  CaseStudyKernels* c = &cc;
  auto add = [&](const std::string& name, std::function<void(std::size_t)> f) {
    Kernel k;
    k.name = name;
    k.model = "paper";
    k.n_links = 6;
    k.batch = std::move(f);
    ks.push_back(std::move(k));
  };
  add("uvms_closed_loop_step", [c](std::size_t iters) {
    // the loop runs on through the task; past its 30 s it restarts (a reset per ~30 000 calls)
    if (c->loop.time() > c->cs.duration) c->loop.reset(c->cs.initial);
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      c->loop.step();
      acc += c->loop.controller().h0()[0];
    }
    uvms_bench::sink(acc);
  });
  add("uvms_simulator_step", [c](std::size_t iters) {
    // zero inputs from the default state, as the real-time-factor loop of bench_dynamics
    if (c->sim.time() > 20.0) {
      c->sim.set_state(State(6));
      c->sim.set_time(0.0);
    }
    for (std::size_t k = 0; k < iters; ++k) c->sim.step(c->h0, c->tau);
    uvms_bench::sink(c->sim.state().nu0[2]);
  });
}

void add_probe_kernels(std::vector<Kernel>& ks, bool fma) {
  auto add = [&](const std::string& name, bool use_fma) {
    Kernel k;
    k.name = name;
    k.model = "machine";
    k.n_links = -1;  // not a model: left out of the per-model tables
    k.batch = [use_fma](std::size_t iters) { probe_batch(iters, use_fma); };
    ks.push_back(std::move(k));
  };
  if (fma) add("fma_probe", true);
  add("muladd_probe", false);
}

// ------------------------------------------------------------------------------------------------
// Ratios within one run: a / b of two (kernel, model) medians.

struct RatioDef {
  std::string name, num_kernel, num_model, den_kernel, den_model;
};

std::vector<RatioDef> ratio_definitions() {
  const std::string cs = "paper", c8 = "paper_chain_8", c64 = "paper_chain_64",
                    br = "bluerov2_alpha5";
  return {
      {"control_step_vs_pinocchio_rnea", "uvms_control_step", cs, "pinocchio_rnea_ctrl", cs},
      {"control_ik_step_vs_pinocchio_rnea", "uvms_control_ik_step", cs, "pinocchio_rnea_ctrl", cs},
      {"control_compute_vs_pinocchio_rnea", "uvms_control_compute", cs, "pinocchio_rnea_ctrl", cs},
      {"control_step_scaling_64_over_8", "uvms_control_step", c64, "uvms_control_step", c8},
      {"control_ik_step_scaling_64_over_8", "uvms_control_ik_step", c64, "uvms_control_ik_step",
       c8},
      {"joint_space_law_scaling_64_over_8", "pinocchio_joint_space_law", c64,
       "pinocchio_joint_space_law", c8},
      {"pinocchio_rnea_scaling_64_over_8", "pinocchio_rnea_ctrl", c64, "pinocchio_rnea_ctrl", c8},
      {"modular_vs_joint_space_law_n8", "uvms_control_step", c8, "pinocchio_joint_space_law", c8},
      {"modular_vs_joint_space_law_n64", "uvms_control_step", c64, "pinocchio_joint_space_law",
       c64},
      {"modular_vs_joint_space_law_nosolve_n8", "uvms_control_step", c8,
       "pinocchio_joint_space_law_nosolve", c8},
      {"modular_vs_joint_space_law_nosolve_n64", "uvms_control_step", c64,
       "pinocchio_joint_space_law_nosolve", c64},
      {"closed_loop_step_over_control_ik_step", "uvms_closed_loop_step", cs, "uvms_control_ik_step",
       cs},
      // the second platform, against the same targets as the case study
      {"control_step_vs_pinocchio_rnea_bluerov2_alpha5", "uvms_control_step", br,
       "pinocchio_rnea_ctrl", br},
      {"control_ik_step_vs_pinocchio_rnea_bluerov2_alpha5", "uvms_control_ik_step", br,
       "pinocchio_rnea_ctrl", br},
  };
}

/// Per-model ratios reported in the tables (kernel over kernel on the same model).
struct ModelRatioDef {
  std::string name, num_kernel, den_kernel;
};

const std::vector<ModelRatioDef>& model_ratio_definitions() {
  static const std::vector<ModelRatioDef> defs = {
      {"control_step_vs_pinocchio_rnea", "uvms_control_step", "pinocchio_rnea_ctrl"},
      {"control_ik_step_vs_pinocchio_rnea", "uvms_control_ik_step", "pinocchio_rnea_ctrl"},
      {"modular_vs_joint_space_law", "uvms_control_step", "pinocchio_joint_space_law"},
      {"modular_vs_joint_space_law_nosolve", "uvms_control_step",
       "pinocchio_joint_space_law_nosolve"},
  };
  return defs;
}

// ------------------------------------------------------------------------------------------------
// The whole case study: 30 s at 1 kHz (IK + control + RK4 plant), ClosedLoop::run with its log.

struct CaseStudyRun {
  double wall_s = NAN, sim_s = NAN, ee_error_final_m = NAN;
};

CaseStudyRun case_study_once(double sim_time) {
  const uvms::Scenario cs = uvms::paper_scenario();
  uvms::ClosedLoop loop = uvms::make_closed_loop(cs);
  uvms::CycleLog log;
  const auto steps = static_cast<Eigen::Index>(std::lround(sim_time / cs.dt));
  const auto t0 = uvms_bench::Clock::now();
  loop.run(steps, log, 1);
  const auto t1 = uvms_bench::Clock::now();
  CaseStudyRun r;
  r.wall_s = std::chrono::duration<double>(t1 - t0).count();
  r.sim_s = loop.time();
  uvms::Vector3 e_p, e_o;  // the state after the last period
  loop.end_effector_error(e_p, e_o);
  if (log.size() > 0) r.ee_error_final_m = e_p.norm();
  if (!std::isfinite(r.ee_error_final_m))
    throw std::runtime_error("the case study diverged (non-finite end-effector error)");
  return r;
}

// ------------------------------------------------------------------------------------------------
// Machine and JSON (flat writer: strings are escaped, non-finite numbers become null)

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::string cpuinfo_field(const std::string& key) {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    const auto colon = line.find(':');
    if (colon != std::string::npos && trim(line.substr(0, colon)) == key)
      return trim(line.substr(colon + 1));
  }
  return "";
}

std::string read_first_line(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  return trim(line);
}

std::string jstr(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string jnum(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string jsummary(const Summary& s) {
  return "\"median\": " + jnum(s.median) + ", \"min\": " + jnum(s.min) +
         ", \"max\": " + jnum(s.max);
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse_options(argc, argv);
  const std::vector<int> lengths = opt.chains.empty() ? chain_lengths(opt.quick) : opt.chains;
  const bool fma = have_fma();

  std::mt19937 rng(20240611u);
  std::vector<std::unique_ptr<Models>> models;
  try {
    for (const int n : lengths) {
      models.push_back(build_models(uvms::nps_auv2_chain_parameters(n), rng));
      verify(*models.back(), rng);
    }
    // the second platform (BlueROV2 Heavy + Reach Alpha 5, model/bluerov2_alpha5.hpp)
    models.push_back(build_models(uvms::bluerov2_alpha5_parameters(), rng));
    verify(*models.back(), rng);
  } catch (const std::exception& e) {
    std::cerr << "\n*** FATAL: " << e.what() << " ***\n\n";
    return 2;
  }
  std::cerr << "verified: Pinocchio RNEA = uvms inverse dynamics (dry), joint-space law = RNEA at "
               "a_cmd, to "
            << kVerifyTol << " relative on " << models.size() << " models\n";

  CaseStudyKernels case_study;
  std::vector<Kernel> kernels;
  for (auto& m : models) add_kernels(*m, kernels);
  add_case_study_kernels(case_study, kernels);
  add_probe_kernels(kernels, fma);
  if (!opt.only.empty()) {  // diagnostics: a subset of the kernels (the ratios of the rest: none)
    std::vector<Kernel> kept;
    for (Kernel& k : kernels) {
      const std::string label = k.name + "@" + k.model;
      for (const std::string& pattern : opt.only)
        if (label.find(pattern) != std::string::npos) {
          kept.push_back(std::move(k));
          break;
        }
    }
    kernels = std::move(kept);
    if (kernels.empty()) usage("--only matches no kernel");
  }
  if (opt.count_flops > 0) {  // the probes check the tool: kProbeFlopsPerCall each
    if (!FLOPGRIND_AVAILABLE) {
      std::cerr << "uvms_bench_controller: built without valgrind/valgrind.h: no --count-flops\n";
      return 64;
    }
    uvms_bench::count_flops(kernels, static_cast<std::size_t>(opt.count_flops));
    return 0;
  }
  if (opt.callgrind > 0) {  // instruction counts: one callgrind dump per kernel
#if UVMS_BENCH_HAVE_CALLGRIND
    for (Kernel& k : kernels) {
      k.batch(1);  // warm: first-call work (lazy set-up, cold caches) is not counted
      const std::string label = k.name + "@" + k.model;
      CALLGRIND_ZERO_STATS;
      k.batch(static_cast<std::size_t>(opt.callgrind));
      CALLGRIND_DUMP_STATS_AT(label.c_str());
    }
    return 0;
#else
    std::cerr << "uvms_bench_controller: built without valgrind/callgrind.h: no --callgrind\n";
    return 64;
#endif
  }
  for (auto& k : kernels) uvms_bench::calibrate(k, opt.target_ns);
  if (opt.cold > 0) {  // diagnostics: the first calls after an eviction, then the warm batches
    const auto cold = uvms_bench::cold_calls(
        kernels, static_cast<std::size_t>(1024.0 * opt.evict_kb), opt.cold, 15 * opt.samples);
    const uvms_bench::RunResult warm = uvms_bench::run_once(kernels, opt.samples);
    std::printf("# clock pair %.0f ns; eviction %.0f KiB; median of %d repeats\n",
                uvms_bench::clock_overhead_ns(), opt.evict_kb, 15 * opt.samples);
    std::printf("%-36s %-16s %9s", "kernel", "model", "warm");
    for (int c = 0; c < opt.cold; ++c) std::printf(" %8s%d", "call", c + 1);
    std::printf("\n");
    for (std::size_t i = 0; i < kernels.size(); ++i) {
      std::printf("%-36s %-16s %9.0f", kernels[i].name.c_str(), kernels[i].model.c_str(),
                  warm.median_ns[i]);
      for (const double v : cold[i]) std::printf(" %9.0f", v);
      std::printf("\n");
    }
    return 0;
  }

  auto index_of = [&](const std::string& kernel, const std::string& model) -> int {
    for (std::size_t i = 0; i < kernels.size(); ++i)
      if (kernels[i].name == kernel && kernels[i].model == model) return static_cast<int>(i);
    return -1;
  };
  const std::vector<RatioDef> ratio_defs = ratio_definitions();
  const std::vector<ModelRatioDef>& model_ratio_defs = model_ratio_definitions();
  const int peak_index = index_of(fma ? "fma_probe" : "muladd_probe", "machine");
  const int muladd_index = index_of("muladd_probe", "machine");

  const std::size_t K = kernels.size();
  std::vector<std::vector<double>> run_medians(K), run_best(K);
  std::vector<std::vector<double>> ratio_runs(ratio_defs.size());
  // per model: per model-ratio; and the flop-bound ratio per model
  std::vector<std::vector<std::vector<double>>> model_ratio_runs(
      models.size(), std::vector<std::vector<double>>(model_ratio_defs.size()));
  std::vector<std::vector<double>> bound_runs(models.size());
  std::vector<double> bound_muladd_runs;  // the case study against the mul + add rate
  std::vector<double> peak_runs, muladd_runs;
  std::vector<CaseStudyRun> cs_runs;
  std::vector<uvms_bench::SampleRecord> sample_log;  // --samples-out
  std::vector<int> sample_run;                       // the run of each logged sample
  const auto wall0 = uvms_bench::Clock::now();
  for (int r = 0; r < opt.runs; ++r) {
    const uvms_bench::RunResult rr =
        uvms_bench::run_once(kernels, opt.samples, opt.samples_out.empty() ? nullptr : &sample_log);
    sample_run.resize(sample_log.size(), r);
    for (std::size_t i = 0; i < K; ++i) {
      run_medians[i].push_back(rr.median_ns[i]);
      run_best[i].push_back(rr.best_ns[i]);
    }
    // a kernel left out by --only has no median
    auto med = [&](int i) { return i < 0 ? NAN : rr.median_ns[static_cast<std::size_t>(i)]; };
    for (std::size_t j = 0; j < ratio_defs.size(); ++j) {
      const int a = index_of(ratio_defs[j].num_kernel, ratio_defs[j].num_model);
      const int b = index_of(ratio_defs[j].den_kernel, ratio_defs[j].den_model);
      if (a >= 0 && b >= 0) ratio_runs[j].push_back(med(a) / med(b));
    }
    const double peak_flops_per_ns = kProbeFlopsPerCall / med(peak_index);
    peak_runs.push_back(peak_flops_per_ns);
    muladd_runs.push_back(kProbeFlopsPerCall / med(muladd_index));
    for (std::size_t mi = 0; mi < models.size(); ++mi) {
      const std::string& name = models[mi]->name;
      for (std::size_t j = 0; j < model_ratio_defs.size(); ++j) {
        const int a = index_of(model_ratio_defs[j].num_kernel, name);
        const int b = index_of(model_ratio_defs[j].den_kernel, name);
        if (a >= 0 && b >= 0) model_ratio_runs[mi][j].push_back(med(a) / med(b));
      }
      const int c = index_of("uvms_control_step", name);
      const double bound_ns =
          static_cast<double>(control_step_flops(models[mi]->n)) / peak_flops_per_ns;
      bound_runs[mi].push_back(med(c) / bound_ns);
    }
    bound_muladd_runs.push_back(med(index_of("uvms_control_step", "paper")) /
                                (static_cast<double>(control_step_flops(6)) / muladd_runs.back()));
    try {
      cs_runs.push_back(case_study_once(opt.sim_time));
    } catch (const std::exception& e) {
      std::cerr << "*** FATAL: " << e.what() << " ***\n";
      return 3;
    }
    std::cerr << "run " << (r + 1) << "/" << opt.runs << " done\n";
  }
  const double wall_s = std::chrono::duration<double>(uvms_bench::Clock::now() - wall0).count();
  if (!opt.samples_out.empty()) {
    std::ofstream f(opt.samples_out);
    f << "run,round,slot,kernel,model,start_ns,ns_per_call,calls_per_sample\n";
    for (std::size_t i = 0; i < sample_log.size(); ++i) {
      const uvms_bench::SampleRecord& e = sample_log[i];
      const Kernel& k = kernels[e.kernel];
      f << sample_run[i] << "," << e.round << "," << e.slot << "," << k.name << "," << k.model
        << "," << e.start_ns << "," << e.ns_per_call << "," << k.iters << "\n";
    }
    if (!f) {
      std::cerr << "cannot write " << opt.samples_out << "\n";
      return 1;
    }
  }

  std::size_t paper_index = 0;
  for (std::size_t mi = 0; mi < models.size(); ++mi)
    if (models[mi]->name == "paper") paper_index = mi;

  // ---- report ----------------------------------------------------------------------------------
  std::ostringstream j;
  const std::string max_khz =
      read_first_line("/sys/devices/system/cpu/cpu0/cpufreq/cpuinfo_max_freq");
  utsname un{};
  uname(&un);
  j << "{\n  \"machine\": {\n"
    << "    \"cpu_model\": " << jstr(cpuinfo_field("model name")) << ",\n"
    << "    \"cpu_mhz\": " << jnum(std::atof(cpuinfo_field("cpu MHz").c_str())) << ",\n"
    << "    \"cpu_max_khz\": " << jnum(max_khz.empty() ? NAN : std::atof(max_khz.c_str())) << ",\n"
    << "    \"logical_cpus\": " << std::thread::hardware_concurrency() << ",\n"
    << "    \"loadavg_at_start\": " << jstr(read_first_line("/proc/loadavg")) << ",\n"
    << "    \"kernel\": " << jstr(std::string(un.sysname) + " " + un.release) << ",\n"
    << "    \"compiler\": " << jstr(__VERSION__) << ",\n"
    << "    \"cxx_flags\": " << jstr(trim(UVMS_BENCH_CXX_FLAGS)) << ",\n"
    << "    \"cpu_has_fma\": " << (fma ? "true" : "false") << "\n  },\n";
  j << "  \"method\": {\n"
    << "    \"quick\": " << (opt.quick ? "true" : "false") << ",\n"
    << "    \"runs\": " << opt.runs << ",\n"
    << "    \"samples_per_run\": " << opt.samples << ",\n"
    << "    \"target_sample_ns\": " << jnum(opt.target_ns) << ",\n"
    << "    \"state_pool\": " << kPool << ",\n"
    << "    \"wall_s\": " << jnum(wall_s) << ",\n"
    << "    \"case_study\": "
    << jstr("uvms::make_closed_loop(paper_scenario()).run(" +
            std::to_string(std::lround(opt.sim_time / kDt)) +
            " steps, log every step): IK + control + RK4 plant at 1 kHz, once per run")
    << ",\n"
    << "    \"peak_probe\": "
    << jstr(std::string(fma ? "fma_probe: vfmadd213sd" : "muladd_probe: mulsd + addsd (no FMA)") +
            " on 12 independent scalar accumulators, " + std::to_string(kProbeIters * kProbeAcc) +
            " per call, 2 flops each; the peak of each run is 2 * that / its median ns")
    << ",\n"
    << "    \"summary\": "
    << jstr(
           "median over runs of the per-run median of per-call ns; min/max over the per-run "
           "medians; ratios per run, then the same summary")
    << "\n  },\n  \"verification\": {\n";
  for (std::size_t i = 0; i < models.size(); ++i) {
    j << "    " << jstr(models[i]->name) << ": {";
    bool first = true;
    for (const auto& [name, err] : models[i]->verification) {
      j << (first ? "" : ", ") << jstr(name) << ": " << jnum(err);
      first = false;
    }
    j << "}" << (i + 1 < models.size() ? "," : "") << "\n";
  }
  j << "  },\n  \"kernels\": {\n";
  std::vector<std::string> names;
  for (const auto& k : kernels)
    if (std::find(names.begin(), names.end(), k.name) == names.end()) names.push_back(k.name);
  for (std::size_t a = 0; a < names.size(); ++a) {
    j << "    " << jstr(names[a]) << ": {\n";
    bool first = true;
    for (std::size_t i = 0; i < K; ++i) {
      if (kernels[i].name != names[a]) continue;
      const Summary s = uvms_bench::summarize(run_medians[i]);
      const double best = *std::min_element(run_best[i].begin(), run_best[i].end());
      j << (first ? "" : ",\n") << "      " << jstr(kernels[i].model) << ": {";
      if (kernels[i].n_links >= 0) j << "\"n_links\": " << kernels[i].n_links << ", ";
      j << "\"median_ns\": " << jnum(s.median) << ", \"min_ns\": " << jnum(s.min)
        << ", \"max_ns\": " << jnum(s.max) << ", \"best_sample_ns\": " << jnum(best)
        << ", \"calls_per_sample\": " << kernels[i].iters << "}";
      first = false;
    }
    j << "\n    }" << (a + 1 < names.size() ? "," : "") << "\n";
  }
  j << "  },\n  \"ratios\": {\n";
  bool first_ratio = true;
  for (std::size_t r = 0; r < ratio_defs.size(); ++r) {
    if (ratio_runs[r].empty()) continue;
    const RatioDef& d = ratio_defs[r];
    j << (first_ratio ? "" : ",\n") << "    " << jstr(d.name) << ": {"
      << jsummary(uvms_bench::summarize(ratio_runs[r]))
      << ", \"numerator\": " << jstr(d.num_kernel + "@" + d.num_model)
      << ", \"denominator\": " << jstr(d.den_kernel + "@" + d.den_model) << "}";
    first_ratio = false;
  }
  const long flops_paper = control_step_flops(models[paper_index]->n);
  j << (first_ratio ? "" : ",\n") << "    \"control_step_vs_flop_bound\": {"
    << jsummary(uvms_bench::summarize(bound_runs[paper_index]))
    << ", \"numerator\": \"uvms_control_step@paper\", \"denominator\": "
    << jstr("control_step_flops(6) = " + std::to_string(flops_paper) + " flops / peak (" +
            (fma ? "fma_probe" : "muladd_probe") + "@machine)")
    << "},\n    \"control_step_vs_flop_bound_muladd\": {"
    << jsummary(uvms_bench::summarize(bound_muladd_runs))
    << ", \"numerator\": \"uvms_control_step@paper\", \"denominator\": "
    << jstr("control_step_flops(6) = " + std::to_string(flops_paper) +
            " flops / mul+add rate (muladd_probe@machine)")
    << "}";
  j << "\n  },\n  \"by_model\": {\n";
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    const Models& m = *models[mi];
    j << "    " << jstr(m.name) << ": {\"n_links\": " << m.n
      << ", \"control_step_flops\": " << control_step_flops(m.n) << ", \"sincos_calls\": " << m.n
      << ", \"control_step_vs_flop_bound\": {" << jsummary(uvms_bench::summarize(bound_runs[mi]))
      << "}";
    for (std::size_t r = 0; r < model_ratio_defs.size(); ++r)
      if (!model_ratio_runs[mi][r].empty())
        j << ", " << jstr(model_ratio_defs[r].name) << ": {"
          << jsummary(uvms_bench::summarize(model_ratio_runs[mi][r])) << "}";
    j << "}" << (mi + 1 < models.size() ? "," : "") << "\n";
  }
  const auto [fa, fb] = control_step_flop_formula();
  j << "  },\n  \"flops\": {\n    \"control_step_formula\": "
    << jstr(std::to_string(fa) + " n + " + std::to_string(fb)) << ",\n"
    << "    \"per_link\": " << fa << ",\n    \"constant\": " << fb << ",\n"
    << "    \"probe_flops_per_call\": " << jnum(kProbeFlopsPerCall) << ",\n"
    << "    \"blocks\": [\n";
  const auto& blocks = control_step_flop_blocks();
  for (std::size_t b = 0; b < blocks.size(); ++b)
    j << "      {\"name\": " << jstr(blocks[b].name) << ", \"where\": " << jstr(blocks[b].where)
      << ", \"per_call\": " << blocks[b].per_call << ", \"per_link\": " << blocks[b].per_link
      << ", \"per_body\": " << blocks[b].per_body << "}" << (b + 1 < blocks.size() ? "," : "")
      << "\n";
  std::vector<double> cs_wall, cs_rtf;
  for (const auto& c : cs_runs) {
    cs_wall.push_back(c.wall_s);
    cs_rtf.push_back(c.sim_s / c.wall_s);
  }
  const Summary peak = uvms_bench::summarize(peak_runs);
  const Summary muladd = uvms_bench::summarize(muladd_runs);
  const Summary wall = uvms_bench::summarize(cs_wall);
  const Summary rtf = uvms_bench::summarize(cs_rtf);
  j << "    ]\n  },\n"
    << "  \"peak_gflops\": " << jnum(peak.median) << ",\n"
    << "  \"peak_gflops_min\": " << jnum(peak.min) << ",\n"
    << "  \"peak_gflops_max\": " << jnum(peak.max) << ",\n"
    << "  \"muladd_peak_gflops\": " << jnum(muladd.median) << ",\n"
    << "  \"control_step_flops_paper\": " << flops_paper << ",\n"
    << "  \"case_study_sim_s\": " << jnum(cs_runs.empty() ? NAN : cs_runs.back().sim_s) << ",\n"
    << "  \"case_study_wall_s\": " << jnum(wall.median) << ",\n"
    << "  \"case_study_wall_s_min\": " << jnum(wall.min) << ",\n"
    << "  \"case_study_wall_s_max\": " << jnum(wall.max) << ",\n"
    << "  \"case_study_ee_error_final_m\": "
    << jnum(cs_runs.empty() ? NAN : cs_runs.back().ee_error_final_m) << ",\n"
    << "  \"realtime_factor_case_study_cpp\": " << jnum(rtf.median) << ",\n"
    << "  \"realtime_factor_case_study_cpp_min\": " << jnum(rtf.min) << ",\n"
    << "  \"realtime_factor_case_study_cpp_max\": " << jnum(rtf.max) << "\n}\n";

  if (!opt.json.empty()) {
    std::ofstream f(opt.json);
    f << j.str();
    if (!f) {
      std::cerr << "cannot write " << opt.json << "\n";
      return 1;
    }
  } else {
    std::cout << j.str();
  }

  std::fprintf(stderr, "%-36s %-16s %12s %12s %12s\n", "kernel", "model", "median ns", "min",
               "max");
  for (std::size_t i = 0; i < K; ++i) {
    const Summary s = uvms_bench::summarize(run_medians[i]);
    std::fprintf(stderr, "%-36s %-16s %12.0f %12.0f %12.0f\n", kernels[i].name.c_str(),
                 kernels[i].model.c_str(), s.median, s.min, s.max);
  }
  std::fprintf(stderr,
               "peak %.2f Gflop/s (%s); control step %ld flops; case study %.0f x real time\n",
               peak.median, fma ? "FMA" : "mul+add", flops_paper, rtf.median);
  return 0;
}
