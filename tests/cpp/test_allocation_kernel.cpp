// The allocator's active-set kernel (detail::active_set_schur, detail/allocation_kernels.hpp:
// Schur complements of the precomputed H⁻¹) against its readable form
// (Allocator::allocate_reference: a Householder QR of the free columns every iteration), on
// random and saturated demand sequences, warm and cold, under the health masks (failed, stuck,
// degraded, a double failure that loses rank), with thrust weights and a preferred thrust, on a
// random 12-thruster layout (the kernel's 12-row path), and at a low iteration cap: the same
// iterations, convergence and thrusters at a limit, the thrusts to 1e-12 relative.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "uvms/control/allocation.hpp"
#include "uvms/model/thrusters.hpp"

namespace uvms::allocation_kernel_test {
namespace {

// Converged calls: the kernel against the optimum of its final working set solved in long
// double (normal equations: κ(H) 1e-19, 1e-12 at ε = 1e-5) to
// kExact; the kernel against the readable form to kRel, the readable form's own accuracy (its
// QR's κ(A)² ‖r‖ term, both tolerances scaled by 1e-5 / ε below ε = 1e-5: up to 2e-10 relative
// against the long-double optimum on these demands, where the kernel, refined, is within 1e-12; the
// Python oracle's tolerance is 1e-9 too). A call stopped at the cap returns an iterate that the
// kernel does not refine (x = u₀ + P_{:,W} λ cancels terms of size ‖P‖ ‖λ‖: about 1e-10 relative):
// kRelCapped.
constexpr double kExact = 1e-12;
constexpr double kRel = 1e-9;
constexpr double kRelCapped = 1e-8;

/// The optimum with the thrusters held where `r` holds them (at a limit or by health), the
/// others free, in long double: H_FF u_F = (Aᵀb − H_FW u_W)_F.
VectorX optimum_of_working_set(const Allocator& al, const AllocatorConfig& c, const Vector6& h0,
                               const AllocationReport& r) {
  using LD = long double;
  using MX = Eigen::Matrix<LD, Eigen::Dynamic, Eigen::Dynamic>;
  using VX = Eigen::Matrix<LD, Eigen::Dynamic, 1>;
  const int n = al.size();
  const MX B = al.allocation_matrix().cast<LD>();
  const VX wv2 = c.dof_weights.cast<LD>().cwiseAbs2();
  const VX wu = c.thrust_weights.size() ? VX(c.thrust_weights.cast<LD>()) : VX(VX::Ones(n));
  const VX up = c.preferred_thrust.size() ? VX(c.preferred_thrust.cast<LD>()) : VX(VX::Zero(n));
  const LD eps = c.regularization;
  MX H = B.transpose() * wv2.asDiagonal() * B;
  VX q = B.transpose() * wv2.cwiseProduct(h0.cast<LD>());
  for (int i = 0; i < n; ++i) {
    H(i, i) += eps * wu[i] * wu[i];
    q[i] += eps * wu[i] * wu[i] * up[i];
  }
  VX u = r.thrust.cast<LD>();
  std::vector<int> F;
  for (int i = 0; i < n; ++i)
    if (!r.thruster_limited(i) && al.lower()[i] < al.upper()[i]) F.push_back(i);
  const int f = static_cast<int>(F.size());
  MX Hf(f, f);
  VX rhs(f);
  for (int a = 0; a < f; ++a) {
    rhs[a] = q[F[a]];
    for (int j = 0; j < n; ++j)
      if (std::find(F.begin(), F.end(), j) == F.end()) rhs[a] -= H(F[a], j) * u[j];
    for (int b = 0; b < f; ++b) Hf(a, b) = H(F[a], F[b]);
  }
  const VX x = Hf.ldlt().solve(rhs);
  for (int a = 0; a < f; ++a) u[F[a]] = x[a];
  return u.cast<double>();
}

/// The BlueROV2 Heavy's thrusters with a range (ascending), healthy or under the rank-losing
/// double failure of thrusters 4 and 5, and H = Bᵀ W_v² B + ε on them (zero elsewhere), built
/// here from the allocator's B and the weights of `c`.
struct MovableNormal {
  std::vector<int> movable;
  detail::MatrixP H = detail::MatrixP::Zero();
};
MovableNormal movable_normal(bool rank_loss, const AllocatorConfig& c) {
  ThrusterHealthMask h(8);
  if (rank_loss) h[4] = h[5] = ThrusterHealth::failed();
  Allocator al(bluerov2_heavy_thrusters(), c);
  al.set_health(h);
  MovableNormal out;
  for (int i = 0; i < 8; ++i)
    if (al.lower()[i] < al.upper()[i]) out.movable.push_back(i);
  const Matrix6T& B = al.allocation_matrix();
  for (int i : out.movable)
    for (int j : out.movable)
      out.H(i, j) = B.col(i).dot(c.dof_weights.cwiseAbs2().asDiagonal() * B.col(j)) +
                    (i == j ? c.regularization : 0.0);
  return out;
}

/// A smooth random demand sequence with a jump every 50 calls (as the control loop's h₀ moves),
/// a third of it inside the limits, the rest oversized by up to 6 times.
std::vector<Vector6> demands(std::mt19937_64& rng, int count, double force, double moment) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.1, 1.0);
  std::vector<Vector6> out;
  Vector6 h = Vector6::Zero(), target = Vector6::Zero();
  double scale = 1.0;
  for (int t = 0; t < count; ++t) {
    if (t % 50 == 0) {
      scale = (t / 50) % 3 == 0 ? 0.1 * U(rng) : 6.0 * U(rng);
      for (int k = 0; k < 6; ++k) target[k] = (k < 3 ? force : moment) * scale * N(rng);
    }
    h += 0.2 * (target - h);
    for (int k = 0; k < 6; ++k) h[k] += 0.02 * (k < 3 ? force : moment) * scale * N(rng);
    out.push_back(h);
  }
  return out;
}

