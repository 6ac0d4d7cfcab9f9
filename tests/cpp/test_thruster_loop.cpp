// Thrusters in the closed loop (sim/thruster_loop.hpp, sim/closed_loop.hpp) on the paper's case
// study with a TEST layout (the published NPS AUV II has no thrusters: eight vectored
// thrusters placed like the BlueROV2 Heavy's, scaled to the 5.3 m hull; not a real vehicle):
// with ample limits and no lag the run tracks like the ideal actuator; the thrusts stay within
// the limits and the log holds the allocator's report; a saturated run freezes the vehicle's
// Eq. (16) on the rows of the limited DOFs while they are limited; a failed thruster, told or not
// told to the allocator, gives a finite run; the thrusters: section of a scenario file reads back
// what was written; bad input is named.

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "uvms/control/regressor.hpp"
#include "uvms/model/thrusters.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/sim/thruster_loop.hpp"
#ifdef UVMS_HAVE_YAML
#include "uvms/io/scenario.hpp"
#endif

namespace uvms::thruster_loop_test {
namespace {

/// The test layout: BlueROV2 Heavy geometry ×(10, 4, 3), limits `lim` [N] (reverse 0.8 lim).
ThrusterLayout paper_test_layout(double lim, double tau) {
  ThrusterLayout L = bluerov2_heavy_thrusters();
  L.name = "paper_test";
  for (Thruster& t : L.thrusters) {
    t.position = t.position.cwiseProduct(Vector3(10.0, 4.0, 3.0));
    t.max_forward = lim;
    t.max_reverse = 0.8 * lim;
    t.time_constant = tau;
  }
  return L;
}

Scenario with_thrusters(double lim, double tau) {
  Scenario cs = paper_scenario();
  cs.thrusters.layout = paper_test_layout(lim, tau);
  return cs;
}

constexpr int kSteps = 3000;  // 3 s

TEST(ThrusterLoop, AmpleLimitsTrackLikeTheIdealActuator) {
  ClosedLoop ideal = make_closed_loop(paper_scenario());
  ClosedLoop thr = make_closed_loop(with_thrusters(1e5, 0.0));
  CycleLog a, b;
  ideal.run(kSteps, a, 100);
  thr.run(kSteps, b, 100);
  const MatrixXr thrust = b.matrix("thrust"), h0 = b.matrix("h0");
  ASSERT_EQ(thrust.cols(), 8);
  ASSERT_EQ(thrust.rows(), a.size());
  EXPECT_EQ(a.matrix("thrust").cols(), 0);  // the ideal log has no thruster columns
  EXPECT_EQ(a.n_thrusters(), 0);
  // B u = h₀ up to the ε-regularisation: the end-effector error stays the ideal one
  EXPECT_LT((a.matrix("e_p") - b.matrix("e_p")).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((h0 - b.matrix("h0_achieved")).cwiseAbs().maxCoeff(), 1e-2 * h0.cwiseAbs().maxCoeff());
  const std::vector<std::int64_t> dofs =
      b.column<std::int64_t>(static_cast<std::size_t>(cycle_column_index("dofs_limited")));
  ASSERT_EQ(dofs.size(), static_cast<std::size_t>(a.size()));
  EXPECT_EQ(*std::max_element(dofs.begin(), dofs.end()), 0);
}

TEST(ThrusterLoop, SaturatedRunFreezesTheAdaptationOnTheLimitedDofsWhileLimited) {
  // 450 N: short in the first second (from the 30 % initial estimation error), then enough.
  // While the allocator reports DOFs limited, the vehicle's Eq. (16) drops the rows of its
  // regressor of those DOFs (computed here by hand from s₀ and R₀ of the same period); the
  // links keep adapting.
  Scenario cs = with_thrusters(450.0, 0.05);
  cs.controller.freeze_adaptation_when_saturated = true;
  ClosedLoop loop = make_closed_loop(cs);
  const Allocator& al = loop.thrusters().allocator();
  const Matrix9 K0 = cs.controller.bodies[0].K_theta;
  int limited = 0, free_steps = 0, links_moved = 0, partial = 0;
  VectorX th_prev(kParamsPerBody * 7), th(kParamsPerBody * 7);
  loop.controller().theta_hat_into(th_prev);
  for (int k = 0; k < kSteps; ++k) {
    ASSERT_TRUE(loop.step().ok()) << k;
    const AllocationReport& r = loop.thrusters().report();
    for (int i = 0; i < 8; ++i) {
      ASSERT_GE(r.thrust[i], al.lower()[i]);
      ASSERT_LE(r.thrust[i], al.upper()[i]);
      ASSERT_LE(std::abs(loop.thrusters().plant().thrust()[i]), 450.0);
    }
    loop.controller().theta_hat_into(th);
    if (r.limited()) {
      ++limited;
      partial += r.dofs_limited != 0x3f;
      const Matrix69 Y = regressor(loop.controller().body_rotation(0));
      Vector6 s0 = loop.controller().s()[0];
      for (int d = 0; d < 6; ++d)
        if (r.dof_limited(d)) s0[d] = 0.0;  // Eq. (16) frozen on this row
      const Vector9 expected =
          th_prev.head<kParamsPerBody>() + 1e-3 * K0.inverse() * (Y.transpose() * s0);
      ASSERT_LT((th.head<kParamsPerBody>() - expected).cwiseAbs().maxCoeff(),
                1e-12 * (1.0 + expected.cwiseAbs().maxCoeff()))
          << k;
      links_moved +=
          th.tail(th.size() - kParamsPerBody) != th_prev.tail(th.size() - kParamsPerBody);
    } else if (th != th_prev) {
      ++free_steps;
    }
    th_prev = th;
  }
  EXPECT_GT(limited, 100);
  EXPECT_GT(partial, 0);      // some periods limit some DOFs, not all
  EXPECT_GT(links_moved, 0);  // the links adapt through the limited periods
  EXPECT_GT(free_steps, 0);   // and the vehicle adapts when not limited
  // the same run without the link to the allocator adapts through the limited periods
  cs.thrusters.adaptation_follows_allocation = false;
  ClosedLoop loose = make_closed_loop(cs);
  int moved = 0;
  loose.controller().theta_hat_into(th_prev);
  for (int k = 0; k < 500; ++k) {
    ASSERT_TRUE(loose.step().ok());
    loose.controller().theta_hat_into(th);
    if (loose.thrusters().report().limited() && th != th_prev) ++moved;
    th_prev = th;
  }
  EXPECT_GT(moved, 0);
}

TEST(ThrusterLoop, FailedThrusterReconfiguredOrUnknown) {
  for (bool informed : {true, false}) {
    Scenario cs = with_thrusters(2000.0, 0.05);
    ThrusterFault f;
    f.thruster = 4;
    f.time = 1.0;
    f.health = ThrusterHealth::failed();
    f.allocator_informed = informed;
    cs.thrusters.faults.push_back(f);
    ClosedLoop loop = make_closed_loop(cs);
    CycleLog log;
    loop.run(kSteps, log, 10);
    EXPECT_TRUE(log.matrix("e_p").allFinite());
    EXPECT_EQ(loop.thrusters().plant().thrust()[4], 0.0);
    // the allocator commands the failed thruster iff it was not told
    EXPECT_EQ(loop.thrusters().report().thrust[4] == 0.0, informed) << informed;
    EXPECT_EQ(loop.thrusters().analysis().rank, 6);
    Vector3 e_p, e_o;  // after the last period
    loop.end_effector_error(e_p, e_o);
    EXPECT_LT(e_p.norm(), 0.2) << informed;
  }
}

TEST(ThrusterLoop, ConfigValidationNamesTheField) {
  ThrusterConfig c;
  c.layout = paper_test_layout(100.0, 0.0);
  ThrusterFault f;
  f.thruster = 9;
  c.faults.push_back(f);
  try {
    c.validate();
    ADD_FAILURE() << "accepted a bad thruster index";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("thrusters.faults[0].thruster:"), std::string::npos)
        << e.what();
  }
  c.faults[0].thruster = 2;
  c.faults[0].health = ThrusterHealth::stuck(1e4);
  try {
    c.validate();
    ADD_FAILURE() << "accepted a bad stuck thrust";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("thrusters.faults[0].health.stuck_thrust:"),
              std::string::npos)
        << e.what();
  }
}

#ifdef UVMS_HAVE_YAML
TEST(ThrusterLoop, ScenarioSectionRoundTrips) {
  Scenario cs = with_thrusters(300.0, 0.02);
  cs.thrusters.allocator.dof_weights << 1, 2, 3, 4, 5, 6;
  ThrusterFault f;
  f.thruster = 3;
  f.time = 2.5;
  f.health = ThrusterHealth::stuck(-12.0);
  f.allocator_informed = false;
  cs.thrusters.faults.push_back(f);
  const std::string text = scenario_to_yaml(cs, "thr");
  const Scenario back = load_scenario_string(text);
  EXPECT_TRUE(detail::same_thrusters(back.thrusters, cs.thrusters)) << text;
  // the named layout is written by name
  Scenario named = paper_scenario();
  named.thrusters.layout = bluerov2_heavy_thrusters();
  const std::string t2 = scenario_to_yaml(named, "named");
  EXPECT_NE(t2.find("layout: bluerov2_heavy"), std::string::npos);
  // and the ideal one not at all
  EXPECT_EQ(scenario_to_yaml(paper_scenario(), "p").find("thrusters:"), std::string::npos);
  // a bad value names its path
  std::string bad = text;
  bad.replace(bad.find("state: stuck"), 12, "state: melted");
  try {
    (void)load_scenario_string(bad, "bad.yaml");
    ADD_FAILURE() << "accepted a bad state";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("thrusters.faults[0].state"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("melted"), std::string::npos) << e.what();
  }
}
#endif

}  // namespace
}  // namespace uvms::thruster_loop_test
