#pragma once
/// @file
/// Validation helpers used by constructors and validate() functions (never on a hot path).
/// Each throws std::invalid_argument with a message naming the field and the offending value.

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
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
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(M.derived()),
                                                    Eigen::EigenvaluesOnly);
  const double min_eig = es.eigenvalues().minCoeff();
  if (definite ? !(min_eig > tol) : !(min_eig >= -tol))
    fail(field,
         std::string("must be symmetric positive ") + (definite ? "definite" : "semidefinite") +
             " (smallest eigenvalue " + format_value(min_eig) + ")",
         format_value(M));
}

}  // namespace uvms::detail