struct Stats {
  int calls = 0, saturated = 0, max_iterations = 0;
  double max_rel = 0.0;    // against the readable form
  double max_exact = 0.0;  // against the long-double optimum of the working set
};

/// The kernel (allocate) and the readable form (allocate_reference) on the same sequence, each
/// on its own allocator (their warm starts evolve alike).
Stats compare(const ThrusterLayout& L, const AllocatorConfig& c, const ThrusterHealthMask& h,
              const std::vector<Vector6>& hs, const std::string& what) {
  Allocator fast(L, c), ref(L, c);
  fast.set_health(h);
  ref.set_health(h);
  Stats s;
  for (std::size_t t = 0; t < hs.size(); ++t) {
    const AllocationReport& a = fast.allocate(hs[t]);
    const AllocationReport& b = ref.allocate_reference(hs[t]);
    const double scale = std::max(1.0, b.thrust.cwiseAbs().maxCoeff());
    const double rel = (a.thrust - b.thrust).cwiseAbs().maxCoeff() / scale;
    const double eps_scale = std::max(1.0, 1e-5 / c.regularization);  // κ(A)² ∝ 1 / ε
    EXPECT_LE(rel, (b.converged ? kRel : kRelCapped) * eps_scale) << what << " call " << t;
    EXPECT_EQ(a.iterations, b.iterations) << what << " call " << t;
    EXPECT_EQ(a.converged, b.converged) << what << " call " << t;
    EXPECT_EQ(a.thrusters_limited, b.thrusters_limited) << what << " call " << t;
    EXPECT_EQ(a.dofs_limited, b.dofs_limited) << what << " call " << t;
    EXPECT_LE(
        (a.achieved - b.achieved).cwiseAbs().maxCoeff(),
        (b.converged ? kRel : kRelCapped) * eps_scale * (1.0 + b.achieved.cwiseAbs().maxCoeff()))
        << what << " call " << t;
    for (int i = 0; i < fast.size(); ++i) {  // feasible, every call
      EXPECT_GE(a.thrust[i], fast.lower()[i]) << what << " call " << t;
      EXPECT_LE(a.thrust[i], fast.upper()[i]) << what << " call " << t;
    }
    if (a.converged && a.iterations > 0) {
      const VectorX u = optimum_of_working_set(fast, c, hs[t], a);
      const double tol = kExact * eps_scale;
      EXPECT_LE((a.thrust - u).cwiseAbs().maxCoeff(), tol * std::max(1.0, u.cwiseAbs().maxCoeff()))
          << what << " call " << t;
      s.max_exact = std::max(s.max_exact, (a.thrust - u).cwiseAbs().maxCoeff() /
                                              std::max(1.0, u.cwiseAbs().maxCoeff()));
    }
    if (::testing::Test::HasFailure()) return s;  // one report, not thousands
    if (b.converged) s.max_rel = std::max(s.max_rel, rel);
    s.max_iterations = std::max(s.max_iterations, a.iterations);
    s.saturated += a.iterations > 0;
    ++s.calls;
  }
  return s;
}

