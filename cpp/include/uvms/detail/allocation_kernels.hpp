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
/// (u₀ = P Aᵀb the unconstrained optimum, the pseudo-inverse's thrust). The iterations keep the
/// Cholesky factor L of P_WW in Z = P_{:,W} L⁻ᵀ (SchurFactor), updated as W changes by one
/// thruster, never refactored: an iteration costs the ratio test over the free thrusters and
/// O(8 |W|) to add or drop one bound, instead of a Householder QR of the (6 + N) × |F| free
/// block; the factor is kept from one call to the next with the warm start. While at most
/// three thrusters are free, the subspace minimum is solved from the free side instead (FreeBlock:
/// the |F| × |F| block H_FF of H itself, afresh every iteration), not by building the factor of the
/// 6-7 bounds of a saturated cold start, a serial chain of a square root and a division per bound.
/// The iterates, steps and multiplier tests are those of the readable form
/// (Allocator::allocate_reference(), QR); the two agree to rounding
/// (tests/cpp/test_allocation_kernel.cpp).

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
/// G = B K, g = B c (the precomputed M = B B^#). Returns inside; `achieved` is written only
/// when inside.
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
/// product of R rows instead of kMaxThrusters (R = 8 for the BlueROV2 Heavy). The achieved
/// wrench G h₀ + g is computed beside u, not after the check (it does not depend on u), and
/// written whatever the verdict; the check is one branch-free pass, u − lo and hi − u both ≥ 0
/// (their minimum is NaN exactly where u is, and a NaN anywhere makes their sum NaN: never
/// inside). u's rows from R on are left as they are.
template <int R>
inline bool pinv_allocate(const MatrixK& K, const VectorK& c, const VectorK& lo, const VectorK& hi,
                          const Matrix6& G, const Vector6& g, const Vector6& h0, VectorK& u,
                          Vector6& achieved) noexcept {
  static_assert(R >= 1 && R <= kMaxThrusters, "R rows of the padded storage");
  Eigen::Matrix<double, R, 1> a = c.template head<R>();
  a.noalias() += K.template topRows<R>() * h0;
  Vector6 w = g;
  w.noalias() += G * h0;
  u.template head<R>() = a;
  achieved = w;
  const Eigen::Array<double, R, 1> margin =
      (a.array() - lo.template head<R>().array())
          .cwiseMin(hi.template head<R>().array() - a.array());
  return margin.minCoeff() >= 0.0 && !std::isnan(margin.sum());
}

/// P = H⁻¹ (see @file) in thruster order, padded: zero rows and columns for the thrusters held
/// by their health and beyond N.
using MatrixP = Eigen::Matrix<double, kMaxThrusters, kMaxThrusters>;

/// The normal form of the allocator's least squares (see @file), in thruster order, padded:
/// P = H⁻¹ and H on the thrusters not held by their health, and for the residual of the refinement
/// the pieces of A = [W_v B; √ε W_u] and b = [W_v h₀; √ε W_u u_p]: B (with health), W_v²,
/// ε W_u², u_p. Built outside the step (Allocator::set_health).
struct NormalForm {
  MatrixP P = MatrixP::Zero();
  MatrixP H = MatrixP::Zero();  ///< H itself, on the same thrusters (zero elsewhere)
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
  bool factor_valid = false;  ///< the SchurFactor factors the working set left in `status`
};

/// The working set's factor, kept in the columns of Z = P_{:,W} L⁻ᵀ, where P_WW = L Lᵀ
/// (Cholesky, lower): Z's rows on W are L itself (Z_{W,:} = P_WW L⁻ᵀ = L), so that with
/// y = L⁻¹ (v_W − u₀_W) the subspace minimum is x = u₀ + Z y (the multipliers are λ = L⁻ᵀ y).
/// W changes by one thruster per iteration and Z, y and x follow it, never refactored:
/// - j enters W: L's new row is Z's row j (L⁻¹ P_{W,j}), its diagonal
///   δ = √(P_jj − ‖Z_{j,:}‖²), the new column z = (P_{:,j} − Z Z_{j,:}ᵀ) / δ, y's new entry
///   (v_j − u₀_j − Z_{j,:} y) / δ, and x += z y_new: O(R |W|);
/// - the entry at position a leaves: L without its row a has one entry right of the diagonal
///   in each later row; Givens rotations G of the columns (k, k + 1), k = a, …, |W| − 2, zero
///   them, applied to all of Z's rows (Z G) and to y (Gᵀ y), which keeps Z y; the last column
///   and entry then drop out, x −= z_last y_last: O(R (|W| − a)).
/// Fixed storage, column-major (each column of Z an R-vector).
struct SchurFactor {
  MatrixP Z = MatrixP::Zero();
  double y[kMaxThrusters] = {};
  int W[kMaxThrusters] = {};
  int w = 0;

