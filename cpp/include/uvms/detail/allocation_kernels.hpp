#pragma once
/// @file
/// The fast kernels of the allocator of control/allocation.hpp.
///
/// The unsaturated case, hand-scalarised: the precomputed weighted pseudo-inverse applied to
/// h₀, the bound check, and the achieved wrench through the precomputed product B K.
/// pinv_allocate() computes what its readable form pinv_allocate_readable() computes
/// (tests/cpp/test_detail_kernels.cpp, 1e-14); the storage is padded to kMaxThrusters rows so
/// that every product has a fixed size (unrolled, vectorised), and the kernel reads only the
/// rows a layout uses (8 of the 12 for the BlueROV2 Heavy: 9 ns against 13 ns for the readable
/// form, bench/README.md).
///
/// The saturated case: active_set_schur(), the allocator's primal active-set iterations on the
/// Schur complement of the precomputed inverse P = H⁻¹ of the normal matrix
/// H = AᵀA = Bᵀ W_v² B + ε W_u² (of the thrusters not held by their health). With the working
/// set W held at its bounds v_W, the subspace minimum and the multipliers of the bounds are
///
///     x = u₀ + P_{:,W} λ,   P_WW λ = v_W − u₀_W,   ∇ = H x − Aᵀb = λ on W, 0 on the free set
///
/// (u₀ = P Aᵀb the unconstrained optimum, the pseudo-inverse's thrust), so an iteration costs a
/// |W| × |W| solve by the Cholesky factor of P_WW, extended by one row when a thruster enters
/// the working set and refactored (|W|³/6) when one leaves, and one 8-vector update per held
/// thruster, instead of a Householder QR of the (6 + N) × |F| free block. The iterates, steps and
/// multiplier tests are those of the readable form (Allocator::allocate_reference(), QR); the
/// two agree to rounding (tests/cpp/test_allocation_kernel.cpp).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "uvms/model/thrusters.hpp"
#include "uvms/types.hpp"

namespace uvms::detail {

/// The pseudo-inverse in thruster order, kMaxThrusters × 6: zero rows for the thrusters held
/// by their health (failed, stuck) and for the unused rows beyond N.
using MatrixK = Eigen::Matrix<double, kMaxThrusters, 6>;
/// A per-thruster vector padded to kMaxThrusters entries.
using VectorK = Eigen::Matrix<double, kMaxThrusters, 1>;

/// Readable form: u = K h₀ + c; inside = lo ≤ u ≤ hi (every entry); B u = G h₀ + g with
/// G = B K, g = B c. Returns inside; `achieved` is written only when inside.
inline bool pinv_allocate_readable(const MatrixK& K, const VectorK& c, const VectorK& lo,
                                   const VectorK& hi, const Matrix6& G, const Vector6& g,
                                   const Vector6& h0, VectorK& u, Vector6& achieved) noexcept {
  u.noalias() = K * h0;
  u += c;
  const bool inside = (u.array() >= lo.array()).all() && (u.array() <= hi.array()).all();
  if (inside) {
    achieved.noalias() = G * h0;
    achieved += g;
  }
  return inside;
}

/// The same on the first R rows only (R ≤ kMaxThrusters; the rows from R on must be zero in K,
/// c, lo and hi, as the allocator's padding is, so that they would pass the check): a fixed-size
/// product of R rows instead of kMaxThrusters (R = 8 for the BlueROV2 Heavy), the bound check
/// fused into one pass. u's rows from R on are left as they are.
template <int R>
inline bool pinv_allocate(const MatrixK& K, const VectorK& c, const VectorK& lo, const VectorK& hi,
                          const Matrix6& G, const Vector6& g, const Vector6& h0, VectorK& u,
                          Vector6& achieved) noexcept {
  static_assert(R >= 1 && R <= kMaxThrusters, "R rows of the padded storage");
  Eigen::Matrix<double, R, 1> a = c.template head<R>();
  a.noalias() += K.template topRows<R>() * h0;
  u.template head<R>() = a;
  // NaN fails both comparisons: never inside
  if (!((a.array() >= lo.template head<R>().array()) &&
        (a.array() <= hi.template head<R>().array()))
           .all())
    return false;
  achieved = g;
  achieved.noalias() += G * h0;
  return true;
}

/// P = H⁻¹ (see @file) in thruster order, padded: zero rows and columns for the thrusters held
/// by their health and beyond N.
using MatrixP = Eigen::Matrix<double, kMaxThrusters, kMaxThrusters>;

/// The normal form of the allocator's least squares (see @file), in thruster order, padded:
/// P = H⁻¹ on the thrusters not held by their health, and for the residual of the refinement
/// the pieces of A = [W_v B; √ε W_u] and b = [W_v h₀; √ε W_u u_p]: B (with health), W_v²,
/// ε W_u², u_p. Built outside the step (Allocator::set_health).
struct NormalForm {
  MatrixP P = MatrixP::Zero();
  Eigen::Matrix<double, 6, kMaxThrusters> B = Eigen::Matrix<double, 6, kMaxThrusters>::Zero();
  Vector6 wv2 = Vector6::Zero();
  VectorK ew2 = VectorK::Zero(), up = VectorK::Zero();
};

/// The status of a thruster in the active set.
inline constexpr std::int8_t kThrusterFree = 0, kThrusterLower = -1, kThrusterUpper = 1,
                             kThrusterFixed = 2;  // fixed: held by its health (lo = hi)

/// What active_set_schur() did.
struct ActiveSetResult {
  int iterations = 0;
  bool converged = false;
};

/// The Cholesky factor (lower) of P_WW, the working set W held in entry order; fixed storage.
struct SchurFactor {
  double L[kMaxThrusters][kMaxThrusters];
  int W[kMaxThrusters];
  int w = 0;