TEST(AllocationKernel, EqualsTheReadableFormWarmAndColdUnderEveryHealthMask) {
  const ThrusterLayout L = bluerov2_heavy_thrusters();
  const int n = L.size();
  ThrusterHealthMask healthy(n), failed(n), stuck(n), degraded(n), rank_loss(n);
  failed[4] = ThrusterHealth::failed();
  stuck[1] = ThrusterHealth::stuck(-12.5);
  degraded[6] = ThrusterHealth::degraded(0.4);
  rank_loss[4] = ThrusterHealth::failed();  // two of the four vertical thrusters: rank 5
  rank_loss[5] = ThrusterHealth::failed();
  ASSERT_EQ(analyse_layout(L, rank_loss).rank, 5);
  std::mt19937_64 rng(16);
  int saturated = 0, calls = 0, max_it = 0;
  for (bool warm : {true, false}) {
    AllocatorConfig c;
    c.warm_start = warm;
    c.max_iterations = 50;  // to the optimum (the cap: the last test)
    const std::pair<const char*, const ThrusterHealthMask*> masks[] = {{"healthy", &healthy},
                                                                       {"failed", &failed},
                                                                       {"stuck", &stuck},
                                                                       {"degraded", &degraded},
                                                                       {"rank loss", &rank_loss}};
    for (const auto& [name, mask] : masks) {
      const Stats s = compare(L, c, *mask, demands(rng, 1500, 120.0, 25.0),
                              std::string(name) + (warm ? " warm" : " cold"));
      ASSERT_FALSE(HasFailure());
      ASSERT_EQ(s.calls, 1500);
      saturated += s.saturated;
      std::printf(
          "%s %s: %d of %d saturated, max iterations %d, max relative difference %.2g "
          "(readable form), %.2g (long-double optimum)\n",
          name, warm ? "warm" : "cold", s.saturated, s.calls, s.max_iterations, s.max_rel,
          s.max_exact);
      calls += s.calls;
      max_it = std::max(max_it, s.max_iterations);
    }
  }
  EXPECT_GT(saturated, calls / 2);  // mostly saturated: the iterations are exercised
  EXPECT_GE(max_it, 3);
}

