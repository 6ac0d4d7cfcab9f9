#pragma once
/// @file
/// The skew-symmetric operator S(·) of the paper (Sec. 2): S(a) b = a × b.

#include "uvms/types.hpp"

namespace uvms {

/// Skew-symmetric matrix S(a) such that S(a) b = a × b (paper Sec. 2).
[[nodiscard]] inline Matrix3 skew(const Vector3& a) noexcept {
  Matrix3 S;
  S << 0.0, -a.z(), a.y(),  //
      a.z(), 0.0, -a.x(),   //
      -a.y(), a.x(), 0.0;
  return S;
}

/// Inverse of skew(): the vector a of a skew-symmetric matrix S(a) (its skew part if not exact).
[[nodiscard]] inline Vector3 unskew(const Matrix3& S) noexcept {
  return 0.5 * Vector3(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
}

}  // namespace uvms
