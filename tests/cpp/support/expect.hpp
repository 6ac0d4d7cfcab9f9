#pragma once
/// @file
/// Matrix assertions for GoogleTest: EXPECT_MATRIX_NEAR / ASSERT_MATRIX_NEAR; expect_rejects
/// for the std::invalid_argument that names a field; sci for RecordProperty values.
///
/// Both sides may be any Eigen dense expression (fixed or dynamic size, any real scalar); they
/// are evaluated to Eigen::MatrixXd. On failure the message shows both matrices, their shapes
/// and the largest absolute difference with its position. Extra context can be streamed:
///   EXPECT_MATRIX_NEAR(direct, chained, test::kExact) << "sample " << k;

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

namespace uvms::test {

/// Tolerance for identities that hold exactly in real arithmetic and lose only a few ulps of
/// O(1) quantities to rounding in double precision (about 1e4 * machine epsilon).
inline constexpr double kExact = 1e-12;

namespace detail {

/// Round-trip precision (17 significant digits), one row per line, so that failing values can
/// be pasted back into a test.
inline const Eigen::IOFormat& matrix_format() {
  static const Eigen::IOFormat format(17, 0, ", ", "\n", "  [", "]");
  return format;
}

/// Predicate-format helper behind EXPECT_MATRIX_NEAR: |a_ij - b_ij| <= tol for all i, j.
/// NaN anywhere fails (a NaN difference is never <= tol).
template <typename DerivedA, typename DerivedB>
::testing::AssertionResult matrix_near(const char* a_expr, const char* b_expr, const char* tol_expr,
                                       const Eigen::DenseBase<DerivedA>& a,
                                       const Eigen::DenseBase<DerivedB>& b, double tol) {
  const Eigen::MatrixXd ma = a.derived().template cast<double>();
  const Eigen::MatrixXd mb = b.derived().template cast<double>();

  if (ma.rows() != mb.rows() || ma.cols() != mb.cols()) {
    return ::testing::AssertionFailure()
           << "shape mismatch: " << a_expr << " is " << ma.rows() << "x" << ma.cols() << ", "
           << b_expr << " is " << mb.rows() << "x" << mb.cols() << "\n"
           << a_expr << " =\n"
           << ma.format(matrix_format()) << "\n"
           << b_expr << " =\n"
           << mb.format(matrix_format());
  }
  if (ma.size() == 0) return ::testing::AssertionSuccess();

  // Scan by hand rather than with maxCoeff() so that a NaN is found and reported.
  double max_diff = 0.0;
  Eigen::Index max_row = 0, max_col = 0;
  for (Eigen::Index j = 0; j < ma.cols(); ++j) {
    for (Eigen::Index i = 0; i < ma.rows(); ++i) {
      const double d = std::abs(ma(i, j) - mb(i, j));
      if (std::isnan(d) || d > max_diff) {
        max_diff = d;
        max_row = i;
        max_col = j;
        if (std::isnan(d)) break;
      }
    }
    if (std::isnan(max_diff)) break;
  }
  if (max_diff <= tol) return ::testing::AssertionSuccess();

  std::ostringstream out;
  out.precision(17);
  out << a_expr << " and " << b_expr << " differ by " << max_diff << " at (" << max_row << ", "
      << max_col << "), which exceeds " << tol_expr << " = " << tol << "\n"
      << a_expr << " =\n"
      << ma.format(matrix_format()) << "\n"
      << b_expr << " =\n"
      << mb.format(matrix_format());
  return ::testing::AssertionFailure() << out.str();
}

}  // namespace detail

/// The message of the std::invalid_argument thrown by f ("" if none was thrown).
template <typename F>
std::string invalid_argument_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

/// Expects f to throw std::invalid_argument whose message starts with "field:".
template <typename F>
void expect_rejects(const std::string& field, F&& f) {
  const std::string msg = invalid_argument_message(f);
  EXPECT_EQ(msg.rfind(field + ":", 0), 0u)
      << "expected a message naming '" << field << "', got '" << msg << "'";
}

/// A value for RecordProperty, in scientific notation with 3 significant digits.
inline std::string sci(double x) {
  std::ostringstream os;
  os << std::scientific << std::setprecision(2) << x;
  return os.str();
}

}  // namespace uvms::test

/// Non-fatal: every coefficient of `a` is within `tol` of `b` (same shape required).
#define EXPECT_MATRIX_NEAR(a, b, tol) \
  EXPECT_PRED_FORMAT3(::uvms::test::detail::matrix_near, a, b, tol)

/// Fatal version of EXPECT_MATRIX_NEAR.
#define ASSERT_MATRIX_NEAR(a, b, tol) \
  ASSERT_PRED_FORMAT3(::uvms::test::detail::matrix_near, a, b, tol)
