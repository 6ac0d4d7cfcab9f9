/// @file
/// uvms dynamics kernels next to Pinocchio and MuJoCo, in one process, with the harness of
/// timing.hpp (method: bench/README.md). Usage:
///
///     uvms_bench_dynamics [--quick] [--json FILE] [--runs N] [--samples N] [--target-us T]
///     uvms_bench_dynamics [--quick] --mjcf-dir DIR   (write the MuJoCo models and exit)
///     uvms_bench_dynamics --perturb-peers            (self-test: the start-up check must fail)
///     uvms_bench_dynamics --count-flops N   (under valgrind --tool=flopgrind: flop counts)
///
/// Before timing, the peers' models are checked against uvms on the dry system (random state):
/// Pinocchio RNEA / ABA and MuJoCo mj_inverse / mj_forward must agree with uvms to 1e-9
/// relative, or the program stops with exit code 2.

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
#include <vector>

#include "peers.hpp"
#include "timing.hpp"
#include "uvms/uvms.hpp"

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
constexpr double kDt = 1e-3;

// ------------------------------------------------------------------------------------------------
// Options

struct Options {
  bool quick = false;
  std::string json;
  long count_flops = 0;  // > 0: the flop-count mode (timing.hpp count_flops) with that many calls
  std::string mjcf_dir;
  int runs = 5;
  int samples = 31;
  double target_ns = 5e5;      // 0.5 ms per sample
  double sim_time = 20.0;      // real-time-factor simulation [s]
  bool perturb_peers = false;  // self-test of the start-up check: it must then fail
};

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "uvms_bench_dynamics: " << why << "\n"
            << "usage: uvms_bench_dynamics [--quick] [--json FILE] [--runs N] [--samples N]\n"
            << "                           [--target-us T] [--mjcf-dir DIR] [--perturb-peers]\n"
            << "       valgrind --tool=flopgrind uvms_bench_dynamics --count-flops N  (run.py)\n";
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
    } else if (a == "--json") {
      o.json = value();
    } else if (a == "--mjcf-dir") {
      o.mjcf_dir = value();
    } else if (a == "--runs") {
      o.runs = std::stoi(value());
      runs_set = true;
    } else if (a == "--samples") {
      o.samples = std::stoi(value());
      samples_set = true;
    } else if (a == "--perturb-peers") {
      o.perturb_peers = true;
    } else if (a == "--target-us") {
      o.target_ns = 1e3 * std::stod(value());
      target_set = true;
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
  if (o.runs < 1 || o.samples < 1 || !(o.target_ns > 0.0)) usage("runs, samples, target > 0");
  return o;
}

std::vector<int> chain_lengths(bool quick) {
  if (quick) return {1, 6, 8, 64};
  return {1, 2, 4, 6, 8, 16, 32, 64};
}

// ------------------------------------------------------------------------------------------------
// States

double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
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