TEST(AllocationKernel, EqualsTheReadableFormWithWeightsAPreferredThrustAndTwelveThrusters) {
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<double> U(-1.0, 1.0), W(0.5, 2.0);
  // the BlueROV2 Heavy with random thrust weights, a preferred thrust and other ε
  const ThrusterLayout L = bluerov2_heavy_thrusters();
  for (double eps : {1e-3, 1e-5, 1e-8}) {
    AllocatorConfig c;
    c.max_iterations = 50;
    c.regularization = eps;
    c.thrust_weights = VectorX::NullaryExpr(8, [&] { return W(rng); });
    c.preferred_thrust = VectorX::NullaryExpr(8, [&] { return 10.0 * U(rng); });
    c.dof_weights = Vector6::NullaryExpr([&] { return W(rng); });
    compare(L, c, ThrusterHealthMask(8), demands(rng, 1000, 120.0, 25.0),
            "eps " + std::to_string(eps));
    ASSERT_FALSE(HasFailure());
  }
  // 12 random thrusters (the 12-row path), one failed and one stuck, warm and cold
  ThrusterLayout L12;
  L12.name = "random12";
  for (int i = 0; i < kMaxThrusters; ++i) {
    Thruster t;
    t.name = "t" + std::to_string(i);
    t.position = Vector3(0.3 * U(rng), 0.2 * U(rng), 0.1 * U(rng));
    t.axis = Vector3(U(rng), U(rng), U(rng));
    t.max_forward = 30.0 + 20.0 * W(rng);
    t.max_reverse = 20.0 + 20.0 * W(rng);
    L12.thrusters.push_back(t);
  }
  ThrusterHealthMask h12(kMaxThrusters);
  h12[3] = ThrusterHealth::failed();
  h12[7] = ThrusterHealth::stuck(5.0);
  for (bool warm : {true, false}) {
    AllocatorConfig c;
    c.warm_start = warm;
    c.max_iterations = 50;
    const Stats s = compare(L12, c, h12, demands(rng, 1500, 150.0, 30.0), "12 thrusters");
    ASSERT_FALSE(HasFailure());
    EXPECT_GT(s.saturated, 500);
  }
}

TEST(AllocationKernel, AtTheIterationCapTheSameFeasibleIterateAndNotConverged) {
  const ThrusterLayout L = bluerov2_heavy_thrusters();
  std::mt19937_64 rng(7);
  for (int cap : {1, 2, 3, 4}) {
    AllocatorConfig c;
    c.warm_start = cap == 4;  // warm: the factor kept across capped calls
    c.max_iterations = cap;
    Allocator fast(L, c), ref(L, c);
    int capped = 0;
    for (const Vector6& h : demands(rng, 600, 300.0, 60.0)) {
      const AllocationReport& a = fast.allocate(h);
      const AllocationReport& b = ref.allocate_reference(h);
      ASSERT_LE(a.iterations, cap);
      ASSERT_EQ(a.iterations, b.iterations);
      ASSERT_EQ(a.converged, b.converged);
      ASSERT_LE((a.thrust - b.thrust).cwiseAbs().maxCoeff(),
                (b.converged ? kRel : kRelCapped) * std::max(1.0, b.thrust.cwiseAbs().maxCoeff()));
      for (int i = 0; i < 8; ++i) {
        ASSERT_GE(a.thrust[i], fast.lower()[i]);
        ASSERT_LE(a.thrust[i], fast.upper()[i]);
      }
      capped += !a.converged;
    }
    EXPECT_GT(capped, 0) << "cap " << cap;
  }
}

