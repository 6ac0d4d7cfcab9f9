#pragma once
/// @file
/// Transport of 6x6 spatial inertias between frames: U M Uᵀ for the composite and articulated
/// inertias of the recursions (U defined below Eq. (2)), and the shift of an inertia from a
/// point to the frame origin.

#include "uvms/spatial/skew.hpp"
#include "uvms/spatial/transform.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// out = base + U M Uᵀ for a symmetric 6x6 M of frame i+1: the same inertia seen in frame i
/// about o_i, added to `base` (which `out` may alias; `out` must not alias M).
///
/// Structured, without forming U (about half the flops of the two dense 6 × 6 products):
/// U = T(r) blockdiag(R, R) with T(r) = [I 0; S(r) I]. With M = [A B; Bᵀ C], first the rotation,
/// A' = R A Rᵀ, B' = R B Rᵀ, C' = R C Rᵀ, then the shift, with P = B' − A' S(r):
///     U M Uᵀ = | A'   P                     |
///              | Pᵀ   C' + S(r) P + (S(r) B')ᵀ |
/// (A' S = −(S A')ᵀ as A' is symmetric; S X is the cross product r × each column of X).
/// M must be symmetric: the lower-left block is not read.
inline void transported_inertia_plus(const Transform& X, const Matrix6& M, const Matrix6& base,
                                     Matrix6& out) noexcept {
  const Matrix3& R = X.R;
  const Vector3& r = X.r;
  Matrix3 tmp;
  Matrix3 A, B, C;
  tmp.noalias() = R * M.topLeftCorner<3, 3>();
  A.noalias() = tmp * R.transpose();
  tmp.noalias() = R * M.topRightCorner<3, 3>();
  B.noalias() = tmp * R.transpose();
  tmp.noalias() = R * M.bottomRightCorner<3, 3>();
  C.noalias() = tmp * R.transpose();
  const auto cross_cols = [&r](const Matrix3& Y) {
    Matrix3 Z;
    Z.col(0) = r.cross(Y.col(0));
    Z.col(1) = r.cross(Y.col(1));
    Z.col(2) = r.cross(Y.col(2));
    return Z;
  };
  const Matrix3 P = B + cross_cols(A).transpose();
  out.topLeftCorner<3, 3>() = base.topLeftCorner<3, 3>() + A;
  out.topRightCorner<3, 3>() = base.topRightCorner<3, 3>() + P;
  out.bottomLeftCorner<3, 3>() = base.bottomLeftCorner<3, 3>() + P.transpose();
  out.bottomRightCorner<3, 3>() =
      base.bottomRightCorner<3, 3>() + (C + cross_cols(P) + cross_cols(B).transpose());
}

/// out += U M Uᵀ (see transported_inertia_plus; out must not alias M).
inline void add_transported_inertia(const Transform& X, const Matrix6& M, Matrix6& out) noexcept {
  transported_inertia_plus(X, M, out, out);
}

/// U M Uᵀ (see add_transported_inertia).
[[nodiscard]] inline Matrix6 transport_inertia(const Transform& X, const Matrix6& M) noexcept {
  Matrix6 out = Matrix6::Zero();
  add_transported_inertia(X, M, out);
  return out;
}

/// Transform of a 6x6 inertia given at a point c (offset r_c from the origin, same axes) to the
/// origin: M_o = Xᵀ M_c X with X = [I −S(r_c); 0 I] the twist map o → c.
[[nodiscard]] inline Matrix6 shift_inertia(const Matrix6& M_c, const Vector3& r_c) noexcept {
  Matrix6 X = Matrix6::Identity();
  X.topRightCorner<3, 3>() = -skew(r_c);
  Matrix6 tmp;
  tmp.noalias() = M_c * X;
  Matrix6 out;
  out.noalias() = X.transpose() * tmp;
  return out;
}

}  // namespace uvms