  /// Append thruster j (not in W, with v_j − u₀_j = r) and update x = u₀ + Z y. P_WW stays
  /// positive definite (a principal block of the positive definite P); the guard only keeps
  /// rounding from a NaN.
  template <int R>
  void append(const MatrixP& P, int j, double r, Eigen::Matrix<double, R, 1>& x) noexcept {
    if (w >= R) return;  // W never holds more thrusters than there are
    double d = P(j, j), yr = r;
    Eigen::Matrix<double, R, 1> z = P.col(j).template head<R>();
    for (int a = 0; a < w; ++a) {
      const double l = Z(j, a);
      d -= l * l;
      yr -= l * y[a];
      z.noalias() -= Z.col(a).template head<R>() * l;
    }
    const double delta = std::sqrt(std::max(d, std::numeric_limits<double>::min()));
    const double inv = 1.0 / delta;
    z *= inv;
    z[j] = delta;
    Z.col(w).template head<R>() = z;
    y[w] = yr * inv;
    x.noalias() += z * y[w];
    W[w++] = j;
  }

  /// Remove the entry at position a of W (see above) and update x.
  template <int R>
  void remove(int a, Eigen::Matrix<double, R, 1>& x) noexcept {
    if (a < 0 || a >= w) return;
    for (int k = a; k + 1 < w; ++k) {
      const int row = W[k] = W[k + 1];  // L's row k (the former k + 1): entries at k, k + 1
      const double p = Z(row, k), q = Z(row, k + 1);
      const double h = std::sqrt(p * p + q * q);  // ‖L's row‖ ≤ √‖P‖: no overflow
      const double inv = 1.0 / h;                 // one division, not two
      const double c = p * inv, s = q * inv;
      const Eigen::Matrix<double, R, 1> zk = Z.col(k).template head<R>();
      const Eigen::Matrix<double, R, 1> zk1 = Z.col(k + 1).template head<R>();
      Z.col(k).template head<R>() = c * zk + s * zk1;
      Z.col(k + 1).template head<R>() = c * zk1 - s * zk;
      Z(row, k) = h;
      Z(row, k + 1) = 0.0;
      const double yk = y[k], yk1 = y[k + 1];
      y[k] = c * yk + s * yk1;
      y[k + 1] = c * yk1 - s * yk;
    }
    --w;
    x.noalias() -= Z.col(w).template head<R>() * y[w];
  }

  /// Factor the working set of `status` (the thrusters at a bound) from scratch, in thruster
  /// order, with x = u₀ + Z y for the iterate u (held entries v_W): the cold start.
  template <int R>
  void rebuild(const MatrixP& P, const std::int8_t* status, int n, const VectorK& u0,
               const VectorK& u, Eigen::Matrix<double, R, 1>& x) noexcept {
    w = 0;
    x = u0.template head<R>();
    for (int i = 0; i < n && i < R; ++i)
      if (status[i] == kThrusterLower || status[i] == kThrusterUpper)
        append<R>(P, i, u[i] - u0[i], x);
  }

  /// The same W, a new u₀ (the next call, warm): y = L⁻¹ (v_W − u₀_W), x = u₀ + Z y.
  template <int R>
  void resolve(const VectorK& u0, const VectorK& u, Eigen::Matrix<double, R, 1>& x) noexcept {
    x = u0.template head<R>();
    for (int a = 0; a < w; ++a) {
      double s = u[W[a]] - u0[W[a]];
      for (int b = 0; b < a; ++b) s -= Z(W[a], b) * y[b];
      y[a] = s / Z(W[a], a);
      x.noalias() += Z.col(a).template head<R>() * y[a];
    }
  }
};

/// The free side of the same subspace minimum, for a working set that holds all but a few
/// thrusters (the cold start of a saturated demand: 6-7 of 8 at a bound). With W held at v_W
/// and F the free thrusters, H x = Aᵀb on F and H u₀ = Aᵀb give
///
///     H_FF (x_F − u₀_F) = −H_FW (v_W − u₀_W),
///
/// an |F| × |F| system instead of the |W| appends of SchurFactor::rebuild() (a serial chain of
/// |W| square roots and divisions). H_FF = L D Lᵀ (L unit lower, no square roots), refactored
/// from scratch whenever F changes (O(|F|³), for |F| ≤ kMaxFree).
template <int R>
struct FreeBlock {
  static constexpr int kMaxFree = 3;  ///< beyond: SchurFactor (its O(R |W|) updates)
  int F[R] = {};
  int f = 0;
  double E[R][R];  // E[a][b] = L_ab D_b (b < a), written before it is read
  double dinv[R];  // 1 / D_a

