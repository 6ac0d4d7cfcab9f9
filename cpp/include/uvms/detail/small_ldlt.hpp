#pragma once
/// @file
/// Square-root-free Cholesky factorisation A = L D Lᵀ (unit lower L, diagonal D > 0) of a small
/// fixed-size symmetric positive-definite matrix, written out for the IK's 6 × 6 damped J Jᵀ,
/// which it factors once and solves four times a step, and for the vehicle's 6 × 6 articulated
/// inertia in forward dynamics (one solve).
///
/// Why not Eigen::LLT: for a fixed 6 × 6 its solve goes through the general triangular-solve
/// kernels (about 80 ns per solve on the benchmark machine, 28 % of an IK step); here the pivot
/// chain has no square roots, and inverse_factors() gives L⁻¹ and L⁻ᵀ D⁻¹ so that each later
/// solve is two 6 × 6 matrix-vector products with no serial dependency (substitution, solve(),
/// is a chain of 12 dependent steps: slower where the solves are on the critical path, as in
/// the IK). The results equal Eigen's to rounding (tests/cpp/test_inverse_kinematics.cpp).

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace uvms::detail {

template <int N>
class SmallLdlt {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;

  /// The factors of the identity (L = I, D = I).
  SmallLdlt() = default;

  /// Factor A + diagonal_shift · I = L D Lᵀ, reading A's lower triangle. Returns false if a pivot
  /// is not > 0, i.e. A is not numerically positive definite or holds a NaN; solve() and
  /// inverse_factors() then give NaN. No allocation, no exception.
  bool compute(const Matrix& A, double diagonal_shift = 0.0) noexcept {
    // A = L D Lᵀ with unit lower L (no square roots on the pivot chain): d_j = A_jj − Σ L_jk² d_k,
    // L_ij = (A_ij − Σ L_ik d_k L_jk) / d_j
    bool ok = true;
    for (int j = 0; j < N; ++j) {
      double ld[N];  // L_jk d_k
      double d = A(j, j) + diagonal_shift;
      for (int k = 0; k < j; ++k) {
        ld[k] = L_(j, k) * d_[k];
        d -= ld[k] * L_(j, k);
      }
      const bool pivot_ok = d > 0.0;  // false for d ≤ 0 and for NaN
      ok = ok && pivot_ok;
      d_[j] = d;
      inv_d_[j] = pivot_ok ? 1.0 / d : std::numeric_limits<double>::quiet_NaN();
      for (int i = j + 1; i < N; ++i) {
        double s = A(i, j);
        for (int k = 0; k < j; ++k) s -= L_(i, k) * ld[k];
        L_(i, j) = s * inv_d_[j];
      }
    }
    return ok;
  }

  /// x = A⁻¹ b by forward substitution, the diagonal and back substitution (N² multiply-adds and
  /// N multiplies, no divisions: D⁻¹ is kept by compute()). NaN if the factorisation failed.
  [[nodiscard]] Vector solve(const Vector& b) const noexcept {
    double y[N];
    for (int i = 0; i < N; ++i) {
      double s = b[i];
      for (int k = 0; k < i; ++k) s -= L_(i, k) * y[k];
      y[i] = s;
    }
    for (int i = 0; i < N; ++i) y[i] *= inv_d_[i];
    Vector x;
    for (int i = N - 1; i >= 0; --i) {
      double s = y[i];
      for (int k = i + 1; k < N; ++k) s -= L_(k, i) * x[k];
      x[i] = s;
    }
    return x;
  }

  /// The factors of A⁻¹ = (L⁻ᵀ D⁻¹) L⁻¹: `Linv` = L⁻¹ (unit lower) and `LinvT_Dinv` = L⁻ᵀ D⁻¹
  /// (upper), zeros included, so that A⁻¹ b = LinvT_Dinv (Linv b) is two matrix-vector products
  /// (about a third of the work of forming A⁻¹ itself). Such a solve has the forward error of
  /// substitution (≲ κ(A) ε) but not its small residual; the IK's A = J Jᵀ + μ² I is
  /// conditioned by its damping. NaN if the factorisation failed.
  void inverse_factors(Matrix& Linv, Matrix& LinvT_Dinv) const noexcept {
    // X = L⁻¹ (unit lower): X_ij = −Σ_{k=j}^{i−1} L_ik X_kj
    Linv.setIdentity();
    for (int j = 0; j < N; ++j)
      for (int i = j + 1; i < N; ++i) {
        double s = -L_(i, j);
        for (int k = j + 1; k < i; ++k) s -= L_(i, k) * Linv(k, j);
        Linv(i, j) = s;
      }
    for (int b = 0; b < N; ++b)
      for (int a = 0; a < N; ++a) LinvT_Dinv(a, b) = Linv(b, a) * inv_d_[b];
  }

 private:
  Matrix L_ = Matrix::Zero();  // strictly lower part used (unit diagonal)
  Vector d_ = Vector::Ones();
  Vector inv_d_ = Vector::Ones();
};

}  // namespace uvms::detail
