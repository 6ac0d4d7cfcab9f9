#pragma once
/// @file
/// Cholesky factorisation of a small fixed-size symmetric positive-definite matrix, written out
/// for the IK's 6 × 6 damped J Jᵀ, which it factors and solves up to four times a step.
///
/// Why not Eigen::LLT: for a fixed 6 × 6 its solve goes through the general triangular-solve
/// kernels (about 80 ns per solve on the benchmark machine, 28 % of an IK step); the unrolled
/// substitutions here keep the 21 factor entries and the right-hand side in registers. The
/// result equals Eigen's to rounding (tests/cpp/test_inverse_kinematics.cpp).

#include <Eigen/Core>
#include <cmath>

namespace uvms::detail {

template <int N>
class SmallCholesky {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;

  SmallCholesky() noexcept { compute(Matrix::Identity()); }

  /// Factor A = L Lᵀ, reading A's lower triangle. Returns false (and ok() is false) if a pivot
  /// is not > 0, i.e. A is not numerically positive definite or holds a NaN; solve() then
  /// returns NaN. No allocation, no exception.
  bool compute(const Matrix& A) noexcept {
    ok_ = true;
    for (int j = 0; j < N; ++j) {
      double d = A(j, j);
      for (int k = 0; k < j; ++k) d -= L_(j, k) * L_(j, k);
      if (!(d > 0.0)) ok_ = false;
      inv_diag_[j] = 1.0 / std::sqrt(d);  // NaN or inf when d ≤ 0: propagates to solve()
      for (int i = j + 1; i < N; ++i) {
        double s = A(i, j);
        for (int k = 0; k < j; ++k) s -= L_(i, k) * L_(j, k);
        L_(i, j) = s * inv_diag_[j];
      }
    }
    return ok_;
  }

  /// x = A⁻¹ b by forward and back substitution.
  [[nodiscard]] Vector solve(const Vector& b) const noexcept {
    double y[N];
    for (int i = 0; i < N; ++i) {
      double s = b[i];
      for (int k = 0; k < i; ++k) s -= L_(i, k) * y[k];
      y[i] = s * inv_diag_[i];
    }
    for (int i = N - 1; i >= 0; --i) {
      double s = y[i];
      for (int k = i + 1; k < N; ++k) s -= L_(k, i) * y[k];
      y[i] = s * inv_diag_[i];
    }
    Vector x;
    for (int i = 0; i < N; ++i) x[i] = y[i];
    return x;
  }

  /// Whether the last compute() found A positive definite.
  [[nodiscard]] bool ok() const noexcept { return ok_; }

 private:
  Matrix L_ = Matrix::Zero();  // strictly lower part used; the diagonal is kept inverted
  Vector inv_diag_ = Vector::Ones();
  bool ok_ = true;
};

}  // namespace uvms::detail
