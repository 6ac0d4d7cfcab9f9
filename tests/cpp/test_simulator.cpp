// Tests of the simulator's divergence handling (sim/simulator.hpp, sim/closed_loop.hpp) and of
// the stability limit of the integrators on the quadratic drag (sim/integrator.hpp): a step that
// meets a non-finite value keeps the last finite state and names the value; the run helpers
// throw DivergenceError with the samples before it; stable_speed_limits() follows from the
// body's parameters, and a body just below its limit integrates stably while one well above it
// diverges (and is caught).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "uvms/control/adaptive_controller.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/integrator.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/sim/simulator.hpp"

namespace uvms::simulator_test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// |R(z)| of RK4's stability polynomial R(z) = 1 + z + z²/2 + z³/6 + z⁴/24.
double rk4_amplification(double z) {
  return std::abs(1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0);
}

/// A lone neutral body whose surge obeys m u̇ = F − d u − q |u| u exactly: no arm, no current,
/// r_G = r_B = 0, diagonal inertia, added mass and damping (no Coriolis term for pure surge).
ChainParameters lone_body(double m, double m_a, double d, double q) {
  ChainParameters p = nps_auv2_chain_parameters(0);
  p.environment.current_W.setZero();
  BodyParameters& b = p.vehicle;
  b.mass = m;
  b.r_G.setZero();
  b.r_B.setZero();
  b.I_G = Matrix3::Identity() * 100.0;
  b.volume = m / p.environment.rho;  // neutral
  b.M_A = Matrix6::Zero();
  b.M_A(0, 0) = m_a;
  b.damping = Damping{};
  b.damping.D_lin(0, 0) = d;
  b.damping.D_quad[0] = q;
  return p;
}

double all_max_abs(const MatrixXr& m) { return m.size() == 0 ? 0.0 : m.cwiseAbs().maxCoeff(); }

TEST(Simulator, Rk4RealAxisStabilityBoundIsTheRootOfItsAmplification) {
  // the bound found here by bisection of |R(-x)| = 1, independent of the constant in the code
  double lo = 2.0, hi = 3.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (rk4_amplification(-mid) <= 1.0 ? lo : hi) = mid;
  }
  EXPECT_NEAR(stability_bound(Integrator::RK4), lo, 1e-12);
  EXPECT_LE(rk4_amplification(-0.999 * stability_bound(Integrator::RK4)), 1.0);
  EXPECT_GT(rk4_amplification(-1.001 * stability_bound(Integrator::RK4)), 1.0);
  EXPECT_EQ(stability_bound(Integrator::SemiImplicitEuler), 2.0);  // |1 + z| ≤ 1
}

TEST(Simulator, StableSpeedLimitsFollowFromMassDampingAndStep) {
  const ChainModel model(paper_parameters());
  const double dt = 1e-3;
  const MatrixX lim = stable_speed_limits(model, dt, Integrator::RK4);
  ASSERT_EQ(lim.rows(), model.n_bodies());
  ASSERT_EQ(lim.cols(), 6);
  // the vehicle's surge by hand from NPS AUV II (model/paper.hpp): m = 5454.54 kg,
  // X_u̇ = 565.7 kg, d = 100 N s/m, q = 54.1 N s²/m²
  const double c = stability_bound(Integrator::RK4);
  EXPECT_NEAR(lim(0, 0), (c * (5454.54 + 565.7) / dt - 100.0) / (2.0 * 54.1), 1e-6 * lim(0, 0));
  // roll has no quadratic damping: stable at any speed
  EXPECT_EQ(lim(0, 3), kInf);
  // every body: the formula from its own parameters
  for (int i = 0; i < model.n_bodies(); ++i) {
    const BodyModel& b = model.body(i);
    for (int k = 0; k < 6; ++k) {
      const double q = b.params.damping.D_quad[k] + (k < 3 ? b.params.damping.drag_norm : 0.0);
      const double expected =
          q == 0.0 ? kInf : (c * b.M(k, k) / dt - b.params.damping.D_lin(k, k)) / (2.0 * q);
      EXPECT_DOUBLE_EQ(lim(i, k), expected) << "body " << i << " axis " << k;
    }
  }
  // semi-implicit Euler: bound 2 instead of 2.785; a 10x smaller step: about 10x the speed
  const MatrixX lim_e = stable_speed_limits(model, dt, Integrator::SemiImplicitEuler);
  EXPECT_NEAR(lim_e(0, 0), (2.0 * (5454.54 + 565.7) / dt - 100.0) / (2.0 * 54.1), 1e-6);
  EXPECT_GT(stable_speed_limits(model, dt / 10, Integrator::RK4)(0, 0), 9.99 * lim(0, 0));
  // linear damping too stiff for the step even at rest: 0
  const ChainModel stiff(lone_body(1.0, 0.0, 1e4, 1.0));
  EXPECT_EQ(stable_speed_limits(stiff, dt, Integrator::RK4)(0, 0), 0.0);
  EXPECT_EQ(Simulator(model, dt).stable_speed_limits(), lim);
}

