#pragma once
/// @file
/// Validation helpers used by constructors and validate() functions (never on a hot path).
/// Each throws std::invalid_argument with a message naming the field and the offending value.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace uvms::detail {

template <typename Derived>
std::string format_value(const Eigen::DenseBase<Derived>& x) {
  std::ostringstream os;
  os.precision(10);
  const Eigen::IOFormat fmt(Eigen::FullPrecision, Eigen::DontAlignCols, ", ", "; ", "", "", "[",
                            "]");
  os << x.format(fmt);
  return os.str();
}

inline std::string format_value(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

[[noreturn]] inline void fail(const std::string& field, const std::string& what,
                              const std::string& value) {
  throw std::invalid_argument(field + ": " + what + " (got " + value + ")");
}

inline void require_finite(const std::string& field, double x) {
  if (!std::isfinite(x)) fail(field, "must be finite", format_value(x));
}

template <typename Derived>
void require_finite(const std::string& field, const Eigen::DenseBase<Derived>& x) {
  if (!x.derived().allFinite()) fail(field, "must be finite", format_value(x));
}

inline void require_positive(const std::string& field, double x) {
  require_finite(field, x);
  if (!(x > 0.0)) fail(field, "must be > 0", format_value(x));
}

inline void require_nonnegative(const std::string& field, double x) {
  require_finite(field, x);
  if (!(x >= 0.0)) fail(field, "must be >= 0", format_value(x));
}

template <typename Derived>
void require_nonnegative(const std::string& field, const Eigen::DenseBase<Derived>& x) {
  require_finite(field, x);
  if ((x.derived().array() < 0.0).any()) fail(field, "entries must be >= 0", format_value(x));
}

/// Smallest eigenvalue of a symmetric matrix (the lower triangle is ignored), by cyclic Jacobi
/// rotations [Golub & Van Loan, Matrix Computations, §8.5]. For the small matrices that
/// validation sees (3 × 3 to 9 × 9, a handful per model) this is as accurate as a QR-based
/// solver and, being a few plain loops, far cheaper to compile than Eigen's
/// SelfAdjointEigenSolver, which every translation unit would otherwise instantiate.
inline double symmetric_min_eigenvalue(Eigen::MatrixXd A) {
  const Eigen::Index n = A.rows();
  if (n == 0) return 0.0;
  for (Eigen::Index p = 0; p < n; ++p)
    for (Eigen::Index q = p + 1; q < n; ++q) A(q, p) = A(p, q);
  const double scale2 = A.squaredNorm();
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off2 = 0.0;
    for (Eigen::Index p = 0; p < n; ++p)
      for (Eigen::Index q = p + 1; q < n; ++q) off2 += A(p, q) * A(p, q);
    if (!(off2 > 1e-34 * scale2)) break;  // off-diagonal ≤ 1e-17 ‖A‖: the diagonal is converged
    for (Eigen::Index p = 0; p < n; ++p) {
      for (Eigen::Index q = p + 1; q < n; ++q) {
        const double apq = A(p, q);
        if (apq == 0.0) continue;
        // the rotation J(p, q, θ) with Jᵀ A J zero at (p, q): t = tan θ, the smaller root
        const double theta = (A(q, q) - A(p, p)) / (2.0 * apq);
        const double t =
            std::abs(theta) > 1e150
                ? 0.5 / theta
                : std::copysign(1.0, theta) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (Eigen::Index k = 0; k < n; ++k) {  // A ← A J (columns p, q)
          const double akp = A(k, p), akq = A(k, q);
          A(k, p) = c * akp - s * akq;
          A(k, q) = s * akp + c * akq;
        }
        for (Eigen::Index k = 0; k < n; ++k) {  // A ← Jᵀ A (rows p, q)
          const double apk = A(p, k), aqk = A(q, k);
          A(p, k) = c * apk - s * aqk;
          A(q, k) = s * apk + c * aqk;
        }
      }
    }
  }
  return A.diagonal().minCoeff();
}

/// Symmetric within a relative tolerance, and with eigenvalues ≥ −tol·scale (semidefinite) or
/// > tol·scale (definite).
template <typename Derived>
void require_symmetric_psd(const std::string& field, const Eigen::MatrixBase<Derived>& M,
                           bool definite) {
  require_finite(field, M);
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  const double tol = 1e-9 * scale;
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > tol)
    fail(field, "must be symmetric", format_value(M));
  const double min_eig = symmetric_min_eigenvalue(Eigen::MatrixXd(M.derived()));
  if (definite ? !(min_eig > tol) : !(min_eig >= -tol))
    fail(field,
         std::string("must be symmetric positive ") + (definite ? "definite" : "semidefinite") +
             " (smallest eigenvalue " + format_value(min_eig) + ")",
         format_value(M));
}

}  // namespace uvms::detail
