#pragma once
/// @file
/// Square-root-free Cholesky factorisation A = L D Lᵀ (unit lower L, diagonal D > 0) of a small
/// fixed-size symmetric positive-definite matrix, written out for the IK's 6 × 6 damped J Jᵀ,
/// which it factors once and solves four times a step, and for the vehicle's 6 × 6 articulated
/// inertia in forward dynamics (one solve).
///
/// Why not Eigen::LLT: for a fixed 6 × 6 its solve goes through the general triangular-solve
/// kernels (about 80 ns per solve on the benchmark machine, 28 % of an IK step); here the pivot
/// chain has no square roots, and inverse() gives A⁻¹ so that each later solve is one 6 × 6
/// matrix-vector product with no serial dependency. The results equal Eigen's to rounding
/// (tests/cpp/test_inverse_kinematics.cpp).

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
  /// is not > 0, i.e. A is not numerically positive definite or holds a NaN; inverse() then gives
  /// NaN. No allocation, no exception.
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

  /// A⁻¹ = L⁻ᵀ D⁻¹ L⁻¹ into `inv` (symmetric, both triangles written). A solve as inv · b has
  /// the forward error of forward and back substitution (≲ κ(A) ε) but not their small residual;
  /// the IK's A = J Jᵀ + μ² I is conditioned by its damping. NaN if the factorisation failed.
  void inverse(Matrix& inv) const noexcept {
    // X = L⁻¹ (unit lower): X_ij = −Σ_{k=j}^{i−1} L_ik X_kj
    Matrix X = Matrix::Identity();
    for (int j = 0; j < N; ++j)
      for (int i = j + 1; i < N; ++i) {
        double s = -L_(i, j);
        for (int k = j + 1; k < i; ++k) s -= L_(i, k) * X(k, j);
        X(i, j) = s;
      }
    // (A⁻¹)_ab = Σ_{k ≥ max(a, b)} X_ka X_kb / d_k
    for (int b = 0; b < N; ++b)
      for (int a = b; a < N; ++a) {
        double s = 0.0;
        for (int k = a; k < N; ++k) s += X(k, a) * X(k, b) * inv_d_[k];
        inv(a, b) = s;
        inv(b, a) = s;
      }
  }

 private:
  Matrix L_ = Matrix::Zero();  // strictly lower part used (unit diagonal)
  Vector d_ = Vector::Ones();
  Vector inv_d_ = Vector::Ones();
};

}  // namespace uvms::detail