  /// Factor H_FF for the free thrusters `free` (nf ≤ kMaxFree of them, ascending).
  void factor(const MatrixP& H, const int* free, int nf) noexcept {
    f = nf;
    for (int a = 0; a < f; ++a) F[a] = free[a];
    for (int a = 0; a < f; ++a) {
      double d = H(F[a], F[a]);
      for (int b = 0; b < a; ++b) {
        double e = H(F[a], F[b]);
        for (int c = 0; c < b; ++c) e -= E[a][c] * (E[b][c] * dinv[c]);
        E[a][b] = e;
        d -= e * (e * dinv[b]);
      }
      // H_FF is positive definite (H is, through ε); the guard only keeps rounding from a NaN
      dinv[a] = 1.0 / std::max(d, std::numeric_limits<double>::min());
    }
  }

  /// t ← H_FF⁻¹ t (t indexed by position in F).
  void solve(double* t) const noexcept {
    for (int a = 0; a < f; ++a)
      for (int b = 0; b < a; ++b) t[a] -= E[a][b] * dinv[b] * t[b];
    for (int a = f - 1; a >= 0; --a) {
      t[a] *= dinv[a];
      for (int b = a + 1; b < f; ++b) t[a] -= E[b][a] * dinv[a] * t[b];
    }
  }

  /// The subspace minimum on F (x's entries on F; elsewhere u₀), the iterate u holding W.
  void minimum(const MatrixP& H, const VectorK& u0, const VectorK& u,
               Eigen::Matrix<double, R, 1>& x) const noexcept {
    // v_W − u₀_W on W, 0 on F (and on the thrusters held by their health, u = u₀ there, and
    // beyond n: zero rows and columns of H)
    Eigen::Matrix<double, R, 1> r = u.template head<R>() - u0.template head<R>();
    for (int a = 0; a < f; ++a) r[F[a]] = 0.0;
    double t[R];
    for (int a = 0; a < f; ++a) t[a] = H.col(F[a]).template head<R>().dot(r);
    solve(t);
    x = u0.template head<R>();
    for (int a = 0; a < f; ++a) x[F[a]] -= t[a];
  }
};