/// A random state: any attitude, moderate velocities, joint angles anywhere.
State random_state(std::mt19937& rng, int n) {
  State x(n);
  x.p0_W = Vector3(uniform(rng, -5, 5), uniform(rng, -5, 5), uniform(rng, 0, 20));
  Vector4 Q(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
  x.Q0 = Q / Q.norm();
  x.nu0 = random6(rng, 1.0);
  x.q = randomX(rng, n, 3.0);
  x.qdot = randomX(rng, n, 1.0);
  return x;
}

/// `base` perturbed a little (the benchmark pool: similar states, never the same twice running).
State perturbed(std::mt19937& rng, const State& base) {
  State x = base;
  x.p0_W += 0.01 * Vector3(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
  Vector4 Q = base.Q0 + 0.01 * Vector4(uniform(rng, -1, 1), uniform(rng, -1, 1),
                                       uniform(rng, -1, 1), uniform(rng, -1, 1));
  x.Q0 = Q / Q.norm();
  x.nu0 += random6(rng, 0.01);
  x.q += randomX(rng, x.q.size(), 0.01);
  x.qdot += randomX(rng, x.q.size(), 0.01);
  return x;
}

double rel_err(const VectorX& a, const VectorX& ref) {
  return (a - ref).norm() / std::max(ref.norm(), 1e-300);
}

// ------------------------------------------------------------------------------------------------
// One model size with everything the kernels need (stable address: kernels capture pointers).

struct Models {
  int n = 0;
  std::string name;
  uvms::ChainParameters wet_params, dry_params;
  std::unique_ptr<uvms::ChainModel> wet, dry;
  std::unique_ptr<uvms::ChainData> wet_data, dry_data;
  std::unique_ptr<uvms::IntegratorWorkspace> work;
  State x;  // RK4 scratch state
  std::vector<State> states;
  std::vector<Vector6> h0, nu0_dot;
  std::vector<VectorX> tau, qddot;
  std::map<std::string, double> verification;  // name → relative error
#if UVMS_BENCH_HAVE_PINOCCHIO
  pinocchio::Model pin;
  std::unique_ptr<pinocchio::Data> pin_data;
  std::vector<Eigen::VectorXd> pin_q, pin_v, pin_tau, pin_a;
#endif
#if UVMS_BENCH_HAVE_MUJOCO
  mjModel* mj_dry = nullptr;
  mjModel* mj_fluid = nullptr;
  mjData* mj_dry_data = nullptr;
  mjData* mj_fluid_data = nullptr;
  std::vector<std::vector<mjtNum>> mj_qpos, mj_qvel;
#endif

  Models() = default;
  Models(const Models&) = delete;
  Models& operator=(const Models&) = delete;
  ~Models() {
#if UVMS_BENCH_HAVE_MUJOCO
    if (mj_dry_data) mj_deleteData(mj_dry_data);
    if (mj_fluid_data) mj_deleteData(mj_fluid_data);
    if (mj_dry) mj_deleteModel(mj_dry);
    if (mj_fluid) mj_deleteModel(mj_fluid);
#endif
  }
};

/// The models timed: the paper's vehicle with chains of every length, then the second platform
/// (BlueROV2 Heavy + Reach Alpha 5, model/bluerov2_alpha5.hpp).
std::vector<uvms::ChainParameters> timed_models(bool quick) {
  std::vector<uvms::ChainParameters> out;
  for (const int n : chain_lengths(quick)) out.push_back(uvms::nps_auv2_chain_parameters(n));
  out.push_back(uvms::bluerov2_alpha5_parameters());
  return out;
}

std::unique_ptr<Models> build_models(const uvms::ChainParameters& wet, std::mt19937& rng,
                                     bool perturb_peers) {
  auto m = std::make_unique<Models>();
  const int n = static_cast<int>(wet.joints.size());
  m->n = n;
  m->wet_params = wet;
  m->dry_params = uvms::make_dry(m->wet_params);
  m->name = m->wet_params.name;
  // the peers get the dry parameters (with --perturb-peers: a vehicle 1e-6 heavier, which the
  // start-up check must catch)
  uvms::ChainParameters peer_params = m->dry_params;
  if (perturb_peers) peer_params.vehicle.mass *= 1.0 + 1e-6;
  (void)peer_params;  // unused without peers
  m->wet = std::make_unique<uvms::ChainModel>(m->wet_params);
  m->dry = std::make_unique<uvms::ChainModel>(m->dry_params);
  m->wet_data = std::make_unique<uvms::ChainData>(*m->wet);
  m->dry_data = std::make_unique<uvms::ChainData>(*m->dry);
  m->work = std::make_unique<uvms::IntegratorWorkspace>(n);
  m->x = State(n);
  const State base = random_state(rng, n);
  for (std::size_t s = 0; s < kPool; ++s) {
    m->states.push_back(perturbed(rng, base));
    m->h0.push_back(random6(rng, 100.0));
    m->nu0_dot.push_back(random6(rng, 0.5));
    m->tau.push_back(randomX(rng, n, 10.0));
    m->qddot.push_back(randomX(rng, n, 0.5));
  }
#if UVMS_BENCH_HAVE_PINOCCHIO
  m->pin = uvms_bench::build_pinocchio_model(peer_params);
  m->pin_data = std::make_unique<pinocchio::Data>(m->pin);
  for (std::size_t s = 0; s < kPool; ++s) {
    Eigen::VectorXd q, v, tau(6 + n), a(6 + n);
    uvms_bench::to_pinocchio_state(m->states[s], q, v);
    tau << m->h0[s], m->tau[s];
    a << m->nu0_dot[s], m->qddot[s];
    m->pin_q.push_back(q);
    m->pin_v.push_back(v);
    m->pin_tau.push_back(tau);
    m->pin_a.push_back(a);
  }
#endif
#if UVMS_BENCH_HAVE_MUJOCO
  m->mj_dry = uvms_bench::load_mujoco_model(uvms_bench::build_mjcf(peer_params, false));
  m->mj_fluid = uvms_bench::load_mujoco_model(uvms_bench::build_mjcf(peer_params, true));
  m->mj_dry_data = mj_makeData(m->mj_dry);
  m->mj_fluid_data = mj_makeData(m->mj_fluid);
  for (std::size_t s = 0; s < kPool; ++s) {
    std::vector<mjtNum> qpos(static_cast<std::size_t>(m->mj_dry->nq));
    std::vector<mjtNum> qvel(static_cast<std::size_t>(m->mj_dry->nv));
    uvms_bench::to_mujoco_state(m->states[s], qpos.data(), qvel.data());
    m->mj_qpos.push_back(qpos);
    m->mj_qvel.push_back(qvel);
  }
#endif
  return m;
}

// ------------------------------------------------------------------------------------------------
// Start-up check: the peers' models are the uvms dry model (not timed).

void check(Models& m, const std::string& what, double err) {
  m.verification[what] = err;
  if (!(err <= kVerifyTol)) {
    std::ostringstream s;
    s << "MODEL MISMATCH on " << m.name << ": " << what << " relative error " << err << " > "
      << kVerifyTol << " (the peer model does not match uvms)";
    throw std::runtime_error(s.str());
  }
}

void verify_peers(Models& m, std::mt19937& rng) {
  const int n = m.n;
  const State x = random_state(rng, n);
  const Vector6 nu0_dot = random6(rng, 1.0), h0 = random6(rng, 1e3);
  const VectorX qddot = randomX(rng, n, 1.0), tau = randomX(rng, n, 50.0);
  uvms::ChainData data(*m.dry);
  const VectorX id = uvms::inverse_dynamics(*m.dry, data, x, nu0_dot, qddot);
  uvms::forward_dynamics(*m.dry, data, x, h0, tau);
  VectorX fd(6 + n), gen_force(6 + n);
  fd << data.nu0_dot, data.qddot;
  gen_force << h0, tau;
#if UVMS_BENCH_HAVE_PINOCCHIO
  {
    Eigen::VectorXd q, v, a(6 + n);
    uvms_bench::to_pinocchio_state(x, q, v);
    a << nu0_dot, qddot;
    pinocchio::Data pd(m.pin);
    check(m, "pinocchio_rnea_vs_uvms_inverse_dynamics",
          rel_err(pinocchio::rnea(m.pin, pd, q, v, a), id));
    check(m, "pinocchio_aba_vs_uvms_forward_dynamics",
          rel_err(pinocchio::aba(m.pin, pd, q, v, gen_force), fd));
    check(m, "pinocchio_aba_world_vs_uvms_forward_dynamics",
          rel_err(pinocchio::aba(m.pin, pd, q, v, gen_force, pinocchio::Convention::WORLD), fd));
    Eigen::MatrixXd H = pinocchio::crba(m.pin, pd, q);
    H.triangularView<Eigen::StrictlyLower>() = H.transpose().triangularView<Eigen::StrictlyLower>();
    const Eigen::MatrixXd& H_uvms = uvms::mass_matrix(*m.dry, data, x);
    check(m, "pinocchio_crba_vs_uvms_mass_matrix", (H - H_uvms).norm() / H_uvms.norm());
  }
#endif
#if UVMS_BENCH_HAVE_MUJOCO
  {
    mjData* d = mj_makeData(m.mj_dry);
    uvms_bench::to_mujoco_state(x, d->qpos, d->qvel);
    uvms_bench::to_mujoco_acceleration(x, nu0_dot, qddot, d->qacc);
    mj_inverse(m.mj_dry, d);
    check(m, "mujoco_inverse_vs_uvms_inverse_dynamics",
          rel_err(uvms_bench::from_mujoco_force(x, d->qfrc_inverse, m.mj_dry->nv), id));
    // forward: applied generalized force in MuJoCo's coordinates, [R f; m; τ]
    const Matrix3 R = uvms::quat_to_rotation(x.Q0);
    const Vector3 f_W = R * h0.head<3>();
    for (int k = 0; k < 3; ++k) {
      d->qfrc_applied[k] = f_W[k];
      d->qfrc_applied[3 + k] = h0[3 + k];
    }
    for (int k = 0; k < n; ++k) d->qfrc_applied[6 + k] = tau[k];
    mj_forward(m.mj_dry, d);
    VectorX qacc_uvms(6 + n), qacc_mj(6 + n);
    uvms_bench::to_mujoco_acceleration(x, data.nu0_dot, data.qddot, qacc_uvms.data());
    for (int k = 0; k < 6 + n; ++k) qacc_mj[k] = d->qacc[k];
    check(m, "mujoco_forward_vs_uvms_forward_dynamics", rel_err(qacc_mj, qacc_uvms));
    mj_deleteData(d);
    // the fluid variant runs and gives finite accelerations
    mjData* df = mj_makeData(m.mj_fluid);
    uvms_bench::to_mujoco_state(x, df->qpos, df->qvel);
    mj_forward(m.mj_fluid, df);
    for (int k = 0; k < 6 + n; ++k)
      if (!std::isfinite(df->qacc[k]))
        throw std::runtime_error("MuJoCo fluid model: non-finite acceleration on " + m.name);
    mj_deleteData(df);
  }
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
  add("uvms_forward_dynamics", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      uvms::forward_dynamics(*m->wet, *m->wet_data, m->states[s], m->h0[s], m->tau[s]);
      acc += m->wet_data->nu0_dot[0];
    }
    uvms_bench::sink(acc);
  });
  add("uvms_forward_dynamics_dry", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      uvms::forward_dynamics(*m->dry, *m->dry_data, m->states[s], m->h0[s], m->tau[s]);
      acc += m->dry_data->nu0_dot[0];
    }
    uvms_bench::sink(acc);
  });
  add("uvms_inverse_dynamics", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      acc += uvms::inverse_dynamics(*m->wet, *m->wet_data, m->states[s], m->nu0_dot[s],
                                    m->qddot[s])[0];
    }
    uvms_bench::sink(acc);
  });
  add("uvms_mass_matrix", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k)
      acc += uvms::mass_matrix(*m->wet, *m->wet_data, m->states[k % kPool])(0, 6);
    uvms_bench::sink(acc);
  });
  add("uvms_rk4_step", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      m->x = m->states[s];
      uvms::integrate_step(*m->wet, *m->wet_data, *m->work, uvms::Integrator::RK4, kDt, m->h0[s],
                           m->tau[s], m->x);
      acc += m->x.nu0[0];
    }
    uvms_bench::sink(acc);
  });
  add("uvms_rk4_step_dry", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      m->x = m->states[s];
      uvms::integrate_step(*m->dry, *m->dry_data, *m->work, uvms::Integrator::RK4, kDt, m->h0[s],
                           m->tau[s], m->x);
      acc += m->x.nu0[0];
    }
    uvms_bench::sink(acc);
  });
  add("uvms_kinematics_jacobian", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const State& x = m->states[k % kPool];
      uvms::forward_kinematics(*m->wet, *m->wet_data, x.p0_W, x.Q0, x.q);
      acc += uvms::jacobian(*m->wet, *m->wet_data)(0, 6);
    }
    uvms_bench::sink(acc);
  });
