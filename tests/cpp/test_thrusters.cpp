// Tests of model/thrusters.hpp and control/allocation.hpp: B built from the geometry (m = r × f
// by components), the BlueROV2 Heavy sign pattern against ArduSub's VECTORED_6DOF factors,
// validation naming the field, rank loss named by direction, the allocator's optimality
// (a KKT check needing no solver: free thrusters have a zero gradient, thrusters at a bound a
// gradient of the right sign), the pseudo-inverse of the unsaturated case against the normal
// equations, cold = warm, the iteration cap keeps the thrusts feasible, health (failed, stuck,
// degraded), rank after every single and double failure against the group rule, capacity after
// losing T1 / T5 against an independent LP (HiGHS) table, and the thruster dynamics (time
// constant, exact discretisation for dt ≫ τ, dead band, asymmetric limits).
// The comparison with scipy's BVLS on thousands of demands is in tests/python/test_thrusters.py.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>

#include "uvms/control/allocation.hpp"
#include "uvms/model/thrusters.hpp"

namespace uvms::thrusters_test {
namespace {

void expect_throws_naming(const std::function<void()>& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "accepted a bad " << field;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(field + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find("(got "), std::string::npos) << msg;
  }
}

TEST(Thrusters, ColumnsAreForceAndMomentOfAUnitThrust) {
  const ThrusterLayout L = bluerov2_heavy_thrusters();
  const Matrix6T B = allocation_matrix(L);
  ASSERT_EQ(B.cols(), 8);
  for (int i = 0; i < 8; ++i) {
    const Vector3 r = L.thrusters[i].position;
    const Vector3 d = L.thrusters[i].axis / L.thrusters[i].axis.norm();
    EXPECT_NEAR(B.col(i).head<3>().norm(), 1.0, 1e-15);
    // m = r × f written out by components
    EXPECT_NEAR(B(3, i), r.y() * d.z() - r.z() * d.y(), 1e-15);
    EXPECT_NEAR(B(4, i), r.z() * d.x() - r.x() * d.z(), 1e-15);
    EXPECT_NEAR(B(5, i), r.x() * d.y() - r.y() * d.x(), 1e-15);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(B(k, i), d[k], 1e-15);
  }
  // an unnormalised axis gives the same column
  ThrusterLayout L2 = L;
  L2.thrusters[4].axis = Vector3(0, 0, 3.0);
  EXPECT_LT((allocation_matrix(L2) - B).cwiseAbs().maxCoeff(), 1e-15);
  // the figures of the reference derivation (von Benzon geometry, ArduSub signs)
  EXPECT_NEAR(B(3, 0), -0.0601, 5e-5);
  EXPECT_NEAR(B(5, 0), 0.1888, 5e-5);
  EXPECT_NEAR(B(3, 4), 0.218, 1e-12);
  EXPECT_NEAR(B(4, 4), -0.120, 1e-12);
}

TEST(Thrusters, BlueRov2SignsMatchArduSubVectored6DofFactors) {
  // AP_Motors6DOF.cpp, SUB_FRAME_VECTORED_6DOF: (roll, pitch, yaw, throttle, forward, lateral)
  const int f[8][6] = {{0, 0, 1, 0, -1, 1}, {0, 0, -1, 0, -1, -1}, {0, 0, -1, 0, 1, 1},
                       {0, 0, 1, 0, 1, -1}, {1, -1, 0, -1, 0, 0},  {-1, -1, 0, -1, 0, 0},
                       {1, 1, 0, -1, 0, 0}, {-1, 1, 0, -1, 0, 0}};
  const Matrix6T B = allocation_matrix(bluerov2_heavy_thrusters());
  for (int i = 0; i < 8; ++i) {
    // to (Fx, Fy, Fz, Mx, My, Mz): throttle up is −z in NED
    const int want[6] = {f[i][4], f[i][5], -f[i][3], f[i][0], f[i][1], f[i][2]};
    for (int k = 0; k < 6; ++k) {
      if (want[k] != 0) {
        EXPECT_EQ(B(k, i) > 0 ? 1 : -1, want[k]) << "motor " << i + 1 << " row " << k;
        EXPECT_GT(std::abs(B(k, i)), 0.1);
      } else {
        // the factors leave out the couplings of the horizontal thrusters' 8.5 cm depth
        EXPECT_LT(std::abs(B(k, i)), 0.07) << "motor " << i + 1 << " row " << k;
      }
    }
  }
}

TEST(Thrusters, ValidationNamesTheField) {
  ThrusterLayout L = bluerov2_heavy_thrusters();
  auto bad = [&](auto edit, const std::string& field) {
    ThrusterLayout b = L;
    edit(b);
    expect_throws_naming([&] { b.validate(); }, field);
  };
  bad([](ThrusterLayout& b) { b.thrusters[2].axis.setZero(); }, "thrusters[2].axis");
  bad([](ThrusterLayout& b) { b.thrusters[1].position[0] = std::nan(""); },
      "thrusters[1].position");
  bad([](ThrusterLayout& b) { b.thrusters[3].name = b.thrusters[0].name; }, "thrusters[3].name");
  bad([](ThrusterLayout& b) { b.thrusters[0].max_forward = 0.0; }, "thrusters[0].max_forward");
  bad([](ThrusterLayout& b) { b.thrusters[0].max_reverse = -1.0; }, "thrusters[0].max_reverse");
  bad([](ThrusterLayout& b) { b.thrusters[5].dead_band = -1.0; }, "thrusters[5].dead_band");
  bad([](ThrusterLayout& b) { b.thrusters[5].time_constant = std::nan(""); },
      "thrusters[5].time_constant");
  bad([](ThrusterLayout& b) { b.thrusters.resize(13, b.thrusters[0]); }, "thrusters");
  ThrusterHealthMask h(8);
  h[3] = ThrusterHealth::stuck(60.0);
  expect_throws_naming([&] { validate_health(L, h); }, "health[3].stuck_thrust");
  h[3] = ThrusterHealth::degraded(1.5);
  expect_throws_naming([&] { validate_health(L, h); }, "health[3].efficiency");
  expect_throws_naming([&] { validate_health(L, ThrusterHealthMask(7)); }, "health");
  expect_throws_naming([&] { (void)thruster_layout("bluerov3"); }, "layout");
  AllocatorConfig c;
  c.regularization = 0.0;
  expect_throws_naming([&] { Allocator a(L, c); }, "regularization");
  c = AllocatorConfig();
  c.dof_weights[4] = -1.0;
  expect_throws_naming([&] { Allocator a(L, c); }, "dof_weights");
  c = AllocatorConfig();
  c.thrust_weights = VectorX::Ones(3);
  expect_throws_naming([&] { Allocator a(L, c); }, "thrust_weights");
}

TEST(Thrusters, RankLossNamesTheDirection) {
  ThrusterLayout L = bluerov2_heavy_thrusters();
  L.thrusters.resize(4);  // the horizontal ones only
  const LayoutAnalysis a = analyse_layout(L, ThrusterHealthMask(4));
  EXPECT_EQ(a.rank, 3);
  EXPECT_NE(a.message.find("rank 3 < 6"), std::string::npos) << a.message;
  EXPECT_NE(a.message.find("heave (Fz)"), std::string::npos) << a.message;
  // the lost directions are orthogonal to every column
  EXPECT_LT((a.lost_directions.transpose() * allocation_matrix(L)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(a.capacity_positive[2], 0.0);
  EXPECT_TRUE((a.dofs_unproducible >> 2) & 1u);
  const LayoutAnalysis full = analyse_layout(bluerov2_heavy_thrusters(), ThrusterHealthMask(8));
  EXPECT_EQ(full.rank, 6);
  EXPECT_TRUE(full.message.empty());
  EXPECT_EQ(full.dofs_unproducible, 0);
}

/// Gradient of ½‖A u − b‖² for the allocator's stacked problem, built here from B.
VectorX gradient(const Allocator& al, const Vector6& h0, const VectorX& u) {
  const AllocatorConfig& c = al.config();
  const int n = al.size();
  MatrixX A = MatrixX::Zero(6 + n, n);
  VectorX b = VectorX::Zero(6 + n);
  A.topRows(6) = c.dof_weights.asDiagonal() * al.allocation_matrix();
  b.head(6) = c.dof_weights.cwiseProduct(h0);
  const double se = std::sqrt(c.regularization);
  A.bottomRows(n) = se * c.thrust_weights.asDiagonal();
  b.tail(n) = se * c.thrust_weights.cwiseProduct(c.preferred_thrust);
  return A.transpose() * (A * u - b);
}

/// KKT: u in the box; at a free thruster g = 0, at the lower bound g ≥ 0, at the upper g ≤ 0.
void expect_kkt(const Allocator& al, const Vector6& h0, const AllocationReport& r) {
  const VectorX u = r.thrust;
  const VectorX g = gradient(al, h0, u);
  const double tol = 1e-9 * (1.0 + g.cwiseAbs().maxCoeff() + h0.cwiseAbs().maxCoeff());
  for (int i = 0; i < al.size(); ++i) {
    const double lo = al.lower()[i], hi = al.upper()[i];
    ASSERT_GE(u[i], lo);
    ASSERT_LE(u[i], hi);
    if (lo == hi) continue;
    if (u[i] == lo)
      EXPECT_GE(g[i], -tol) << i;
    else if (u[i] == hi)
      EXPECT_LE(g[i], tol) << i;
    else
      EXPECT_NEAR(g[i], 0.0, tol) << i;
  }
}

Vector6 random_demand(std::mt19937_64& rng, double force, double moment) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Vector6 h;
  for (int k = 0; k < 3; ++k) h[k] = force * U(rng);
  for (int k = 3; k < 6; ++k) h[k] = moment * U(rng);
  return h;
}

TEST(Allocation, KktOnRandomAndSaturatedDemands) {
  const ThrusterLayout L = bluerov2_heavy_thrusters();
  // the optimum of every call, not the real-time budget: a cap far above the iterations needed
  AllocatorConfig wc;
  wc.max_iterations = 50;
  Allocator warm(L, wc), cold(L, [] {
    AllocatorConfig c;
    c.max_iterations = 50;
    c.warm_start = false;
    return c;
  }());
  std::mt19937_64 rng(7);
  int saturated = 0, max_it = 0;
  for (int t = 0; t < 3000; ++t) {
    const double scale = t % 3 == 0 ? 30.0 : 300.0;
    const Vector6 h0 = random_demand(rng, scale, 0.2 * scale);
    const AllocationReport rw = warm.allocate(h0);
    const AllocationReport rc = cold.allocate(h0);
    ASSERT_TRUE(rw.converged);
    ASSERT_TRUE(rc.converged);
    expect_kkt(warm, h0, rw);
    EXPECT_LT((rw.thrust - rc.thrust).cwiseAbs().maxCoeff(), 1e-9 * 50.0);
    EXPECT_LT((rw.achieved - warm.allocation_matrix() * rw.thrust).norm(), 1e-12);
    EXPECT_LT((rw.unallocated - (h0 - rw.achieved)).norm(), 1e-12);
    if (rw.thrusters_limited) ++saturated;
    max_it = std::max(max_it, rw.iterations);
    // the limited flags: a thruster at a bound iff flagged
    for (int i = 0; i < 8; ++i)
      EXPECT_EQ(rw.thruster_limited(i),
                rw.thrust[i] == warm.lower()[i] || rw.thrust[i] == warm.upper()[i]);
  }
  EXPECT_GT(saturated, 1500);
  EXPECT_LE(max_it, warm.max_iterations());
}

TEST(Allocation, UnsaturatedIsTheWeightedPseudoInverse) {
  const ThrusterLayout L = bluerov2_heavy_thrusters();
  Allocator al(L);
  const AllocatorConfig& c = al.config();
  const Matrix6T B = al.allocation_matrix();
  // Tikhonov by the SVD of W_v B = U Σ Vᵀ: u = V diag(σ / (σ² + ε)) Uᵀ W_v h₀
  const MatrixX WB = c.dof_weights.asDiagonal() * MatrixX(B);
  const Eigen::JacobiSVD<MatrixX> svd(WB, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const VectorX s = svd.singularValues();
  const VectorX filt = s.cwiseQuotient((s.cwiseAbs2().array() + c.regularization).matrix());
  std::mt19937_64 rng(3);
  for (int t = 0; t < 200; ++t) {
    const Vector6 h0 = random_demand(rng, 10.0, 2.0);
    const AllocationReport& r = al.allocate(h0);
    ASSERT_EQ(r.iterations, 0);
    ASSERT_EQ(r.thrusters_limited, 0u);
    const VectorX u = svd.matrixV() * filt.asDiagonal() * svd.matrixU().transpose() *
                      c.dof_weights.cwiseProduct(h0);
    EXPECT_LT((r.thrust - u).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + u.cwiseAbs().maxCoeff()));
    // attainable: B u = h₀ up to the ε-regularisation
    EXPECT_LT(r.unallocated.cwiseAbs().maxCoeff(),
              5.0 * c.regularization * (1.0 + h0.cwiseAbs().maxCoeff()));
    EXPECT_EQ(r.dofs_limited, 0);
  }
}

TEST(Allocation, IterationCapKeepsThrustsFeasible) {
  AllocatorConfig c;
  c.max_iterations = 1;
  c.warm_start = false;
  Allocator al(bluerov2_heavy_thrusters(), c);
  std::mt19937_64 rng(11);
  int capped = 0;
  for (int t = 0; t < 200; ++t) {
    const AllocationReport& r = al.allocate(random_demand(rng, 400.0, 80.0));
    EXPECT_LE(r.iterations, 1);
    for (int i = 0; i < 8; ++i) {
      EXPECT_GE(r.thrust[i], al.lower()[i]);
      EXPECT_LE(r.thrust[i], al.upper()[i]);
    }
    if (!r.converged) ++capped;
  }
  EXPECT_GT(capped, 0);
}

// The default budget, one iteration per call, warm-started on a slowly varying saturated
// demand (a 1 kHz loop's h₀ turning and growing past the limits): every call feasible, the
// calls stopped at the cap few and isolated (the next call reaches the optimum), and every
// converged call the optimum of an allocator without the cap (KKT, and equal to 1e-9).
TEST(Allocation, DefaultOneIterationBudgetWarmStartedReachesTheOptimumNextPeriod) {
  const ThrusterLayout L = bluerov2_heavy_thrusters();
  Allocator al(L);
  ASSERT_EQ(al.max_iterations(), kDefaultAllocatorIterations);
  ASSERT_EQ(al.max_iterations(), 1);
  AllocatorConfig c50;
  c50.max_iterations = 50;
  Allocator opt(L, c50);
  int capped = 0, run = 0, longest = 0, saturated = 0;
  for (int t = 0; t < 20000; ++t) {
    const double a = 2e-3 * t, size = std::min(1.0, t / 10000.0);
    Vector6 h;
    h << std::cos(a), std::sin(a), 0.5 * std::cos(0.7 * a), 0.3 * std::sin(1.3 * a),
        0.4 * std::cos(0.9 * a), std::sin(0.5 * a);
    h.head<3>() *= 300.0 * size;
    h.tail<3>() *= 60.0 * size;
    const AllocationReport& r = al.allocate(h);
    const AllocationReport& o = opt.allocate(h);
    ASSERT_TRUE(o.converged);
    for (int i = 0; i < 8; ++i) {
      ASSERT_GE(r.thrust[i], al.lower()[i]);
      ASSERT_LE(r.thrust[i], al.upper()[i]);
    }
    saturated += r.iterations > 0;
    if (!r.converged) {
      ++capped;
      longest = std::max(longest, ++run);
      continue;
    }
    run = 0;
    expect_kkt(al, h, r);
    ASSERT_LE((r.thrust - o.thrust).cwiseAbs().maxCoeff(),
              1e-9 * std::max(1.0, o.thrust.cwiseAbs().maxCoeff()))
        << t;
  }
  EXPECT_GT(saturated, 8000);
  EXPECT_GT(capped, 0);    // the budget binds sometimes
  EXPECT_LT(capped, 200);  // 1 %
  EXPECT_LE(longest, 2);   // and the next period or the one after converges
  std::printf("one-iteration budget on the ramp: %d of %d saturated calls capped, longest run %d\n",
              capped, saturated, longest);
}

TEST(Allocation, HealthFailedStuckDegraded) {
  const ThrusterLayout L = bluerov2_heavy_thrusters();
  AllocatorConfig c50;
  c50.max_iterations = 50;  // the optimum of every call
  Allocator al(L, c50);
  ThrusterHealthMask h(8);
  h[0] = ThrusterHealth::failed();
  h[5] = ThrusterHealth::stuck(12.5);
  h[2] = ThrusterHealth::degraded(0.5);
  al.set_health(h);
  EXPECT_LT((al.allocation_matrix().col(2) - 0.5 * allocation_matrix(L).col(2)).norm(), 1e-15);
  std::mt19937_64 rng(5);
  for (int t = 0; t < 500; ++t) {
    const Vector6 h0 = random_demand(rng, t % 2 ? 20.0 : 200.0, t % 2 ? 4.0 : 40.0);
    const AllocationReport& r = al.allocate(h0);
    ASSERT_TRUE(r.converged);
    EXPECT_EQ(r.thrust[0], 0.0);
    EXPECT_EQ(r.thrust[5], 12.5);
    EXPECT_FALSE(r.thruster_limited(0));
    expect_kkt(al, h0, r);
  }
}

/// The BlueROV2 Heavy's thrusters 1-4 (horizontal) and 5-8 (vertical): each group of four
/// produces three degrees of freedom, so with four thrusters in a group B has rank 6, with three
/// left the group still spans its three (any three columns of a group are independent), and a
/// group with two left loses one: a double failure loses rank iff both are in the same group.
TEST(Allocation, RankAfterEverySingleAndDoubleFailure) {
  const ThrusterLayout L = bluerov2_heavy_thrusters();
  for (int i = 0; i < 8; ++i) {
    ThrusterHealthMask h(8);
    h[i] = ThrusterHealth::failed();
    EXPECT_EQ(analyse_layout(L, h).rank, 6) << i;
  }
  int lost = 0;
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j) {
      ThrusterHealthMask h(8);
      h[i] = h[j] = ThrusterHealth::failed();
      const LayoutAnalysis a = analyse_layout(L, h);
      const bool same_group = (i < 4) == (j < 4);
      EXPECT_EQ(a.rank, same_group ? 5 : 6) << i << "," << j;
      if (a.rank < 6) {
        ++lost;
        EXPECT_FALSE(a.message.empty());
        EXPECT_NE(a.dofs_unproducible, 0) << a.message;
      }
    }
  EXPECT_EQ(lost, 12);
}

TEST(Allocation, CapacityAgainstAnIndependentLinearProgram) {
  // max s with B u = ±s e_k, u in [−40.207265, 50.013915] N (4.1 / 5.1 kgf), by HiGHS
  // (scipy.optimize.linprog) on B typed from the reference derivation; 3 decimals
  const ThrusterLayout L = bluerov2_heavy_thrusters();
  const double tol = 1.5e-3;
  auto check = [&](const ThrusterHealthMask& h, const double(&want)[6][2]) {
    const LayoutAnalysis a = analyse_layout(L, h);
    for (int k = 0; k < 6; ++k) {
      EXPECT_NEAR(a.capacity_positive[k], want[k][0], tol) << dof_name(k);
      EXPECT_NEAR(a.capacity_negative[k], want[k][1], tol) << dof_name(k);
    }
  };
  const double all[6][2] = {{127.592, 127.592}, {127.592, 127.592}, {200.056, 160.829},
                            {35.061, 35.061},   {19.299, 19.299},   {34.067, 34.067}};
  check(ThrusterHealthMask(8), all);
  ThrusterHealthMask h(8);
  h[0] = ThrusterHealth::failed();
  const double no1[6][2] = {{70.730, 56.862}, {56.862, 70.730}, {200.056, 160.829},
                            {35.061, 35.061}, {19.299, 19.299}, {15.182, 18.885}};
  check(h, no1);
  h[0] = ThrusterHealth();
  h[4] = ThrusterHealth::failed();
  const double no5[6][2] = {{113.526, 113.526}, {127.592, 127.592}, {100.028, 80.415},
                            {17.530, 17.530},   {9.650, 9.650},     {34.067, 34.067}};
  check(h, no5);
}

TEST(ThrusterBank, FirstOrderLagIsExactForAnyStep) {
  ThrusterLayout L = bluerov2_heavy_thrusters();
  const double tau = L.thrusters[0].time_constant;
  ThrusterBank bank(L);
  VectorX u = VectorX::Constant(8, 30.0);
  const double w_star = std::sqrt(30.0 / L.thrusters[0].max_forward);
  // dt = τ / 10: after 10 steps (t = τ) the speed is 1 − e⁻¹ of the setpoint
  for (int k = 0; k < 10; ++k) bank.step(u, tau / 10.0);
  EXPECT_NEAR(bank.rotor_speed()[0], w_star * (1.0 - std::exp(-1.0)), 1e-14);
  // steps of different length: the closed form ω(t) = ω* + (ω₀ − ω*) e^(−t/τ)
  bank.reset();
  double t = 0.0;
  for (double dt : {0.001, 0.013, 0.0007, 0.05}) {
    bank.step(u, dt);
    t += dt;
    EXPECT_NEAR(bank.rotor_speed()[0], w_star * (1.0 - std::exp(-t / tau)), 1e-14);
  }
  // dt ≫ τ: no overshoot, the setpoint at once, the thrust is the command
  bank.reset();
  bank.step(u, 100.0 * tau);
  EXPECT_NEAR(bank.rotor_speed()[0], w_star, 1e-15);
  EXPECT_LE(bank.rotor_speed()[0], w_star);
  EXPECT_NEAR(bank.thrust()[0], 30.0, 1e-12);
  // τ = 0: no lag at all
  L.thrusters[0].time_constant = 0.0;
  ThrusterBank instant(L);
  instant.step(u, 1e-3);
  EXPECT_NEAR(instant.thrust()[0], 30.0, 1e-12);
  // the wrench is B times the thrusts
  EXPECT_LT((instant.wrench() - allocation_matrix(L) * instant.thrust()).norm(), 1e-12);
}

TEST(ThrusterBank, DeadBandAndAsymmetricLimits) {
  ThrusterLayout L = bluerov2_heavy_thrusters();
  for (Thruster& t : L.thrusters) {
    t.dead_band = 2.0;
    t.time_constant = 0.0;
  }
  ThrusterBank bank(L);
  VectorX u(8);
  u << 1.9, -1.9, 2.1, -2.1, 500.0, -500.0, 50.0, -40.0;
  bank.step(u, 1e-3);
  const VectorT& T = bank.thrust();
  EXPECT_EQ(T[0], 0.0);
  EXPECT_EQ(T[1], 0.0);
  EXPECT_NEAR(T[2], 2.1, 1e-12);
  EXPECT_NEAR(T[3], -2.1, 1e-12);
  EXPECT_NEAR(T[4], 5.1 * 9.80665, 1e-12);   // forward limit
  EXPECT_NEAR(T[5], -4.1 * 9.80665, 1e-12);  // reverse limit, smaller
  EXPECT_NEAR(T[6], 50.0, 1e-12);
  EXPECT_NEAR(T[7], -40.0, 1e-12);
  EXPECT_NEAR(bank.rotor_speed()[4], 1.0, 1e-15);
  EXPECT_NEAR(bank.rotor_speed()[5], -1.0, 1e-15);
  // plant health: failed gives nothing, stuck its value, degraded η T
  ThrusterHealthMask h(8);
  h[2] = ThrusterHealth::failed();
  h[3] = ThrusterHealth::stuck(7.0);
  h[6] = ThrusterHealth::degraded(0.25);
  bank.set_health(h);
  bank.step(u, 1e-3);
  EXPECT_EQ(bank.thrust()[2], 0.0);
  EXPECT_EQ(bank.thrust()[3], 7.0);
  EXPECT_NEAR(bank.thrust()[6], 12.5, 1e-12);
}

}  // namespace
}  // namespace uvms::thrusters_test
