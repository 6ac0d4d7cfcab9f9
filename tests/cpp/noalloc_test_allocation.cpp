// No heap allocation in the allocator's step and the plant's thruster step (STYLE.md section 8,
// item 6): Allocator::allocate on the BlueROV2 Heavy layout, warm and cold, unsaturated and
// saturated, healthy and with a failed, a stuck and a degraded thruster, at the iteration cap;
// ThrusterBank::step; ClosedLoop::step with thrusters and thruster faults told and not told to
// the allocator. The guards are defined in noalloc_test_simulator.cpp.

// clang-format off
#include "support/alloc_counter.hpp"
// clang-format on

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "uvms/control/allocation.hpp"
#include "uvms/model/thrusters.hpp"
#include "uvms/sim/closed_loop.hpp"
#include "uvms/sim/paper.hpp"
#include "uvms/sim/thruster_loop.hpp"

namespace uvms {
namespace {

using test::expect_no_allocation;

std::vector<Vector6> demands() {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<Vector6> out;
  for (int t = 0; t < 400; ++t) {
    const double s = t % 2 ? 20.0 : 400.0;  // unsaturated and saturated in turn
    Vector6 h;
    for (int k = 0; k < 6; ++k) h[k] = s * (k < 3 ? 1.0 : 0.2) * U(rng);
    out.push_back(h);
  }
  return out;
}

TEST(NoAllocation, AllocatorStep) {
  const std::vector<Vector6> hs = demands();
  for (bool warm : {true, false}) {
    for (int cap : {0, 1}) {
      AllocatorConfig c;
      c.warm_start = warm;
      c.max_iterations = cap;
      Allocator al(bluerov2_heavy_thrusters(), c);
      int iterations = 0;
      expect_no_allocation("Allocator::allocate", [&] {
        for (const Vector6& h : hs) iterations += al.allocate(h).iterations;
      });
      EXPECT_GT(iterations, 0);  // the active set ran
      // the readable form, and the two alternating (the kernel then rebuilds its factor)
      expect_no_allocation("Allocator::allocate_reference", [&] {
        for (std::size_t k = 0; k < hs.size(); ++k)
          (void)(k % 2 ? al.allocate(hs[k]) : al.allocate_reference(hs[k]));
      });
      ThrusterHealthMask h(8);
      h[1] = ThrusterHealth::failed();
      h[4] = ThrusterHealth::stuck(-10.0);
      h[6] = ThrusterHealth::degraded(0.6);
      al.set_health(h);
      expect_no_allocation("Allocator::allocate (faults)", [&] {
        for (const Vector6& d : hs) (void)al.allocate(d);
      });
    }
  }
}

TEST(NoAllocation, ThrusterBankStep) {
  ThrusterBank bank(bluerov2_heavy_thrusters());
  const VectorX u = (VectorX(8) << 10, -50, 60, -3, 0, 1, 2, 3).finished();
  double fz = 0.0;
  expect_no_allocation("ThrusterBank::step", [&] {
    for (int k = 0; k < 100; ++k) fz += bank.step(u, 1e-3)[2];
  });
  EXPECT_NE(fz, 0.0);
}

TEST(NoAllocation, ClosedLoopStepWithThrusters) {
  Scenario cs = paper_scenario();
  ThrusterLayout L = bluerov2_heavy_thrusters();
  for (Thruster& t : L.thrusters) {
    t.position *= 8.0;
    t.max_forward = t.max_reverse = 400.0;  // saturates in the first periods
    t.time_constant = 0.05;
  }
  cs.thrusters.layout = L;
  cs.controller.freeze_adaptation_when_saturated = true;
  ThrusterFault told, untold;
  told.thruster = 2;
  told.time = 0.01;
  untold.thruster = 6;
  untold.time = 0.02;
  untold.health = ThrusterHealth::stuck(30.0);
  untold.allocator_informed = false;
  cs.thrusters.faults = {told, untold};
  ClosedLoop loop = make_closed_loop(cs);
  int limited = 0;
  expect_no_allocation("ClosedLoop::step (thrusters)", [&] {
    for (int k = 0; k < 50; ++k) {
      (void)loop.step();
      limited += loop.thrusters().report().limited();
    }
  });
  EXPECT_GT(limited, 0);
  EXPECT_EQ(loop.thrusters().plant().thrust()[6], 30.0);
}

}  // namespace
}  // namespace uvms