#if UVMS_BENCH_HAVE_PINOCCHIO
  add("pinocchio_aba", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      acc += pinocchio::aba(m->pin, *m->pin_data, m->pin_q[s], m->pin_v[s], m->pin_tau[s])[0];
    }
    uvms_bench::sink(acc);
  });
  add("pinocchio_aba_world", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      acc += pinocchio::aba(m->pin, *m->pin_data, m->pin_q[s], m->pin_v[s], m->pin_tau[s],
                            pinocchio::Convention::WORLD)[0];
    }
    uvms_bench::sink(acc);
  });
  add("pinocchio_rnea", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k) {
      const std::size_t s = k % kPool;
      acc += pinocchio::rnea(m->pin, *m->pin_data, m->pin_q[s], m->pin_v[s], m->pin_a[s])[0];
    }
    uvms_bench::sink(acc);
  });
  add("pinocchio_crba", [m](std::size_t iters) {
    double acc = 0.0;
    for (std::size_t k = 0; k < iters; ++k)
      acc += pinocchio::crba(m->pin, *m->pin_data, m->pin_q[k % kPool])(0, 6);
    uvms_bench::sink(acc);
  });
#endif
#if UVMS_BENCH_HAVE_MUJOCO
  auto mj_kernel = [m](mjModel* model, mjData* d, bool step) {
    return [m, model, d, step](std::size_t iters) {
      double acc = 0.0;
      const int nq = model->nq, nv = model->nv;
      for (std::size_t k = 0; k < iters; ++k) {
        const std::size_t s = k % kPool;
        mju_copy(d->qpos, m->mj_qpos[s].data(), nq);
        mju_copy(d->qvel, m->mj_qvel[s].data(), nv);
        if (step)
          mj_step(model, d);
        else
          mj_forward(model, d);
        acc += d->qacc[0];
      }
      uvms_bench::sink(acc);
    };
  };
  add("mujoco_step_rk4", mj_kernel(m->mj_dry, m->mj_dry_data, true));
  add("mujoco_step_rk4_fluid", mj_kernel(m->mj_fluid, m->mj_fluid_data, true));
  add("mujoco_forward", mj_kernel(m->mj_dry, m->mj_dry_data, false));
  add("mujoco_forward_fluid", mj_kernel(m->mj_fluid, m->mj_fluid_data, false));
