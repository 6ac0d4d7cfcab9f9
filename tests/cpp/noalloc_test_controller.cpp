// No heap allocation in the controller's real-time path (STYLE.md section 8, item 6):
// AdaptiveController::step (feed-forward off and on, with saturation), InverseKinematics::step
// (ArmOnly and WholeSystem), WaypointTrajectory::evaluate and ClosedLoop::step, on the paper's
// case study and on a 12-link chain on the same vehicle; and `uvms-rt --warm`'s dry run (the
// live IK and controller copy-assigned onto scratch copies, then stepped).
//
// The guards (a counting replacement of the global operator new/delete, and Eigen's runtime
// malloc guard with eigen_assert redefined so that it reports under NDEBUG) are defined in
// noalloc_test_simulator.cpp; support/alloc_counter.hpp gives access to them and must be
// included before any Eigen header.

// clang-format off
#include "support/alloc_counter.hpp"
// clang-format on

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "support/random.hpp"
#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/control/trajectory.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/spatial/quaternion.hpp"

namespace uvms {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kSteps = 50;  // steps per guarded run: enough to reach every branch repeatedly

using test::expect_no_allocation;

/// The paper's case study, and the same study with a 12-link chain on the same vehicle
/// (Smart-3S rows repeated; a posture away from singularities).
std::vector<Scenario> case_studies() {
  std::vector<Scenario> out{paper_scenario()};
  Scenario cs = paper_scenario();
  cs.plant = nps_auv2_chain_parameters(12);
  cs.nominal = cs.plant;
  cs.nominal.environment.current_W.setZero();
  cs.controller = paper_controller_config(ChainModel(cs.plant));
  cs.initial = State(12);
  for (int i = 0; i < 12; ++i) cs.initial.q[i] = 0.4 * std::sin(1.0 + i);
  out.push_back(cs);
  return out;
}

State moving_state(std::mt19937& rng, int n) {
  State x(n);
  x.p0_W = test::random_vector3(rng, -5.0, 5.0);
  x.Q0 = quat_to_wxyz(test::random_unit_quaternion(rng));
  x.nu0 = test::random_vector6(rng, -0.5, 0.5);
  x.q = test::random_vector(rng, n, -kPi, kPi);
  x.qdot = test::random_vector(rng, n, -0.5, 0.5);
  return x;
}

Desired moving_desired(std::mt19937& rng, int n) {
  Desired d(n);
  d.p0_W = test::random_vector3(rng, -5.0, 5.0);
  d.Q0 = quat_to_wxyz(test::random_unit_quaternion(rng));
  d.nu0 = test::random_vector6(rng, -0.5, 0.5);
  d.nu0_dot = test::random_vector6(rng, -0.5, 0.5);
  d.q = test::random_vector(rng, n, -kPi, kPi);
  d.qdot = test::random_vector(rng, n, -0.5, 0.5);
  d.qddot = test::random_vector(rng, n, -0.5, 0.5);
  return d;
}

// The guards must see an allocation when there is one, also in this translation unit (whose
// eigen_assert comes from support/alloc_counter.hpp).
std::vector<double> g_sink;

TEST(NoAllocController, GuardsSeeAllocationsInThisTranslationUnit) {
  const test::AllocCounts c = test::count_allocations([] { g_sink.assign(64, 1.0); });
  EXPECT_GE(c.news, 1);
  MatrixX m;
  const test::AllocCounts d = test::count_allocations([&] { m.resize(6, 20); });
  EXPECT_GE(d.eigen_mallocs, 1);
  EXPECT_EQ(m.size(), 120);
}

TEST(NoAllocController, AdaptiveControllerStepDoesNotAllocate) {
  std::mt19937 rng(test::kSeed);
  for (const Scenario& cs : case_studies()) {
    const ChainModel model(cs.plant);
    const int n = model.n_links();
    for (const bool feedforward : {false, true}) {
      for (const bool saturate : {false, true}) {
        ControllerConfig cfg = cs.controller;
        cfg.feedforward = feedforward;
        cfg.freeze_adaptation_when_saturated = saturate;
        if (saturate) {
          cfg.h0_max = Vector6::Constant(10.0);
          cfg.tau_max = VectorX::Constant(n, 1.0);
        }
        AdaptiveController ctrl(model, cfg);
        const State x = moving_state(rng, n);
        const Desired d = moving_desired(rng, n);
        const std::string what = model.parameters().name + " AdaptiveController::step (ff " +
                                 std::to_string(feedforward) + ", saturation " +
                                 std::to_string(saturate) + ")";
        expect_no_allocation(what, [&] {
          for (int k = 0; k < kSteps; ++k) ctrl.step(x, d, 1e-3);
        });
        EXPECT_TRUE(ctrl.h0().allFinite() && ctrl.tau().allFinite()) << what;
        VectorX theta(kParamsPerBody * model.n_bodies());
        expect_no_allocation(what + " theta_hat_into", [&] { ctrl.theta_hat_into(theta); });
        EXPECT_TRUE(theta.allFinite()) << what;
      }
    }
  }
}

TEST(NoAllocController, InverseKinematicsStepDoesNotAllocate) {
  for (const Scenario& cs : case_studies()) {
    const ChainModel model(cs.nominal);
    const WaypointTrajectory traj = scenario_trajectory(cs);
    for (const IkMode mode : {IkMode::ArmOnly, IkMode::WholeSystem}) {
      for (const double damping : {cs.ik.damping_max, 0.0}) {
        IkConfig cfg = cs.ik;
        cfg.mode = mode;
        cfg.damping_max = damping;
        cfg.sigma_threshold = 10.0;  // DLS branch always active when damping > 0
        InverseKinematics ik(model, cfg);
        ik.reset(cs.initial.p0_W, cs.initial.Q0, cs.initial.q);
        const std::string what = model.parameters().name + " InverseKinematics::step (mode " +
                                 std::to_string(static_cast<int>(mode)) + ", damping " +
                                 std::to_string(damping) + ")";
        double t = 1.0;
        expect_no_allocation(what, [&] {
          for (int k = 0; k < kSteps; ++k, t += 1e-3) (void)ik.step(traj.evaluate(t), 1e-3);
        });
        EXPECT_TRUE(ik.desired().qdot.allFinite()) << what;
      }
    }
  }
}

TEST(NoAllocController, TrajectoryEvaluateDoesNotAllocate) {
  const Scenario cs = paper_scenario();
  const WaypointTrajectory traj = scenario_trajectory(cs);
  double sum = 0.0;
  expect_no_allocation("WaypointTrajectory::evaluate", [&] {
    for (int k = 0; k < 2000; ++k) sum += traj.evaluate(0.01 * k).p.sum();  // through the hold
  });
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(NoAllocController, ClosedLoopStepDoesNotAllocate) {
  for (const Scenario& base : case_studies()) {
    for (const bool feedforward : {false, true}) {
      for (const IkMode mode : {IkMode::ArmOnly, IkMode::WholeSystem}) {
        Scenario cs = base;
        cs.controller.feedforward = feedforward;
        cs.ik.mode = mode;
        ClosedLoop loop = make_closed_loop(cs);
        const std::string what = cs.plant.name + " ClosedLoop::step (ff " +
                                 std::to_string(feedforward) + ", mode " +
                                 std::to_string(static_cast<int>(mode)) + ")";
        expect_no_allocation(what, [&] {
          for (int k = 0; k < kSteps; ++k) loop.step();
        });
        EXPECT_TRUE(loop.simulator().state().q.allFinite()) << what;
        // run() allocates only its log, before the loop: a second run into the same log, every
        // period or every 7th
        CycleLog log;
        loop.run(kSteps, log);
        expect_no_allocation(what + " run() into a sized log", [&] { loop.run(kSteps, log); });
        expect_no_allocation(what + " run(log_every 7) into a sized log",
                             [&] { loop.run(kSteps, log, 7); });
        EXPECT_EQ(log.size(), (kSteps + 6) / 7) << what;
      }
    }
  }
}

TEST(NoAllocController, FaultedClosedLoopStepDoesNotAllocate) {
  // every fault of sim/faults.hpp at once, the timed ones inside the run
  Scenario cs = paper_scenario();
  const int n = static_cast<int>(cs.initial.q.size());
  FaultConfig& f = cs.faults;
  f.noise_p0_W.setConstant(0.02);
  f.noise_attitude.setConstant(0.002);
  f.noise_nu0.setConstant(0.01);
  f.noise_q = VectorX::Constant(n, 1e-4);
  f.noise_qdot = VectorX::Constant(n, 1e-3);
  f.delay_periods = 3;
  f.h0_max.setConstant(2000.0);
  f.tau_max = VectorX::Constant(n, 300.0);
  f.lost_vehicle_direction = 2;
  f.lost_vehicle_direction_time = 0.01;
  f.lost_joint = n;
  f.lost_joint_time = 0.02;
  f.payload_mass = 20.0;
  f.payload_volume = 0.01;
  f.payload_time = 0.005;
  f.current_step_W = Vector3(0.3, 0.0, 0.0);
  f.current_step_time = 0.015;
  f.buoyancy_error = 0.02;
  f.buoyancy_error_time = 0.0;
  cs.controller.adaptation_scale_when_saturated = 0.1;
  ClosedLoop loop = make_closed_loop(cs);
  expect_no_allocation("faulted ClosedLoop::step", [&] {
    for (int k = 0; k < kSteps; ++k) loop.step();
  });
  EXPECT_EQ(loop.faults().plant_events_applied(), 3);
  EXPECT_TRUE(loop.simulator().state().q.allFinite());
  // reset undoes the plant events (allocation allowed: outside the loop)
  loop.reset(cs.initial);
  EXPECT_EQ(loop.faults().plant_events_applied(), 0);
  // run() with every fault, its rows (the end effector of each state read included) into a log
  // built before the loop, every period and every 3rd
  CycleLog log(n, kSteps);
  expect_no_allocation("faulted ClosedLoop::run", [&] { loop.run(kSteps, log); });
  EXPECT_EQ(log.size(), kSteps);
  EXPECT_EQ(loop.faults().plant_events_applied(), 3);
  loop.reset(cs.initial);
  expect_no_allocation("faulted ClosedLoop::run, log_every 3", [&] { loop.run(kSteps, log, 3); });
  EXPECT_EQ(log.size(), (kSteps + 2) / 3);
  EXPECT_TRUE(log.matrix("e_p").allFinite());
}

TEST(NoAllocController, WarmDryRunOnScratchCopiesDoesNotAllocate) {
  // what uvms-rt --warm does before each deadline: copy-assign the live IK and controller onto
  // scratch copies made before the loop (same sizes: the vectors and Eigen objects keep their
  // storage), then the next IK step and control computation on the copies
  for (const Scenario& cs : case_studies()) {
    ClosedLoop loop = make_closed_loop(cs);
    for (int k = 0; k < 5; ++k) loop.step();  // live objects away from their initial values
    InverseKinematics warm_ik(loop.inverse_kinematics());
    AdaptiveController warm_ctrl(loop.controller());
    for (int k = 0; k < 5; ++k) loop.step();
    const State& x = loop.simulator().state();
    const double dt = loop.dt();
    expect_no_allocation(cs.plant.name + " warm dry run", [&] {
      for (int k = 0; k < kSteps; ++k) {
        warm_ik = loop.inverse_kinematics();
        warm_ctrl = loop.controller();
        const PoseReference ref = loop.trajectory().evaluate(loop.time() + dt);
        warm_ctrl.compute(x, warm_ik.step(ref, dt));
      }
    });
    // the copies are the live objects' state: their computation is the live one's, bit for bit
    warm_ik = loop.inverse_kinematics();
    warm_ctrl = loop.controller();
    const PoseReference ref = loop.trajectory().evaluate(loop.time());
    const Desired& d_live = loop.inverse_kinematics().step(ref, dt);
    const Desired& d_warm = warm_ik.step(ref, dt);
    EXPECT_EQ(d_live.q, d_warm.q);
    EXPECT_EQ(d_live.qdot, d_warm.qdot);
    loop.controller().compute(x, d_live);
    warm_ctrl.compute(x, d_warm);
    EXPECT_EQ(loop.controller().h0(), warm_ctrl.h0());
    EXPECT_EQ(loop.controller().tau(), warm_ctrl.tau());
  }
}

}  // namespace
}  // namespace uvms