/// The allocator's active-set iterations (control/allocation.hpp, see @file) on the first R
/// rows of the padded storage (n ≤ R thrusters): from the feasible u with the working set
/// `status` (kThrusterLower / kThrusterUpper held at lo / hi, kThrusterFixed excluded), at most
/// max_iterations iterations; u, status and F are updated in place. F factors status's working
/// set on entry when `factor_valid`. While at most FreeBlock::kMaxFree thrusters are free, each
/// iteration solves from the free side (FreeBlock) instead; with more free, F is resolved if
/// valid, else rebuilt (the result's factor_valid: whether F factors the working set left in
/// status). u₀ is the
/// unconstrained optimum (the pseudo-inverse's thrust, thruster order, padded), gtol the
/// multipliers' tolerance. Every iterate stays within [lo, hi]. An iteration costs the ratio
/// test over the free thrusters and one update of F (O(R |W|), above); one that meets no bound
/// also the multipliers, from the residual (O(6 R)). No allocation.
template <int R>
inline ActiveSetResult active_set_schur(const NormalForm& S, const Vector6& h0, const VectorK& u0,
                                        const VectorK& lo, const VectorK& hi, int n,
                                        int max_iterations, double gtol, std::int8_t* status,
                                        SchurFactor& F, bool factor_valid, VectorK& u) noexcept {
  static_assert(R >= 1 && R <= kMaxThrusters, "R rows of the padded storage");
  const int m = n < R ? n : R;  // every loop over the thrusters within the R rows
  const MatrixP& P = S.P;
  ActiveSetResult res;
  Eigen::Matrix<double, R, 1> x;  // the subspace minimum with W held: x = u₀ + Z y
  // the free side while at most FreeBlock::kMaxFree thrusters are free (x solved afresh every
  // iteration, cheaper then than even the kept factor's resolve: a division per bound, in
  // series), else the factor kept (warm) or rebuilt
  FreeBlock<R> free_block;
  int nf0 = 0;
  for (int i = 0; i < m; ++i) nf0 += status[i] == kThrusterFree;
  bool schur = factor_valid && nf0 > FreeBlock<R>::kMaxFree;
  if (schur) F.resolve<R>(u0, u, x);
  while (res.iterations < max_iterations) {
    ++res.iterations;
    int free[R], nf = 0;  // the free thrusters, ascending (status changes only below)
    for (int i = 0; i < m; ++i)
      if (status[i] == kThrusterFree) free[nf++] = i;
    if (!schur) {
      if (nf <= FreeBlock<R>::kMaxFree) {
        free_block.factor(S.H, free, nf);
        free_block.minimum(S.H, u0, u, x);
      } else {
        F.rebuild<R>(P, status, m, u0, u, x);
        schur = true;
      }
    }
    // step towards x; stop at the first bound met
    double alpha = 1.0;
    int block = -1;
    bool block_low = false;
    for (int a = 0; a < nf; ++a) {
      const int i = free[a];
      const double p = x[i] - u[i];
      if (x[i] < lo[i] && p < 0.0) {
        const double t = (lo[i] - u[i]) / p;
        if (t < alpha) alpha = t, block = i, block_low = true;
      } else if (x[i] > hi[i] && p > 0.0) {
        const double t = (hi[i] - u[i]) / p;
        if (t < alpha) alpha = t, block = i, block_low = false;
      }
    }
    if (block >= 0) {
      alpha = std::max(alpha, 0.0);
      for (int a = 0; a < nf; ++a) {
        const int i = free[a];
        u[i] = std::clamp(u[i] + alpha * (x[i] - u[i]), lo[i], hi[i]);
      }
      u[block] = block_low ? lo[block] : hi[block];
      status[block] = block_low ? kThrusterLower : kThrusterUpper;
      if (schur) F.append<R>(P, block, u[block] - u0[block], x);
      continue;
    }
    for (int a = 0; a < nf; ++a) u[free[a]] = x[free[a]];
    // at the subspace minimum: the multipliers of the bounds held are the gradient of the
    // stacked least squares, g = Aᵀ(A u − b) = Bᵀ W_v² (B u − h₀) + ε W_u² (u − u_p), on W
    // (= λ; from the residual, as allocate_reference() computes them: accurate to about
    // ‖A‖² ‖u‖ 1e-16, far below gtol, where L⁻ᵀ y would carry κ(L))
    Vector6 e = S.B.template leftCols<R>() * u.template head<R>() - h0;
    e = e.cwiseProduct(S.wv2);
    Eigen::Matrix<double, R, 1> g =
        S.ew2.template head<R>().cwiseProduct(u.template head<R>() - S.up.template head<R>());
    g.noalias() += S.B.template leftCols<R>().transpose() * e;
    int worst = -1;
    double worst_v = gtol;
    for (int i = 0; i < m; ++i) {
      if (status[i] != kThrusterLower && status[i] != kThrusterUpper) continue;
      const double v = status[i] == kThrusterLower ? -g[i] : g[i];  // > 0: inward lowers J
      if (v > worst_v) worst_v = v, worst = i;
    }
    if (worst < 0) {
      res.converged = true;
      // one step of refinement on the final working set, the residual from A itself (the
      // corrected semi-normal equations, Björck §2.5): s = −g on the free thrusters,
      // d_F = H_FF⁻¹ s_F = (P s̃ − P_{:,W} P_WW⁻¹ (P s̃)_W)_F = (P s̃ − Z Zᵀ s̃)_F with s̃ = s_F
      // and 0 on W. The iterations' x = u₀ + Z y cancels terms of size ‖P‖ ‖λ‖ (‖P‖ ≈ 1/ε along
      // the null space of B) down to ‖x‖, about 1e-10 relative; the step brings it to the QR's
      // accuracy (about 1e-14)
      for (int i = 0; i < m; ++i)  // s_F only: no cancellation in P s
        g[i] = status[i] == kThrusterFree ? -g[i] : 0.0;
      if (schur) {
        x.noalias() = P.template topLeftCorner<R, R>() * g;
        for (int a = 0; a < F.w; ++a)
          x.noalias() -= F.Z.col(a).template head<R>() * F.Z.col(a).template head<R>().dot(g);
      } else {  // the free side: d_F = H_FF⁻¹ s_F, the same F as this iteration's factor
        double t[R];
        for (int a = 0; a < free_block.f; ++a) t[a] = g[free_block.F[a]];
        free_block.solve(t);
        for (int a = 0; a < free_block.f; ++a) x[free_block.F[a]] = t[a];
      }
      for (int a = 0; a < nf; ++a) {
        const int i = free[a];
        u[i] = std::clamp(u[i] + x[i], lo[i], hi[i]);
      }
      break;
    }
    status[worst] = kThrusterFree;
    if (schur) {
      int pos = 0;  // worst's position in W
      while (pos + 1 < F.w && F.W[pos] != worst) ++pos;
      F.remove<R>(pos, x);
    }
  }
  res.factor_valid = schur;
  return res;
}

}  // namespace uvms::detail