#endif
}

// ------------------------------------------------------------------------------------------------
// Ratios: numerator and denominator kernels (kernel, model), taken within one run.

struct RatioDef {
  std::string name, num_kernel, num_model, den_kernel, den_model;
};

std::vector<RatioDef> ratio_definitions() {
  const std::string cs = "paper", br = "bluerov2_alpha5";
  return {
      {"forward_dynamics_vs_pinocchio_aba", "uvms_forward_dynamics", cs, "pinocchio_aba", cs},
      {"forward_dynamics_dry_vs_pinocchio_aba", "uvms_forward_dynamics_dry", cs, "pinocchio_aba",
       cs},
      {"forward_dynamics_vs_pinocchio_aba_world", "uvms_forward_dynamics", cs,
       "pinocchio_aba_world", cs},
      {"inverse_dynamics_vs_pinocchio_rnea", "uvms_inverse_dynamics", cs, "pinocchio_rnea", cs},
      {"mass_matrix_vs_pinocchio_crba", "uvms_mass_matrix", cs, "pinocchio_crba", cs},
      {"rk4_step_vs_mujoco_step", "uvms_rk4_step", cs, "mujoco_step_rk4_fluid", cs},
      {"rk4_step_dry_vs_mujoco_step_dry", "uvms_rk4_step_dry", cs, "mujoco_step_rk4", cs},
      {"forward_dynamics_dry_vs_mujoco_forward", "uvms_forward_dynamics_dry", cs, "mujoco_forward",
       cs},
      {"hydrodynamics_overhead_forward_dynamics", "uvms_forward_dynamics", cs,
       "uvms_forward_dynamics_dry", cs},
      {"rk4_step_over_forward_dynamics", "uvms_rk4_step", cs, "uvms_forward_dynamics", cs},
      {"forward_dynamics_scaling_64_over_8", "uvms_forward_dynamics", "paper_chain_64",
       "uvms_forward_dynamics", "paper_chain_8"},
      {"pinocchio_aba_scaling_64_over_8", "pinocchio_aba", "paper_chain_64", "pinocchio_aba",
       "paper_chain_8"},
      {"mujoco_step_scaling_64_over_8", "mujoco_step_rk4_fluid", "paper_chain_64",
       "mujoco_step_rk4_fluid", "paper_chain_8"},
      // the second platform, against the same targets as the case study
      {"forward_dynamics_vs_pinocchio_aba_bluerov2_alpha5", "uvms_forward_dynamics", br,
       "pinocchio_aba", br},
      {"forward_dynamics_dry_vs_pinocchio_aba_bluerov2_alpha5", "uvms_forward_dynamics_dry", br,
       "pinocchio_aba", br},
      {"inverse_dynamics_vs_pinocchio_rnea_bluerov2_alpha5", "uvms_inverse_dynamics", br,
       "pinocchio_rnea", br},
      {"mass_matrix_vs_pinocchio_crba_bluerov2_alpha5", "uvms_mass_matrix", br, "pinocchio_crba",
       br},
      {"rk4_step_vs_mujoco_step_bluerov2_alpha5", "uvms_rk4_step", br, "mujoco_step_rk4_fluid", br},
      {"rk4_step_dry_vs_mujoco_step_dry_bluerov2_alpha5", "uvms_rk4_step_dry", br,
       "mujoco_step_rk4", br},
  };
}