/// Surge speed after `steps` steps from u0 with the force F held (or the step that diverged).
struct SurgeRun {
  double u = 0.0;
  int diverged_at = 0;  // 0: did not diverge
  StepStatus status;
};
SurgeRun run_surge(const ChainModel& model, Integrator scheme, double dt, double u0, double F,
                   int steps) {
  Simulator sim(model, dt, scheme);
  State x(0);
  x.nu0[0] = u0;
  sim.set_state(x);
  Vector6 h0 = Vector6::Zero();
  h0[0] = F;
  const VectorX tau(0);
  SurgeRun r;
  for (int k = 1; k <= steps; ++k) {
    const double t_before = sim.time();
    const StepStatus s = sim.step(h0, tau);
    if (!s.ok()) {
      r.diverged_at = k;
      r.status = s;
      EXPECT_EQ(sim.time(), t_before) << "a diverged step must not advance the time";
      break;
    }
  }
  EXPECT_TRUE(first_non_finite(sim.state()).ok()) << "the kept state must be finite";
  r.u = sim.state().nu0[0];
  return r;
}

TEST(Simulator, JustBelowTheStableSpeedTheDragIsIntegratedStablyWellAboveItDiverges) {
  const double m = 50.0, m_a = 10.0, d = 5.0, q = 20.0, dt = 0.01;
  const ChainModel model(lone_body(m, m_a, d, q));
  for (Integrator scheme : {Integrator::RK4, Integrator::SemiImplicitEuler}) {
    const double s_max = stable_speed_limits(model, dt, scheme)(0, 0);
    EXPECT_NEAR(s_max, (stability_bound(scheme) * (m + m_a) / dt - d) / (2.0 * q), 1e-9 * s_max);
    auto force = [&](double u) { return d * u + q * u * u; };  // the steady speed of F is u
    // a constant force whose steady speed is 0.95 s_max, from slightly off it: settles on it
    const double u_ss = 0.95 * s_max;
    const SurgeRun below = run_surge(model, scheme, dt, 1.001 * u_ss, force(u_ss), 3000);
    EXPECT_EQ(below.diverged_at, 0);
    EXPECT_NEAR(below.u, u_ss, 1e-9 * u_ss) << "scheme " << static_cast<int>(scheme);
    // coasting from 0.95 s_max: the speed decays to (almost) rest
    const SurgeRun coast = run_surge(model, scheme, dt, 0.95 * s_max, 0.0, 3000);
    EXPECT_EQ(coast.diverged_at, 0);
    EXPECT_GT(coast.u, 0.0);
    EXPECT_LT(coast.u, 0.01 * s_max);
    // a steady speed of 2 s_max, from rest: diverges, caught at the first non-finite value
    const SurgeRun above = run_surge(model, scheme, dt, 0.0, force(2.0 * s_max), 3000);
    EXPECT_GT(above.diverged_at, 0) << "scheme " << static_cast<int>(scheme);
    EXPECT_EQ(above.status.quantity, SimQuantity::nu0);
    EXPECT_EQ(above.status.index, 0);
    EXPECT_FALSE(std::isfinite(above.status.value));
  }
  // RK4 coasting from 3 s_max (above the 1.76 s_max where its step stops contracting)
  const double s_rk4 = stable_speed_limits(model, dt, Integrator::RK4)(0, 0);
  EXPECT_GT(run_surge(model, Integrator::RK4, dt, 3.0 * s_rk4, 0.0, 100).diverged_at, 0);
}