// The factor the kernel keeps (detail::SchurFactor): after any sequence of appends and Givens
// deletions, L = Z_{W,:} is lower triangular with L Lᵀ = P_WW (W in the factor's order),
// Z Lᵀ = P_{:,W}, λ = L⁻ᵀ y solves P_WW λ = v_W − u₀_W and x = u₀ + P_{:,W} λ, against
// Eigen's LLT of the same block; P = H⁻¹ built here, healthy and under a rank-losing double
// failure (κ(P) ≈ ‖A‖² / ε).
TEST(AllocationKernel, SchurFactorAppendAndGivensDeletionKeepTheCholeskyFactorOfPww) {
  AllocatorConfig c;
  for (bool rank_loss : {false, true}) {
    const auto [free, H] = movable_normal(rank_loss, c);
    detail::MatrixP P = detail::MatrixP::Zero();
    const int f = static_cast<int>(free.size());
    {
      Eigen::MatrixXd Hf(f, f);
      for (int a = 0; a < f; ++a)
        for (int b = 0; b < f; ++b) Hf(a, b) = H(free[a], free[b]);
      const Eigen::MatrixXd Pf = Hf.inverse();
      for (int a = 0; a < f; ++a)
        for (int b = 0; b < f; ++b) P(free[a], free[b]) = Pf(a, b);
    }
    std::mt19937_64 rng(rank_loss ? 5 : 3);
    std::uniform_real_distribution<double> U(-40.0, 40.0);
    detail::VectorK u0 = detail::VectorK::Zero(), v = detail::VectorK::Zero();
    for (int i : free) u0[i] = U(rng), v[i] = U(rng);
    detail::SchurFactor F;
    Eigen::Matrix<double, 8, 1> x = u0.head<8>();
    std::vector<int> W;
    double worst = 0.0, worst_z = 0.0, worst_upper = 0.0, worst_lam = 0.0, worst_x = 0.0;
    int removes = 0;
    for (int step = 0; step < 4000; ++step) {
      const bool add = W.empty() || (static_cast<int>(W.size()) < f && rng() % 2 == 0);
      if (add) {
        std::vector<int> out;
        for (int i : free)
          if (std::find(W.begin(), W.end(), i) == W.end()) out.push_back(i);
        const int j = out[rng() % out.size()];
        F.append<8>(P, j, v[j] - u0[j], x);
        W.push_back(j);
      } else {
        const int a = static_cast<int>(rng() % W.size());
        F.remove<8>(a, x);
        W.erase(W.begin() + a);
        ++removes;
      }
      ASSERT_EQ(F.w, static_cast<int>(W.size()));
      const int w = F.w;
      Eigen::MatrixXd Pw(w, w), PcolW(8, w), Lw(w, w), Zw(8, w);
      Eigen::VectorXd r(w);
      for (int a = 0; a < w; ++a) {
        ASSERT_EQ(F.W[a], W[a]);
        r[a] = v[W[a]] - u0[W[a]];
        for (int b = 0; b < w; ++b) Pw(a, b) = P(W[a], W[b]);
        for (int i = 0; i < 8; ++i) PcolW(i, a) = P(i, W[a]), Zw(i, a) = F.Z(i, a);
        for (int b = 0; b < w; ++b) Lw(a, b) = F.Z(W[a], b);
      }
      if (w == 0) continue;
      const double scale = Pw.cwiseAbs().maxCoeff();
      for (int a = 0; a < w; ++a)
        for (int b = a + 1; b < w; ++b)
          worst_upper = std::max(worst_upper, std::abs(Lw(a, b)) / std::sqrt(scale));
      const Eigen::MatrixXd Ll = Lw.triangularView<Eigen::Lower>();
      worst = std::max(worst, (Ll * Ll.transpose() - Pw).cwiseAbs().maxCoeff() / scale);
      worst_z = std::max(
          worst_z, (Zw * Ll.transpose() - PcolW).cwiseAbs().maxCoeff() / P.cwiseAbs().maxCoeff());
      const Eigen::VectorXd ref = Pw.llt().solve(r);
      // y = L⁻¹ r: the multipliers L⁻ᵀ y (backward error; the forward error is κ(P_WW) times
      // it, as LLT's)
      const Eigen::VectorXd yv = Eigen::Map<const Eigen::VectorXd>(F.y, w);
      const Eigen::VectorXd lamv = Ll.transpose().triangularView<Eigen::Upper>().solve(yv);
      worst_lam = std::max(worst_lam, (Pw * lamv - r).norm() / (scale * lamv.norm()));
      const Eigen::VectorXd xr = u0.head<8>() + PcolW * ref;
      worst_x = std::max(worst_x, (x - xr).cwiseAbs().maxCoeff() /
                                      (P.cwiseAbs().maxCoeff() * ref.cwiseAbs().maxCoeff()));
    }
    EXPECT_GT(removes, 1000);
    const char* what = rank_loss ? "rank loss" : "healthy";
    EXPECT_LE(worst, 1e-13) << what;
    EXPECT_LE(worst_z, 1e-13) << what;
    // L's upper triangle: the rounding the rotations leave (never read), 4e-13 observed
    EXPECT_LE(worst_upper, 1e-11) << what;
    EXPECT_LE(worst_lam, 1e-13) << what;
    // x updated in place over the 4000 steps (the kernel recomputes it every call), 1e-12
    EXPECT_LE(worst_x, 1e-10) << what;
    std::printf(
        "%s: L Lt - P_WW %.2g, Z Lt - P_:W %.2g, upper %.2g, lambda %.2g, x %.2g (relative), %d "
        "deletions\n",
        what, worst, worst_z, worst_upper, worst_lam, worst_x, removes);
  }
}