// ------------------------------------------------------------------------------------------------
// Real-time factor: 20 s of the paper model at 1 kHz, zero inputs, Simulator::step loop.

double realtime_factor_once(double sim_time) {
  const uvms::ChainModel model(uvms::paper_parameters());
  uvms::Simulator sim(model, kDt);
  const Vector6 h0 = Vector6::Zero();
  const VectorX tau = VectorX::Zero(model.n_links());
  const long steps = std::lround(sim_time / kDt);
  const auto t0 = uvms_bench::Clock::now();
  for (long k = 0; k < steps; ++k) sim.step(h0, tau);
  const auto t1 = uvms_bench::Clock::now();
  const State& x = sim.state();
  if (!x.nu0.allFinite() || !x.qdot.allFinite() || !x.q.allFinite())
    throw std::runtime_error("real-time-factor simulation diverged (non-finite state)");
  uvms_bench::sink(x.q[0]);
  return sim.time() / std::chrono::duration<double>(t1 - t0).count();
}

// ------------------------------------------------------------------------------------------------
// Machine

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

// ------------------------------------------------------------------------------------------------
// JSON (flat writer: strings are escaped, non-finite numbers become null)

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

  const std::vector<uvms::ChainParameters> timed = timed_models(opt.quick);
  if (!opt.mjcf_dir.empty()) {  // for run.py's Python fallback: the MuJoCo models as files
    for (const uvms::ChainParameters& p : timed) {
      const uvms::ChainParameters dry = uvms::make_dry(p);
      const std::string base = opt.mjcf_dir + "/" + p.name;
      std::ofstream(base + ".xml") << uvms_bench::build_mjcf(dry, false);
      std::ofstream(base + "_fluid.xml") << uvms_bench::build_mjcf(dry, true);
    }
    std::cout << "wrote MJCF for " << timed.size() << " models to " << opt.mjcf_dir << "\n";
    return 0;
  }

  std::mt19937 rng(20240607u);
  std::vector<std::unique_ptr<Models>> models;
  try {
    for (const uvms::ChainParameters& p : timed) {
      models.push_back(build_models(p, rng, opt.perturb_peers));
      verify_peers(*models.back(), rng);
    }
  } catch (const std::exception& e) {
    std::cerr << "\n*** FATAL: " << e.what() << " ***\n\n";
    return 2;
  }
  std::cerr << "verified: peer models match uvms (dry) to " << kVerifyTol << " relative on "
            << models.size() << " models\n";

  std::vector<Kernel> kernels;
  for (auto& m : models) add_kernels(*m, kernels);
  if (opt.count_flops > 0) {
    if (!FLOPGRIND_AVAILABLE) {
      std::cerr << "uvms_bench_dynamics: built without valgrind/valgrind.h: no --count-flops\n";
      return 64;
    }
    uvms_bench::count_flops(kernels, static_cast<std::size_t>(opt.count_flops));
    return 0;
  }
  for (auto& k : kernels) uvms_bench::calibrate(k, opt.target_ns);

  const std::vector<RatioDef> ratio_defs = ratio_definitions();
  auto index_of = [&](const std::string& kernel, const std::string& model) -> int {
    for (std::size_t i = 0; i < kernels.size(); ++i)
      if (kernels[i].name == kernel && kernels[i].model == model) return static_cast<int>(i);
    return -1;
  };

  const std::size_t K = kernels.size();
  std::vector<std::vector<double>> run_medians(K), run_best(K);
  std::vector<std::vector<double>> ratio_runs(ratio_defs.size());
  std::vector<double> rtf_runs;
  const auto wall0 = uvms_bench::Clock::now();
  for (int r = 0; r < opt.runs; ++r) {
    const uvms_bench::RunResult rr = uvms_bench::run_once(kernels, opt.samples);
    for (std::size_t i = 0; i < K; ++i) {
      run_medians[i].push_back(rr.median_ns[i]);
      run_best[i].push_back(rr.best_ns[i]);
    }
    for (std::size_t j = 0; j < ratio_defs.size(); ++j) {
      const int a = index_of(ratio_defs[j].num_kernel, ratio_defs[j].num_model);
      const int b = index_of(ratio_defs[j].den_kernel, ratio_defs[j].den_model);
      if (a >= 0 && b >= 0)
        ratio_runs[j].push_back(rr.median_ns[static_cast<std::size_t>(a)] /
                                rr.median_ns[static_cast<std::size_t>(b)]);
    }
    try {
      rtf_runs.push_back(realtime_factor_once(opt.sim_time));
    } catch (const std::exception& e) {
      std::cerr << "*** FATAL: " << e.what() << " ***\n";
      return 3;
    }
    std::cerr << "run " << (r + 1) << "/" << opt.runs << " done\n";
  }
  const double wall_s = std::chrono::duration<double>(uvms_bench::Clock::now() - wall0).count();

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
    << "    \"eigen\": "
    << jstr(std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
            std::to_string(EIGEN_MINOR_VERSION))
    << ",\n";
