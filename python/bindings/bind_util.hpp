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
/// The adaptive controller, Eqs. (10)-(18) (bind_control.cpp).
void bind_control(py::module_& m);
/// The simulator (bind_sim.cpp).
void bind_sim(py::module_& m);
/// Scenario files: load_scenario, dump_scenario (bind_io.cpp).
void bind_io(py::module_& m);
/// Thruster layouts, health, the plant's thrusters and the allocator (bind_thrusters.cpp).
void bind_thrusters(py::module_& m);

namespace uvms {
class DivergenceError;
}

namespace uvms::bind {

/// Raise uvms.DivergenceError (a RuntimeError; bind_sim.cpp) from the C++ one, with the
/// attributes step, time, quantity ("nu0[0]"), value and rows (the run's samples before the
/// divergence as a dict of arrays, None for a single step).
[[noreturn]] void raise_divergence(const DivergenceError& e, py::object rows);

/// pybind11's C-contiguous float64 array type; other array-likes (ints, lists, strided or
/// big-endian arrays) are converted to it.
using ForcecastArrayD = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Any array-like argument as a C-contiguous float64 array (ints and lists included): the
/// argument type of every binding. The same conversion as ForcecastArrayD, the same signature
/// text and the same TypeError for what cannot be converted, but an argument that already is such
/// an array is taken as it is, with no call into NumPy's conversion: pybind11's own caster for
/// ForcecastArrayD also creates an empty array for every argument it loads, about 170 ns per
/// argument, the larger part of a per-step call such as Simulator.step(h0, tau).
class ArrayD : public ForcecastArrayD {
 public:
  /// No array (null handle): only the caster's workspace, before load().
  ArrayD() : ForcecastArrayD(py::handle(), py::object::borrowed_t{}) {}
  explicit ArrayD(ForcecastArrayD&& a) : ForcecastArrayD(std::move(a)) {}
};

}  // namespace uvms::bind

namespace pybind11::detail {

/// Loads uvms::bind::ArrayD (see there).
template <>
struct type_caster<uvms::bind::ArrayD> {
  PYBIND11_TYPE_CASTER(uvms::bind::ArrayD, handle_type_name<uvms::bind::ForcecastArrayD>::name);

  bool load(handle src, bool convert) {
    if (npy_api::get().PyArray_Check_(src.ptr()) && is_native_float64(src)) {
      value = uvms::bind::ArrayD(reinterpret_borrow<uvms::bind::ForcecastArrayD>(src));
      return true;
    }
    // as pybind11's caster of array_t: check only without conversion, else NumPy's conversion
    if (!convert && !uvms::bind::ForcecastArrayD::check_(src)) return false;
    uvms::bind::ForcecastArrayD a = uvms::bind::ForcecastArrayD::ensure(src);
    if (!a) return false;
    value = uvms::bind::ArrayD(std::move(a));
    return true;
  }

  static handle cast(const uvms::bind::ArrayD& a, return_value_policy, handle) {
    return a.inc_ref();
  }

 private:
  /// A C-contiguous, aligned float64 array in the machine's byte order (`src` is an ndarray).
  static bool is_native_float64(handle src) {
    const PyArray_Proxy* a = array_proxy(src.ptr());
    constexpr int kNeed = npy_api::NPY_ARRAY_C_CONTIGUOUS_ | npy_api::NPY_ARRAY_ALIGNED_;
    if ((a->flags & kNeed) != kNeed) return false;
    const PyArrayDescr_Proxy* d = array_descriptor_proxy(a->descr);
    const std::uint16_t one = 1;
    const bool little = *reinterpret_cast<const unsigned char*>(&one) == 1;
    return d->type_num == npy_api::NPY_DOUBLE_ && d->byteorder != (little ? '>' : '<');
  }
};

}  // namespace pybind11::detail

namespace uvms::bind {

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

/// A new float64 NumPy array (v.size(),) holding a copy of `v`: one array allocation, where
/// pybind11's Eigen caster makes a second, temporary one (about 2 × the cost for a 6-vector).
/// For the values a per-step call returns.
template <typename Derived>
py::array_t<double> to_numpy(const Eigen::MatrixBase<Derived>& v) {
  static_assert(Derived::ColsAtCompileTime == 1, "to_numpy: a column vector");
  py::array_t<double> a(v.size());
  Eigen::Map<VectorX>(a.mutable_data(), v.size()) = v;
  return a;
}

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
