#pragma once
/// @file
/// Shared helpers of the binding layer (STYLE.md §6): the bind_<area>() entry points, and the
/// conversion of array-like Python inputs to Eigen values with shape and finiteness checks that
/// raise ValueError (std::invalid_argument) naming the argument and the shape it got.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "uvms/detail/validate.hpp"
#include "uvms/types.hpp"

namespace py = pybind11;

/// Spatial algebra: S(.), quaternions, U of Eqs. (1)-(2) (bind_spatial.cpp).
void bind_spatial(py::module_& m);
/// Bodies, hydrodynamics, the chain model, the state and the case study (bind_model.cpp).
void bind_model(py::module_& m);
/// Kinematics and dynamics free functions, Eqs. (1)-(9) (bind_dynamics.cpp).
void bind_dynamics(py::module_& m);
/// The adaptive controller, Eqs. (10)-(18) (bind_control.cpp; filled by the controller issue).
void bind_control(py::module_& m);
/// The simulator (bind_sim.cpp).
void bind_sim(py::module_& m);
/// Scenario files: load_scenario, dump_scenario (bind_io.cpp).
void bind_io(py::module_& m);

namespace uvms::bind {

/// Any array-like input, converted to a C-contiguous float64 array (ints and lists included).
using ArrayD = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// "(3,)", "(2, 4)", "()" for a NumPy array.
inline std::string shape_str(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) {
    if (k > 0) s += ", ";
    s += std::to_string(a.shape(k));
  }
  if (a.ndim() == 1) s += ",";
  return s + ")";
}

/// "(n,)" or "(r, c)" from expected sizes; a negative size prints as the placeholder `any`.
inline std::string expected_str(Eigen::Index rows, Eigen::Index cols = -2) {
  auto one = [](Eigen::Index k) { return k < 0 ? std::string("any") : std::to_string(k); };
  if (cols == -2) return "(" + one(rows) + ",)";
  return "(" + one(rows) + ", " + one(cols) + ")";
}

[[noreturn]] inline void shape_error(const std::string& name, const std::string& expected,
                                     const py::array& a) {
  throw std::invalid_argument(name + ": must have shape " + expected + " (got shape " +
                              shape_str(a) + ")");
}

/// Whether to reject NaN/inf. Function inputs are checked; plain-data setters are not (the model
/// or validate_state() reports those with the full field path).
enum class Finite { Check, Allow };

/// 1-D array of length n (n < 0: any length) → VectorX.
inline VectorX to_vectorx(const ArrayD& a, const std::string& name, Eigen::Index n,
                          Finite finite = Finite::Check) {
  if (a.ndim() != 1 || (n >= 0 && a.shape(0) != n)) shape_error(name, expected_str(n), a);
  VectorX v = Eigen::Map<const VectorX>(a.data(), a.shape(0));
  if (finite == Finite::Check) uvms::detail::require_finite(name, v);
  return v;
}

/// 1-D array of length n (n < 0: any length) → a view of its data (no copy: `a` must outlive
/// it). For the per-step calls, where a heap copy would cost more than the check.
inline Eigen::Map<const VectorX> view_vectorx(const ArrayD& a, const char* name, Eigen::Index n,
                                              Finite finite = Finite::Check) {
  if (a.ndim() != 1 || (n >= 0 && a.shape(0) != n)) shape_error(name, expected_str(n), a);
  Eigen::Map<const VectorX> v(a.data(), a.shape(0));
  if (finite == Finite::Check) uvms::detail::require_finite(name, v);
  return v;
}

/// 1-D array of length N → fixed-size Eigen vector.
template <int N>
Eigen::Matrix<double, N, 1> to_vector(const ArrayD& a, const std::string& name,
                                      Finite finite = Finite::Check) {
  if (a.ndim() != 1 || a.shape(0) != N) shape_error(name, expected_str(N), a);
  Eigen::Matrix<double, N, 1> v = Eigen::Map<const Eigen::Matrix<double, N, 1>>(a.data());
  if (finite == Finite::Check) uvms::detail::require_finite(name, v);
  return v;
}

/// 2-D array of shape (rows, cols) (negative: any) → MatrixX (column-major copy).
inline MatrixX to_matrixx(const ArrayD& a, const std::string& name, Eigen::Index rows,
                          Eigen::Index cols, Finite finite = Finite::Check) {
  if (a.ndim() != 2 || (rows >= 0 && a.shape(0) != rows) || (cols >= 0 && a.shape(1) != cols))
    shape_error(name, expected_str(rows, cols), a);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  MatrixX M = Eigen::Map<const RowMajor>(a.data(), a.shape(0), a.shape(1));
  if (finite == Finite::Check) uvms::detail::require_finite(name, M);
  return M;
}

/// 2-D array of shape (R, C) → fixed-size Eigen matrix.
template <int R, int C>
Eigen::Matrix<double, R, C> to_matrix(const ArrayD& a, const std::string& name,
                                      Finite finite = Finite::Check) {
  if (a.ndim() != 2 || a.shape(0) != R || a.shape(1) != C) shape_error(name, expected_str(R, C), a);
  using RowMajor = Eigen::Matrix<double, R, C, (C == 1 ? Eigen::ColMajor : Eigen::RowMajor)>;
  Eigen::Matrix<double, R, C> M = Eigen::Map<const RowMajor>(a.data());
  if (finite == Finite::Check) uvms::detail::require_finite(name, M);
  return M;
}

/// A finite float argument (ints converted by pybind11).
inline double to_finite(double x, const std::string& name) {
  uvms::detail::require_finite(name, x);
  return x;
}

/// A unit quaternion [eta, eps] (4,): finite, norm within 1e-6 of 1 (the rule of validate_state).
inline Vector4 to_unit_quat(const ArrayD& a, const std::string& name) {
  const Vector4 q = to_vector<4>(a, name);
  if (std::abs(q.norm() - 1.0) > 1e-6)
    uvms::detail::fail(name, "must be a unit quaternion [eta, eps] (norm within 1e-6 of 1)",
                       uvms::detail::format_value(q));
  return q;
}

/// Largest joint count accepted where Python gives a size (State(n), Desired(n), ...): the
/// largest that parameters_by_name('paper_chain_N') reaches. Beyond it a size is a typo, and
/// the allocation would take the machine's memory instead of raising.
inline constexpr int kMaxLinks = 9999;

/// A joint count n in [0, kMaxLinks]; ValueError naming `name` otherwise.
inline int check_links(const std::string& name, long long n) {
  if (n < 0 || n > kMaxLinks)
    uvms::detail::fail(name, "must be in [0, " + std::to_string(kMaxLinks) + "]",
                       std::to_string(n));
  return static_cast<int>(n);
}

/// ValueError naming `name` when a log of rows x cols doubles would not fit in this machine's
/// physical memory (bad_alloc, or the OOM killer, otherwise).
inline void check_log_size(const std::string& name, long long rows, long long cols) {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGE_SIZE);
  const double limit = pages > 0 && page > 0 ? static_cast<double>(pages) * page : 1e12;
  const double bytes = static_cast<double>(rows) * static_cast<double>(cols) * sizeof(double);
  if (bytes > limit)
    uvms::detail::fail(name,
                       "its log would need " + uvms::detail::format_value(bytes / 1e9) +
                           " GB, more than the machine's memory (" +
                           uvms::detail::format_value(limit / 1e9) +
                           " GB); run in chunks or log less often",
                       std::to_string(rows) + " rows");
}

}  // namespace uvms::bind