#if UVMS_BENCH_HAVE_PINOCCHIO
  j << "    \"pinocchio\": " << jstr(PINOCCHIO_VERSION) << ",\n";
#else
  j << "    \"pinocchio\": null,\n";
#endif
#if UVMS_BENCH_HAVE_MUJOCO
  j << "    \"mujoco\": " << jstr(mj_versionString()) << ",\n"
    << "    \"mujoco_c_api\": true\n";
#else
  j << "    \"mujoco\": null,\n    \"mujoco_c_api\": false\n";
#endif
  j << "  },\n  \"method\": {\n"
    << "    \"quick\": " << (opt.quick ? "true" : "false") << ",\n"
    << "    \"runs\": " << opt.runs << ",\n"
    << "    \"samples_per_run\": " << opt.samples << ",\n"
    << "    \"target_sample_ns\": " << jnum(opt.target_ns) << ",\n"
    << "    \"state_pool\": " << kPool << ",\n"
    << "    \"wall_s\": " << jnum(wall_s) << ",\n"
    << "    \"realtime_factor_sim\": "
    << jstr("paper model, Simulator::step (RK4, dt = 1 ms) from the default state, zero inputs, " +
            std::to_string(std::lround(opt.sim_time)) + " s simulated per run, one per run")
    << ",\n"
    << "    \"summary\": "
    << jstr(
           "median over runs of the per-run median of per-call ns; min/max over the per-run "
           "medians; best_sample_ns is the fastest single sample; ratios per run, then the "
           "same summary")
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
      j << (first ? "" : ",\n") << "      " << jstr(kernels[i].model)
        << ": {\"n_links\": " << kernels[i].n_links << ", \"median_ns\": " << jnum(s.median)
        << ", \"min_ns\": " << jnum(s.min) << ", \"max_ns\": " << jnum(s.max)
        << ", \"best_sample_ns\": " << jnum(best) << ", \"calls_per_sample\": " << kernels[i].iters
        << "}";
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
  const Summary rtf = uvms_bench::summarize(rtf_runs);
  j << "\n  },\n"
    << "  \"realtime_factor_sim\": " << jnum(rtf.median) << ",\n"
    << "  \"realtime_factor_sim_min\": " << jnum(rtf.min) << ",\n"
    << "  \"realtime_factor_sim_max\": " << jnum(rtf.max) << "\n}\n";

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

  // a short human-readable summary on stderr
  std::fprintf(stderr, "%-28s %-16s %12s %12s %12s\n", "kernel", "model", "median ns", "min",
               "max");
  for (std::size_t i = 0; i < K; ++i) {
    const Summary s = uvms_bench::summarize(run_medians[i]);
    std::fprintf(stderr, "%-28s %-16s %12.0f %12.0f %12.0f\n", kernels[i].name.c_str(),
                 kernels[i].model.c_str(), s.median, s.min, s.max);
  }
  std::fprintf(stderr, "real-time factor (paper, 1 kHz RK4): %.0f (min %.0f, max %.0f)\n",
               rtf.median, rtf.min, rtf.max);
  return 0;
}