  /// Append thruster j to W: one new row of L (O(w²)). P_WW stays positive definite (a
  /// principal block of the positive definite P); the guard only keeps rounding from a NaN.
  void append(const MatrixP& P, int j) noexcept {
    double d = P(j, j);
    for (int a = 0; a < w; ++a) {
      double s = P(W[a], j);
      for (int b = 0; b < a; ++b) s -= L[a][b] * L[w][b];
      L[w][a] = s / L[a][a];
      d -= L[w][a] * L[w][a];
    }
    L[w][w] = std::sqrt(std::max(d, std::numeric_limits<double>::min()));
    W[w++] = j;
  }

  /// Remove the entry at position a of W and refactor (O(w³/6)); w is small.
  void remove(const MatrixP& P, int a) noexcept {
    int keep[kMaxThrusters];
    const int old = w;
    int k = 0;
    for (int b = 0; b < old; ++b)
      if (b != a) keep[k++] = W[b];
    w = 0;
    for (int b = 0; b < k; ++b) append(P, keep[b]);
  }

  /// λ = P_WW⁻¹ r (r: w entries), in place.
  void solve(double* r) const noexcept {
    for (int a = 0; a < w; ++a) {
      double s = r[a];
      for (int b = 0; b < a; ++b) s -= L[a][b] * r[b];
      r[a] = s / L[a][a];
    }
    for (int a = w - 1; a >= 0; --a) {
      double s = r[a];
      for (int b = a + 1; b < w; ++b) s -= L[b][a] * r[b];
      r[a] = s / L[a][a];
    }
  }
};

/// The allocator's active-set iterations (control/allocation.hpp, see @file) on the first R
/// rows of the padded storage (R ≥ n): from the feasible u with the working set `status`
/// (kThrusterLower / kThrusterUpper held at lo / hi, kThrusterFixed excluded), at most
/// max_iterations iterations; u and status are updated in place. u₀ is the unconstrained
/// optimum (the pseudo-inverse's thrust, thruster order, padded), gtol the multipliers'
/// tolerance. Every iterate stays within [lo, hi]. No allocation.
template <int R>
inline ActiveSetResult active_set_schur(const NormalForm& S, const Vector6& h0, const VectorK& u0,
                                        const VectorK& lo, const VectorK& hi, int n,
                                        int max_iterations, double gtol, std::int8_t* status,
                                        VectorK& u) noexcept {
  static_assert(R >= 1 && R <= kMaxThrusters, "R rows of the padded storage");
  const MatrixP& P = S.P;
  SchurFactor F;
  for (int i = 0; i < n; ++i)
    if (status[i] == kThrusterLower || status[i] == kThrusterUpper) F.append(P, i);
  ActiveSetResult res;
  Eigen::Matrix<double, R, 1> x;
  double lam[kMaxThrusters];
  while (res.iterations < max_iterations) {
    ++res.iterations;
    // the subspace minimum with W held: x = u₀ + P_{:,W} λ, P_WW λ = u_W − u₀_W
    for (int a = 0; a < F.w; ++a) lam[a] = u[F.W[a]] - u0[F.W[a]];
    F.solve(lam);
    x = u0.template head<R>();
    for (int a = 0; a < F.w; ++a) x.noalias() += P.col(F.W[a]).template head<R>() * lam[a];
    // step towards x; stop at the first bound met
    double alpha = 1.0;
    int block = -1;
    for (int i = 0; i < n; ++i) {
      if (status[i] != kThrusterFree) continue;
      const double p = x[i] - u[i];
      if (x[i] < lo[i] && p < 0.0) {
        const double t = (lo[i] - u[i]) / p;
        if (t < alpha) alpha = t, block = i;
      } else if (x[i] > hi[i] && p > 0.0) {
        const double t = (hi[i] - u[i]) / p;
        if (t < alpha) alpha = t, block = i;
      }
    }
    if (block >= 0) {
      alpha = std::max(alpha, 0.0);
      for (int i = 0; i < n; ++i)
        if (status[i] == kThrusterFree)
          u[i] = std::clamp(u[i] + alpha * (x[i] - u[i]), lo[i], hi[i]);
      const bool low = x[block] < lo[block];
      u[block] = low ? lo[block] : hi[block];
      status[block] = low ? kThrusterLower : kThrusterUpper;
      F.append(P, block);
      continue;
    }
    for (int i = 0; i < n; ++i)
      if (status[i] == kThrusterFree) u[i] = x[i];
    // at the subspace minimum: the multipliers of the bounds held are λ
    int worst = -1;
    double worst_v = gtol;
    for (int a = 0; a < F.w; ++a) {
      const double v = status[F.W[a]] == kThrusterLower ? -lam[a] : lam[a];
      if (v > worst_v) worst_v = v, worst = a;
    }
    if (worst < 0) {
      res.converged = true;
      // one step of refinement on the final working set, the residual from A itself (the
      // corrected semi-normal equations, Björck §2.5): s = Aᵀ(b − A u) on the free thrusters,
      // d_F = H_FF⁻¹ s_F = (P s̃ − P_{:,W} P_WW⁻¹ (P s̃)_W)_F with s̃ = s_F and 0 on W. The
      // iterations' x = u₀ + P_{:,W} λ cancels terms of size ‖P‖ ‖λ‖ (‖P‖ ≈ 1/ε along the
      // null space of B) down to ‖x‖, about 1e-10 relative; the step brings it to the QR's
      // accuracy (about 1e-14)
      Vector6 e = h0;
      e.noalias() -= S.B.template leftCols<R>() * u.template head<R>();
      e = e.cwiseProduct(S.wv2);
      Eigen::Matrix<double, R, 1> sr =
          S.ew2.template head<R>().cwiseProduct(S.up.template head<R>() - u.template head<R>());
      sr.noalias() += S.B.template leftCols<R>().transpose() * e;
      for (int a = 0; a < F.w; ++a) sr[F.W[a]] = 0.0;  // s_F only: no cancellation in P s
      x.noalias() = P.template topLeftCorner<R, R>() * sr;
      for (int a = 0; a < F.w; ++a) lam[a] = x[F.W[a]];
      F.solve(lam);
      for (int a = 0; a < F.w; ++a) x.noalias() -= P.col(F.W[a]).template head<R>() * lam[a];
      for (int i = 0; i < n; ++i)
        if (status[i] == kThrusterFree) u[i] = std::clamp(u[i] + x[i], lo[i], hi[i]);
#ifdef UVMS_DBG
      std::printf("s %g d %g\n", sr.norm(), x.norm());
#endif
      break;
    }
    status[F.W[worst]] = kThrusterFree;
    F.remove(P, worst);
  }
  return res;
}

}  // namespace uvms::detail
