#pragma once
/// @file
/// The unsaturated case of the allocator of control/allocation.hpp, hand-scalarised: the
/// precomputed weighted pseudo-inverse applied to h₀, the bound check, and the achieved wrench
/// through the precomputed product B K. pinv_allocate() computes what its readable form
/// pinv_allocate_readable() computes (tests/cpp/test_detail_kernels.cpp, 1e-14); the storage is
/// padded to kMaxThrusters rows so that every product has a fixed size (unrolled, vectorised),
/// and the kernel reads only the rows a layout uses (8 of the 12 for the BlueROV2 Heavy: 9 ns
/// against 13 ns for the readable form, bench/README.md).

#include "uvms/model/thrusters.hpp"
#include "uvms/types.hpp"

namespace uvms::detail {

/// The pseudo-inverse in thruster order, kMaxThrusters × 6: zero rows for the thrusters held
/// by their health (failed, stuck) and for the unused rows beyond N.
using MatrixK = Eigen::Matrix<double, kMaxThrusters, 6>;
/// A per-thruster vector padded to kMaxThrusters entries.
using VectorK = Eigen::Matrix<double, kMaxThrusters, 1>;

/// Readable form: u = K h₀ + c; inside = lo ≤ u ≤ hi (every entry); B u = G h₀ + g with
/// G = B K, g = B c. Returns inside; `achieved` is written only when inside.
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
/// product of R rows instead of kMaxThrusters (R = 8 for the BlueROV2 Heavy), the bound check
/// fused into one pass. u's rows from R on are left as they are.
template <int R>
inline bool pinv_allocate(const MatrixK& K, const VectorK& c, const VectorK& lo, const VectorK& hi,
                          const Matrix6& G, const Vector6& g, const Vector6& h0, VectorK& u,
                          Vector6& achieved) noexcept {
  static_assert(R >= 1 && R <= kMaxThrusters, "R rows of the padded storage");
  Eigen::Matrix<double, R, 1> a = c.template head<R>();
  a.noalias() += K.template topRows<R>() * h0;
  u.template head<R>() = a;
  // NaN fails both comparisons: never inside
  if (!((a.array() >= lo.template head<R>().array()) &&
        (a.array() <= hi.template head<R>().array()))
           .all())
    return false;
  achieved = g;
  achieved.noalias() += G * h0;
  return true;
}

}  // namespace uvms::detail
