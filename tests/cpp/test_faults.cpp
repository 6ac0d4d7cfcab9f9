// Tests of sim/faults.hpp and of the faults in ClosedLoop: validation naming the field, the
// deterministic noise source, the payload's combined parameters against an independent sum,
// the delay line, the command faults, the plant events and their reset, the slowed adaptation
// of Eq. (16) under saturation, and a short run of the paper's case study with every fault at
// once (finite everywhere, estimates inside the projection box). The long recovery runs are in
// tests/python/test_faults.py (Release module; a Debug ASan RK4 step costs ~5 ms here).

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "support/expect.hpp"
#include "uvms/control/adaptive_controller.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/faults.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/sim/simulator.hpp"

namespace uvms::faults_test {
namespace {

constexpr int kN = 6;  // links of the paper's arm

/// Expect validate(n) to throw a message naming `field` (and "got").
void expect_rejected(const FaultConfig& f, const std::string& field) {
  try {
    f.validate(kN);
    ADD_FAILURE() << "accepted a bad " << field;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("faults." + field + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(got "), std::string::npos) << msg;
  }
}

TEST(Faults, ValidationNamesTheFieldAndTheValue) {
  EXPECT_NO_THROW(FaultConfig().validate(kN));
  EXPECT_FALSE(FaultConfig().any());
  FaultConfig f;
  f.noise_p0_W[1] = -0.1;
  expect_rejected(f, "noise_p0_W");
  f = FaultConfig();
  f.noise_q = VectorX::Zero(kN - 1);
  expect_rejected(f, "noise_q");
  f = FaultConfig();
  f.noise_qdot = VectorX::Constant(kN, std::nan(""));
  expect_rejected(f, "noise_qdot");
  f = FaultConfig();
  f.delay_periods = -1;
  expect_rejected(f, "delay_periods");
  f = FaultConfig();
  f.h0_max[3] = 0.0;
  expect_rejected(f, "h0_max");
  f = FaultConfig();
  f.tau_max = VectorX::Constant(kN + 1, 10.0);
  expect_rejected(f, "tau_max");
  f = FaultConfig();
  f.lost_vehicle_direction = 6;
  expect_rejected(f, "lost_vehicle_direction");
  f = FaultConfig();
  f.lost_joint = kN + 1;
  f.lost_joint_time = 1.0;
  expect_rejected(f, "lost_joint");
  f = FaultConfig();
  f.payload_time = -1.0;
  expect_rejected(f, "payload_time");
  f = FaultConfig();
  f.payload_mass = -20.0;
  expect_rejected(f, "payload_mass");
  f = FaultConfig();
  f.current_step_W[0] = std::numeric_limits<double>::infinity();
  expect_rejected(f, "current_step_W");
  f = FaultConfig();
  f.buoyancy_error = -1.0;
  expect_rejected(f, "buoyancy_error");
  // the controller's new option
  ControllerConfig c = paper_scenario().controller;
  c.adaptation_scale_when_saturated = 1.5;
  EXPECT_THROW(c.validate(kN), std::invalid_argument);
}

TEST(Faults, NormalSourceIsDeterministicAndStandard) {
  NormalSource a(42), b(42), c(43);
  double sum = 0.0, sum2 = 0.0;
  bool differs = false;
  constexpr int kSamples = 20000;
  for (int k = 0; k < kSamples; ++k) {
    const double x = a();
    ASSERT_EQ(x, b()) << "sample " << k;  // same seed, same sequence, bit for bit
    differs = differs || x != c();
    sum += x;
    sum2 += x * x;
  }
  EXPECT_TRUE(differs);
  // mean and variance of N(0, 1): standard errors 1/√N ≈ 0.007 and √(2/N) ≈ 0.01 (5σ bounds)
  EXPECT_NEAR(sum / kSamples, 0.0, 0.035);
  EXPECT_NEAR(sum2 / kSamples, 1.0, 0.05);
  a.seed(42);
  NormalSource d(42);
  EXPECT_EQ(a(), d());
}

TEST(Faults, PayloadKeepsMassFirstMomentAndInertiaAboutTheOrigin) {
  const BodyParameters b = paper_parameters().links.back();
  const Vector3 r(0.05, -0.02, 0.3);
  const double m = 20.0, V = 0.01;
  const BodyParameters c = with_point_payload(b, m, V, r);
  EXPECT_DOUBLE_EQ(c.mass, b.mass + m);
  EXPECT_MATRIX_NEAR(c.mass * c.r_G, b.mass * b.r_G + m * r, 1e-12);
  EXPECT_DOUBLE_EQ(c.volume, b.volume + V);
  EXPECT_MATRIX_NEAR(c.volume * c.r_B, b.volume * b.r_B + V * r, 1e-14);
  // inertia about the frame origin is additive: I_O = I_G + m (|r_G|² I − r_G r_Gᵀ)
  const auto about_origin = [](double mass, const Vector3& rg, const Matrix3& I) -> Matrix3 {
    return I + mass * (rg.squaredNorm() * Matrix3::Identity() - rg * rg.transpose());
  };
  EXPECT_MATRIX_NEAR(about_origin(c.mass, c.r_G, c.I_G),
                     about_origin(b.mass, b.r_G, b.I_G) + about_origin(m, r, Matrix3::Zero()),
                     1e-10);
  EXPECT_NO_THROW(c.validate("payload"));
}

TEST(Faults, DelayLineReturnsTheMeasurementOfDPeriodsAgo) {
  const ChainModel model(paper_parameters());
  FaultConfig f;
  f.delay_periods = 3;
  FaultInjector inj(f, model);
  State x(kN);
  for (int k = 0; k < 10; ++k) {
    x.q[0] = k;
    const State& m = inj.measure(x);
    EXPECT_EQ(m.q[0], std::max(k - 3, 0)) << "call " << k;
  }
  // no sensor fault: the state itself, not a copy
  FaultInjector none(FaultConfig(), model);
  EXPECT_EQ(&none.measure(x), &x);
}

TEST(Faults, NoiseHasTheGivenStandardDeviationAndKeepsAUnitQuaternion) {
  const ChainModel model(paper_parameters());
  FaultConfig f;
  f.noise_p0_W = Vector3(0.1, 0.2, 0.3);
  f.noise_attitude.setConstant(0.01);
  f.noise_q = VectorX::Constant(kN, 1e-3);
  FaultInjector inj(f, model);
  const State x(kN);
  double s2 = 0.0, q2 = 0.0;
  constexpr int kSamples = 4000;
  for (int k = 0; k < kSamples; ++k) {
    const State& m = inj.measure(x);
    ASSERT_NEAR(m.Q0.norm(), 1.0, 1e-15) << "sample " << k;
    s2 += m.p0_W[2] * m.p0_W[2];
    q2 += m.q[3] * m.q[3];
    EXPECT_EQ(m.nu0, Vector6::Zero());  // σ = 0: untouched
  }
  // sample std dev within 5 standard errors (σ/√(2N) ≈ 1.1 % of σ)
  EXPECT_NEAR(std::sqrt(s2 / kSamples), 0.3, 0.3 * 0.06);
  EXPECT_NEAR(std::sqrt(q2 / kSamples), 1e-3, 1e-3 * 0.06);
}

TEST(Faults, LostDirectionAndLostJointZeroTheCommandFromTheirTime) {
  Scenario cs = paper_scenario();
  cs.faults.lost_vehicle_direction = 2;  // heave force
  cs.faults.lost_vehicle_direction_time = 0.005;
  cs.faults.lost_joint = 6;
  cs.faults.lost_joint_time = 0.010;
  ClosedLoop loop = make_closed_loop(cs);
  for (int k = 0; k < 15; ++k) {
    const double t = loop.time();
    loop.step();
    const AdaptiveController& c = loop.controller();
    EXPECT_EQ(loop.h0_command()[2], t >= 0.005 - 1e-12 ? 0.0 : c.h0()[2]) << "step " << k;
    EXPECT_EQ(loop.h0_command()[0], c.h0()[0]);
    EXPECT_EQ(loop.tau_command()[5], t >= 0.010 - 1e-12 ? 0.0 : c.tau()[5]) << "step " << k;
    EXPECT_EQ(loop.tau_command()[4], c.tau()[4]);
  }
  EXPECT_NE(loop.controller().h0()[2], 0.0);  // the controller still asks for it
}

TEST(Faults, PlantEventsSwapTheModelAtTheirTimeAndResetUndoesThem) {
  Scenario cs = paper_scenario();
  const ChainParameters p0 = cs.plant;
  cs.faults.payload_mass = 20.0;
  cs.faults.payload_volume = 0.01;
  cs.faults.payload_time = 0.003;
  cs.faults.current_step_W = Vector3(0.3, 0.0, 0.0);
  cs.faults.current_step_time = 0.006;
  cs.faults.buoyancy_error = 0.02;
  cs.faults.buoyancy_error_time = 0.0;
  ClosedLoop loop = make_closed_loop(cs);
  auto sim_p = [&]() -> const ChainParameters& { return loop.simulator().model().parameters(); };
  loop.step();  // t = 0: the buoyancy error
  EXPECT_DOUBLE_EQ(sim_p().vehicle.volume, p0.vehicle.volume * 1.02);
  EXPECT_EQ(sim_p().links.back().mass, p0.links.back().mass);
  for (int k = 0; k < 4; ++k) loop.step();  // t = 0.004 > 0.003: the payload
  EXPECT_DOUBLE_EQ(sim_p().links.back().mass, p0.links.back().mass + 20.0);
  EXPECT_MATRIX_NEAR(sim_p().environment.current_W, p0.environment.current_W, 0.0);
  for (int k = 0; k < 3; ++k) loop.step();  // t = 0.007: the current step
  EXPECT_MATRIX_NEAR(sim_p().environment.current_W, Vector3(0.3, 0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(sim_p().links.back().mass, p0.links.back().mass + 20.0);  // cumulative
  EXPECT_EQ(loop.faults().plant_events_applied(), 3);
  // the controller's nominal model is untouched
  EXPECT_EQ(loop.controller().model().parameters().links.back().mass, p0.links.back().mass);
  loop.reset(cs.initial);
  EXPECT_EQ(sim_p().vehicle.volume, p0.vehicle.volume);
  EXPECT_EQ(sim_p().links.back().mass, p0.links.back().mass);
  EXPECT_MATRIX_NEAR(sim_p().environment.current_W, p0.environment.current_W, 0.0);
}

TEST(Faults, FaultedRunsAreDeterministic) {
  Scenario cs = paper_scenario();
  cs.faults.noise_p0_W.setConstant(0.01);
  cs.faults.delay_periods = 2;
  cs.faults.payload_mass = 20.0;
  cs.faults.payload_time = 0.002;
  ClosedLoop a = make_closed_loop(cs);
  CycleLog la, lb;
  a.run(6, la);
  const MatrixX first = a.controller().theta_hat();
  // a second loop with the same seed gives the same log, bit for bit
  ClosedLoop b = make_closed_loop(cs);
  b.run(6, lb);
  EXPECT_MATRIX_NEAR(la.matrix("h0"), lb.matrix("h0"), 0.0);
  EXPECT_MATRIX_NEAR(la.matrix("q"), lb.matrix("q"), 0.0);
  EXPECT_MATRIX_NEAR(first, b.controller().theta_hat(), 0.0);
}

TEST(Faults, Eq16IsSlowedByTheScaleWhileSaturated) {
  // one compute at the initial state of the case study with tiny limits (saturated), then
  // adapt() with scale 1 and 0.5: the change of θ̂ halves (no projection bound is hit)
  const Scenario cs = paper_scenario();
  const ChainModel nominal(cs.nominal);
  ControllerConfig cfg = cs.controller;
  cfg.h0_max.setConstant(1.0);
  Desired d(kN);
  d.q = cs.initial.q;
  d.q[1] += 0.1;  // an error, so that s ≠ 0
  AdaptiveController full(nominal, cfg);
  cfg.adaptation_scale_when_saturated = 0.5;
  AdaptiveController slow(nominal, cfg);
  cfg.adaptation_scale_when_saturated = 0.0;
  AdaptiveController frozen(nominal, cfg);
  const MatrixX th0 = full.theta_hat();
  for (AdaptiveController* c : {&full, &slow, &frozen}) {
    c->compute(cs.initial, d);
    ASSERT_TRUE(c->saturated());
    c->adapt(1e-3);
  }
  const MatrixX d_full = full.theta_hat() - th0;
  ASSERT_GT(d_full.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_MATRIX_NEAR(slow.theta_hat() - th0, 0.5 * d_full, 1e-12 * th0.cwiseAbs().maxCoeff());
  EXPECT_MATRIX_NEAR(frozen.theta_hat(), th0, 0.0);
}

TEST(Faults, ShortCaseStudyWithEveryFaultStaysFiniteAndBounded) {
  // 300 periods (0.3 s) of the case study with every fault, the timed ones early, and
  // projection bounds on θ̂ (±3 × the largest true entry of each body, ±500 for the vehicle's
  // current entries); the long runs and the recoveries are in tests/python/test_faults.py
  Scenario cs = paper_scenario();
  const ChainModel plant(cs.plant);
  const std::vector<Vector9> th = true_restoring_parameters(plant);
  for (std::size_t i = 0; i < th.size(); ++i) {
    const double b = std::max(3.0 * th[i].cwiseAbs().maxCoeff(), 500.0);
    cs.controller.bodies[i].theta_min.setConstant(-b);
    cs.controller.bodies[i].theta_max.setConstant(b);
  }
  FaultConfig& f = cs.faults;
  f.noise_p0_W.setConstant(0.02);
  f.noise_attitude.setConstant(0.002);
  f.noise_nu0 << 0.01, 0.01, 0.01, 0.002, 0.002, 0.002;
  f.noise_q = VectorX::Constant(kN, 1e-4);
  f.noise_qdot = VectorX::Constant(kN, 1e-3);
  f.delay_periods = 3;
  f.h0_max.setConstant(3000.0);
  f.tau_max = VectorX::Constant(kN, 400.0);
  f.lost_vehicle_direction = 0;
  f.lost_vehicle_direction_time = 0.1;
  f.lost_joint = kN;
  f.lost_joint_time = 0.15;
  f.payload_mass = 20.0;
  f.payload_volume = 0.01;
  f.payload_time = 0.05;
  f.current_step_W = Vector3(0.3, 0.0, 0.0);
  f.current_step_time = 0.2;
  f.buoyancy_error = 0.02;
  f.buoyancy_error_time = 0.0;
  cs.controller.adaptation_scale_when_saturated = 0.1;
  ClosedLoop loop = make_closed_loop(cs);
  CycleLog log;
  loop.run(300, log);
  const MatrixXr h0 = log.matrix("h0"), tau = log.matrix("tau"),
                 theta_hat = log.matrix("theta_hat");
  EXPECT_TRUE(h0.allFinite() && tau.allFinite() && log.matrix("q").allFinite() &&
              log.matrix("nu0").allFinite() && theta_hat.allFinite() &&
              log.matrix("e_p").allFinite());
  for (std::size_t i = 0; i < th.size(); ++i) {
    const double b = cs.controller.bodies[i].theta_max[0];
    EXPECT_LE(theta_hat.middleCols(9 * static_cast<Eigen::Index>(i), 9).cwiseAbs().maxCoeff(), b)
        << "body " << i;
  }
  EXPECT_LE(h0.cwiseAbs().maxCoeff(), 3000.0);
  EXPECT_LE(tau.cwiseAbs().maxCoeff(), 400.0);
  EXPECT_EQ(loop.faults().plant_events_applied(), 3);
}

}  // namespace
}  // namespace uvms::faults_test