// The free side (detail::FreeBlock, the kernel's subspace minimum when at most three thrusters
// are free): for every free set F of one to three of the thrusters with a range, the others
// held at random values, x_F against the long-double solve of
// H_FF (x_F − u₀_F) = −H_FW (v_W − u₀_W), and solve() against H_FF⁻¹ s; H = Bᵀ W_v² B + ε
// built here, healthy and under the rank-losing double failure.
TEST(AllocationKernel, FreeBlockSolvesTheFreeSideOfTheSubspaceMinimum) {
  using LD = long double;
  using MX = Eigen::Matrix<LD, Eigen::Dynamic, Eigen::Dynamic>;
  using VX = Eigen::Matrix<LD, Eigen::Dynamic, 1>;
  AllocatorConfig c;
  for (bool rank_loss : {false, true}) {
    const auto [movable, H] = movable_normal(rank_loss, c);
    std::mt19937_64 rng(rank_loss ? 11 : 13);
    std::uniform_real_distribution<double> U(-40.0, 40.0);
    double worst_x = 0.0, worst_solve = 0.0;
    int sets = 0;
    const int nm = static_cast<int>(movable.size());
    for (unsigned mask = 1; mask < (1u << nm); ++mask) {
      std::vector<int> F, W;
      for (int a = 0; a < nm; ++a) ((mask >> a) & 1u ? F : W).push_back(movable[a]);
      const int f = static_cast<int>(F.size());
      if (f > detail::FreeBlock<8>::kMaxFree) continue;
      detail::VectorK u0 = detail::VectorK::Zero(), u = detail::VectorK::Zero();
      for (int i : movable) u0[i] = U(rng), u[i] = U(rng);  // u on F: never read
      detail::FreeBlock<8> fb;
      fb.factor(H, F.data(), f);
      Eigen::Matrix<double, 8, 1> x;
      fb.minimum(H, u0, u, x);
      MX Hff(f, f);
      VX rhs(f), s(f);
      for (int a = 0; a < f; ++a) {
        rhs[a] = 0.0;
        for (int j : W) rhs[a] -= static_cast<LD>(H(F[a], j)) * (static_cast<LD>(u[j]) - u0[j]);
        for (int b = 0; b < f; ++b) Hff(a, b) = H(F[a], F[b]);
        s[a] = U(rng);
      }
      const VX d = Hff.llt().solve(rhs), t_ref = Hff.llt().solve(s);
      double t[8];
      for (int a = 0; a < f; ++a) t[a] = static_cast<double>(s[a]);
      fb.solve(t);
      for (int i = 0; i < 8; ++i) {
        if (std::find(F.begin(), F.end(), i) == F.end()) {
          ASSERT_EQ(x[i], u0[i]) << i;
        }
      }
      const LD xs = std::max<LD>(1.0, d.cwiseAbs().maxCoeff());
      const LD ts = std::max<LD>(1e-300L, t_ref.cwiseAbs().maxCoeff());
      for (int a = 0; a < f; ++a) {
        worst_x = std::max(worst_x, static_cast<double>(std::abs(x[F[a]] - (u0[F[a]] + d[a])) /
                                                        std::max<LD>(xs, std::abs(u0[F[a]]))));
        worst_solve = std::max(worst_solve, static_cast<double>(std::abs(t[a] - t_ref[a]) / ts));
      }
      ++sets;
    }
    const char* what = rank_loss ? "rank loss" : "healthy";
    EXPECT_EQ(sets, rank_loss ? 6 + 15 + 20 : 8 + 28 + 56) << what;
    EXPECT_LE(worst_x, 1e-10) << what;
    EXPECT_LE(worst_solve, 1e-10) << what;
    std::printf("%s: %d free sets, x_F %.2g, H_FF^-1 s %.2g (relative)\n", what, sets, worst_x,
                worst_solve);
  }
}

}  // namespace
}  // namespace uvms::allocation_kernel_test
