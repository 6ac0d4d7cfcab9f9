#pragma once
/// @file
/// Central finite differences, to check analytic Jacobians (STYLE.md section 8, item 4).

#include <Eigen/Core>

namespace uvms::test {

/// Default step: near the optimum h ~ cbrt(machine epsilon) ~ 6e-6 for O(1) inputs, where the
/// O(h²) truncation error and the O(eps / h) rounding error are balanced.
inline constexpr double kNumDiffStep = 1e-6;

/// Jacobian J(x) = ∂f/∂x of f: R^n -> R^m by central differences,
///   J.col(i) = (f(x + h e_i) - f(x - h e_i)) / (2 h).
/// The truncation error is O(h²) (about |f'''| h² / 6 per entry), the rounding error about
/// eps |f| / h; with the default h = 1e-6 and O(1) values both stay below ~1e-9, so compare
/// against analytic Jacobians with a tolerance around 1e-8, not tighter.
/// `f` takes a const Eigen::VectorXd& and returns something convertible to Eigen::VectorXd.
template <typename F>
Eigen::MatrixXd central_difference(const F& f, const Eigen::VectorXd& x, double h = kNumDiffStep) {
  const Eigen::Index n = x.size();
  Eigen::MatrixXd jac;
  Eigen::VectorXd xp = x;
  Eigen::VectorXd xm = x;
  for (Eigen::Index i = 0; i < n; ++i) {
    xp(i) = x(i) + h;
    xm(i) = x(i) - h;
    const Eigen::VectorXd fp = f(xp);
    const Eigen::VectorXd fm = f(xm);
    if (i == 0) jac.resize(fp.size(), n);
    jac.col(i) = (fp - fm) / (xp(i) - xm(i));  // the representable step, not exactly 2 h
    xp(i) = x(i);
    xm(i) = x(i);
  }
  if (n == 0) jac.resize(Eigen::VectorXd(f(x)).size(), 0);
  return jac;
}

}  // namespace uvms::test