TEST(Simulator, StepWithANonFiniteInputKeepsTheStateAndNamesTheInput) {
  const ChainModel model(paper_parameters());
  Simulator sim(model);
  State x(6);
  x.nu0[0] = 0.2;
  sim.set_state(x);
  const VectorX tau = VectorX::Zero(6);
  ASSERT_TRUE(sim.step(Vector6::Zero(), tau).ok());
  const State before = sim.state();
  const double t = sim.time();
  Vector6 h0 = Vector6::Zero();
  h0[4] = kNaN;
  const StepStatus s = sim.step(h0, tau);
  EXPECT_EQ(s.quantity, SimQuantity::h0);
  EXPECT_EQ(s.index, 4);
  EXPECT_EQ(s.time, t);  // an input: the time it would have been applied at
  EXPECT_EQ(s.describe(), "h0[4] = nan");
  EXPECT_EQ(sim.time(), t);
  EXPECT_EQ(sim.state().nu0, before.nu0);
  EXPECT_EQ(sim.state().q, before.q);
  VectorX bad_tau = tau;
  bad_tau[2] = -kInf;
  EXPECT_EQ(sim.step(Vector6::Zero(), bad_tau).describe(), "tau[2] = -inf");
  EXPECT_FALSE(sim.last_status().ok());
  // a later finite step goes on from the kept state
  EXPECT_TRUE(sim.step(Vector6::Zero(), tau).ok());
  EXPECT_TRUE(sim.last_status().ok());
  EXPECT_NEAR(sim.time(), t + sim.dt(), 1e-15);
}

TEST(Simulator, FirstNonFiniteNamesTheVelocitiesFirstThenThePoses) {
  State x(3);
  EXPECT_TRUE(first_non_finite(x).ok());
  EXPECT_EQ(first_non_finite(x).describe(), "");
  x.q[1] = -kInf;
  EXPECT_EQ(first_non_finite(x).describe(), "q[1] = -inf");
  x.Q0[2] = kNaN;
  EXPECT_EQ(first_non_finite(x).quantity, SimQuantity::Q0);
  x.p0_W[1] = kNaN;
  EXPECT_EQ(first_non_finite(x).describe(), "p0_W[1] = nan");
  x.qdot[2] = kInf;
  EXPECT_EQ(first_non_finite(x).describe(), "qdot[2] = inf");
  x.nu0[5] = kNaN;
  x.nu0[4] = -kInf;
  const StepStatus s = first_non_finite(x);
  EXPECT_EQ(s.quantity, SimQuantity::nu0);
  EXPECT_EQ(s.index, 4);
  EXPECT_EQ(s.value, -kInf);
  EXPECT_STREQ(quantity_name(SimQuantity::qdot), "qdot");
}

TEST(Simulator, AbsurdFiniteInputsRaiseDivergenceAtStepTwoKeepingTheRowsBefore) {
  // h0 = 1e12 N and N m, tau = 1e9 N m: after one step the light links move at ~3e17 m/s,
  // ~3e15 times the ~100 m/s RK4 is stable for at 1 kHz; the second step overflows
  Simulator sim(ChainModel(paper_parameters()), 1e-3);
  Vector6 h0;
  h0 << 1e12, 0, 0, 0, 0, 1e12;
  const VectorX tau = VectorX::Constant(6, 1e9);
  SimLog log;
  try {
    sim.run(100, h0, tau, log);
    FAIL() << "expected a DivergenceError";
  } catch (const DivergenceError& e) {
    EXPECT_EQ(e.step(), 2);
    EXPECT_NEAR(e.status().time, 0.002, 1e-15);
    EXPECT_FALSE(e.status().ok());
    const std::string msg = e.what();
    EXPECT_NE(msg.find("simulation diverged at step 2 (t = 0.002 s): " + e.status().describe()),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("the state is kept at t = 0.001 s"), std::string::npos) << msg;
    EXPECT_NE(msg.find("times the stable limit"), std::string::npos) << msg;
  }
  // the rows before it: t = 0 and t = 0.001, finite
  ASSERT_EQ(log.t.size(), 2);
  EXPECT_EQ(log.nu0.rows(), 2);
  EXPECT_EQ(log.q.rows(), 2);
  EXPECT_TRUE(log.t.allFinite() && log.p0_W.allFinite() && log.Q0.allFinite() &&
              log.nu0.allFinite() && log.q.allFinite() && log.qdot.allFinite());
  EXPECT_NEAR(log.t[1], 1e-3, 1e-15);
  // the simulator keeps the last finite state: the last row
  EXPECT_TRUE(first_non_finite(sim.state()).ok());
  EXPECT_NEAR(sim.time(), 1e-3, 1e-15);
  EXPECT_EQ(Vector6(log.nu0.row(1).transpose()), sim.state().nu0);
  const SpeedRatio r = sim.speed_ratio();
  EXPECT_GT(r.ratio, 1e10);
  EXPECT_GE(r.body, 1);  // a link: the lightest bodies spin fastest
  EXPECT_LE(r.body, 6);
  // the limit named is the model's
  EXPECT_EQ(r.limit, sim.stable_speed_limits()(r.body, r.axis));
  // with per-step inputs the same
  MatrixX H = h0.transpose().replicate(10, 1);
  MatrixX T = tau.transpose().replicate(10, 1);
  Simulator sim2(ChainModel(paper_parameters()), 1e-3);
  try {
    sim2.run(H, T, log);
    FAIL() << "expected a DivergenceError";
  } catch (const DivergenceError& e) {
    EXPECT_EQ(e.step(), 2);
  }
  EXPECT_EQ(log.t.size(), 2);
}

TEST(Simulator, ARunBelowTheLimitIsUnchangedByTheChecks) {
  // moderate inputs: no divergence, every row logged, the speeds far below the limit
  Simulator sim(ChainModel(paper_parameters()), 1e-3);
  Vector6 h0;
  h0 << 100, 50, 0, 0, 0, 20;
  SimLog log;
  sim.run(500, h0, VectorX::Constant(6, 1.0), log);
  EXPECT_EQ(log.t.size(), 501);
  EXPECT_TRUE(sim.last_status().ok());
  EXPECT_LT(sim.speed_ratio().ratio, 0.05);
}

TEST(ClosedLoop, AnAbsurdGainRaisesDivergenceWithTheRowsBeforeAndAFinitePlant) {
  Scenario cs = paper_scenario();
  for (BodyGains& g : cs.controller.bodies) g.K_v *= 1e12;
  ClosedLoop loop = make_closed_loop(cs);
  CycleLog log;
  Eigen::Index step = 0;
  try {
    loop.run(2000, log, 1);
    FAIL() << "expected a DivergenceError";
  } catch (const DivergenceError& e) {
    step = e.step();
    EXPECT_FALSE(e.status().ok());
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("closed loop diverged at control period " + std::to_string(step), 0), 0u)
        << msg;
  }
  ASSERT_GE(step, 1);
  EXPECT_EQ(log.size(), step - 1);  // the periods before the one that diverged
  for (const LogColumn& c : kCycleColumns) {
    if (c.type != LogColumn::kFloat64 || c.thrusters) continue;
    const MatrixXr m = log.matrix(c.name);
    EXPECT_EQ(m.rows(), step - 1) << c.name;
    EXPECT_TRUE(m.allFinite()) << c.name;
  }
  EXPECT_TRUE(first_non_finite(loop.simulator().state()).ok());
  EXPECT_LT(all_max_abs(log.matrix("p0_W")), std::numeric_limits<double>::max());
}

TEST(ClosedLoop, ANonFiniteCommandIsNotAppliedAndIsNamed) {
  ClosedLoop loop = make_closed_loop(paper_scenario());
  ASSERT_TRUE(loop.step().ok());
  const State before = loop.simulator().state();
  const double t = loop.time();
  Vector6 h0 = Vector6::Zero();
  VectorX tau = VectorX::Zero(6);
  tau[3] = kInf;
  const StepStatus s = loop.actuate(h0, tau);
  EXPECT_EQ(s.describe(), "tau[3] = inf");
  EXPECT_EQ(loop.time(), t);
  EXPECT_EQ(loop.simulator().state().q, before.q);
  const std::string msg =
      loop.simulator().divergence_error(s, 7, "closed loop", "control period").what();
  EXPECT_EQ(msg.rfind("closed loop diverged at control period 7 (t = ", 0), 0u) << msg;
  EXPECT_NE(msg.find("tau[3] = inf (command)"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("times the stable limit"), std::string::npos) << "the plant is slow: " << msg;
}

}  // namespace
}  // namespace uvms::simulator_test
