#pragma once
/// @file
/// The minimum-norm solution of the whole-system differential kinematics (7),
/// J ζ = v with J = [J_v J_m] (6 × (6 + n)), through the vehicle's columns, which are always
/// invertible, and an n × n system for the arm (the inverse kinematics' undamped step,
/// control/inverse_kinematics.hpp).
///
/// In inertial form (jacobian_world) J_v = [R₀, −[r×] R₀; 0, R₀], r = p_e − p₀, so
///     J_v⁻¹ = [R₀ᵀ, R₀ᵀ [r×]; 0, R₀ᵀ] = B P,   B = diag(R₀ᵀ, R₀ᵀ),   P = [I, [r×]; 0, I]
/// (J_v B P = [I, −[r×] + [r×]; 0, I] = I). Every solution of J ζ = v has ζ_v = J_v⁻¹ (v −
/// J_m ζ_m) = x − M ζ_m with M = J_v⁻¹ J_m (6 × n) and x = J_v⁻¹ v; the one of least norm
/// minimises ‖x − M ζ_m‖² + ‖ζ_m‖² over ζ_m:
///     ζ_m = (I_n + Mᵀ M)⁻¹ Mᵀ x,   ζ_v = x − M ζ_m,
/// which is J⁺ v = Jᵀ (J Jᵀ)⁻¹ v (J has full row rank). S = I_n + Mᵀ M is symmetric with
/// eigenvalues ≥ 1: its L D Lᵀ needs no pivoting and no damping, and its pivots are ≥ 1.
/// The CLIK's null-space form ζ = ν + J⁺ (v − J ν) with a prior ν that moves only the vehicle
/// (ζ = (ν, 0)) has x = J_v⁻¹ v − ν and ζ_v = ν + x − M ζ_m.
///
/// The kernel works with G = P J_m (column [u + r × w; w] for the joint column [u; w]) and
/// g = P v in the inertial frame: B is orthogonal, so Mᵀ M = Gᵀ G, Mᵀ x = Gᵀ (g − Bᵀ ν) and
/// ζ_v = B (g − G ζ_m); R₀ is applied once per solve, to the result.
/// whole_system_min_norm_readable() is the same in Eigen expressions; the two agree to
/// rounding (tests/cpp/test_detail_kernels.cpp).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <type_traits>

#include "uvms/detail/compiler.hpp"
#include "uvms/spatial/skew.hpp"
#include "uvms/types.hpp"

namespace uvms::detail {

/// ζ = ν + J⁺ (v − J_v ν) for J = [J_v J_m] with J_v = [R₀, −[r×] R₀; 0, R₀], by the formula
/// of the file comment in Eigen expressions (J_m: 6 × n; ν = 0 gives J⁺ v).
inline void whole_system_min_norm_readable(const Matrix3& R0, const Vector3& r, const MatrixX& Jm,
                                           const Vector6& v, const Vector6& nu, Vector6& zeta_v,
                                           VectorX& zeta_m) {
  Matrix6 Jv_inv = Matrix6::Zero();
  Jv_inv.topLeftCorner<3, 3>() = R0.transpose();
  Jv_inv.topRightCorner<3, 3>() = R0.transpose() * skew(r);
  Jv_inv.bottomRightCorner<3, 3>() = R0.transpose();
  const MatrixX M = Jv_inv * Jm;
  const Vector6 x = Jv_inv * v - nu;
  const MatrixX S = MatrixX::Identity(Jm.cols(), Jm.cols()) + M.transpose() * M;
  zeta_m = S.llt().solve(M.transpose() * x);
  zeta_v = nu + x - M * zeta_m;
}

/// The factorisation of S = I_n + Gᵀ G for n ≤ NMax joints, fixed-size storage (no allocation),
/// and its solves (file comment). Each operation is written for a compile-time n (its loops fully
/// unrolled, UVMS_UNROLL: straight-line code, the n of a model does not change) and dispatched
/// on the model's n.
template <int NMax>
class WholeSystemMinNorm {
  static_assert(NMax >= 1 && NMax <= 6, "dispatch written for n = 1..6");

 public:
  /// Factor for the vehicle's rotation R₀, r = p_e − p₀ and the n joint columns of J_W, stored
  /// column-major from `Jm` (6 numbers a column). 1 ≤ n ≤ NMax.
  void compute(const Matrix3& R0, const Vector3& r, const double* Jm, int n) noexcept {
    n_ = n;
    R0_ = R0;
    r_ = r;
    dispatch(n, [&](auto N) { compute_n<decltype(N)::value>(Jm); });
  }

  /// ζ = J⁺ v (ζ_v: the vehicle's 6, ζ_m: the n joints').
  void solve(const Vector6& v, Vector6& zeta_v, double* zeta_m) const noexcept {
    double g[6];
    apply_P(v, g);
    dispatch(n_, [&](auto N) { solve_n<decltype(N)::value>(g, g, zeta_v, zeta_m); });
  }

  /// ζ = ν + J⁺ (v − J_v ν): the null-space form with a prior ν (body-frame vehicle twist).
  void solve(const Vector6& v, const Vector6& nu, Vector6& zeta_v, double* zeta_m) const noexcept {
    double g[6], h[6];
    apply_P(v, g);
    // h = g − Bᵀ ν = g − [R₀ ν_lin; R₀ ν_ang]
    for (int k = 0; k < 3; ++k) {
      h[k] = g[k] - (R0_(k, 0) * nu[0] + R0_(k, 1) * nu[1] + R0_(k, 2) * nu[2]);
      h[3 + k] = g[3 + k] - (R0_(k, 0) * nu[3] + R0_(k, 1) * nu[4] + R0_(k, 2) * nu[5]);
    }
    dispatch(n_, [&](auto N) { solve_n<decltype(N)::value>(g, h, zeta_v, zeta_m); });
  }

  [[nodiscard]] int size() const noexcept { return n_; }

 private:
  template <int N>
  using Int = std::integral_constant<int, N>;

  /// f(Int<n>()) for the runtime n (1 ≤ n ≤ NMax).
  template <typename F>
  static void dispatch(int n, F&& f) noexcept {
    switch (n) {
      case 1:
        f(Int<1>());
        break;
      case 2:
        if constexpr (NMax >= 2) f(Int<2>());
        break;
      case 3:
        if constexpr (NMax >= 3) f(Int<3>());
        break;
      case 4:
        if constexpr (NMax >= 4) f(Int<4>());
        break;
      case 5:
        if constexpr (NMax >= 5) f(Int<5>());
        break;
      default:
        if constexpr (NMax >= 6) f(Int<6>());
        break;
    }
  }

  static double dot6(const double* a, const double* b) noexcept {
    return (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) + (a[3] * b[3] + a[4] * b[4] + a[5] * b[5]);
  }

  /// g = P v = [v_lin + r × v_ang; v_ang]
  void apply_P(const Vector6& v, double* g) const noexcept {
    g[0] = v[0] + (r_[1] * v[5] - r_[2] * v[4]);
    g[1] = v[1] + (r_[2] * v[3] - r_[0] * v[5]);
    g[2] = v[2] + (r_[0] * v[4] - r_[1] * v[3]);
    g[3] = v[3];
    g[4] = v[4];
    g[5] = v[5];
  }

  template <int N>
  void compute_n(const double* Jm) noexcept {
    const Vector3& r = r_;
    UVMS_UNROLL for (int c = 0; c < N; ++c) {  // G = P J_m: [u + r × w; w]
      const double* j = Jm + 6 * c;
      double* g = G_[c];
      g[0] = j[0] + (r[1] * j[5] - r[2] * j[4]);
      g[1] = j[1] + (r[2] * j[3] - r[0] * j[5]);
      g[2] = j[2] + (r[0] * j[4] - r[1] * j[3]);
      g[3] = j[3];
      g[4] = j[4];
      g[5] = j[5];
    }
    // S = I + Gᵀ G = L D Lᵀ (unit lower L): d_j = S_jj − Σ L_jk² d_k,
    // L_ij = (S_ij − Σ L_ik d_k L_jk) / d_j; d_j ≥ 1
    UVMS_UNROLL for (int j = 0; j < N; ++j) {
      double ld[N] = {};  // L_jk d_k
      double d = 1.0 + dot6(G_[j], G_[j]);
      UVMS_UNROLL for (int k = 0; k < j; ++k) {
        ld[k] = L_[j][k] * d_[k];
        d -= ld[k] * L_[j][k];
      }
      d_[j] = d;
      inv_d_[j] = 1.0 / d;
      UVMS_UNROLL for (int i = j + 1; i < N; ++i) {
        double s = dot6(G_[i], G_[j]);
        UVMS_UNROLL for (int k = 0; k < j; ++k) s -= L_[i][k] * ld[k];
        L_[i][j] = s * inv_d_[j];
      }
    }
  }

  /// ζ_m = S⁻¹ Gᵀ h, ζ_v = B (g − G ζ_m)
  template <int N>
  void solve_n(const double* g, const double* h, Vector6& zeta_v, double* zeta_m) const noexcept {
    double y[N] = {};
    UVMS_UNROLL for (int i = 0; i < N; ++i) {  // forward substitution on Gᵀ h
      double s = dot6(G_[i], h);
      UVMS_UNROLL for (int k = 0; k < i; ++k) s -= L_[i][k] * y[k];
      y[i] = s;
    }
    double z[N] = {};
    UVMS_UNROLL for (int i = N - 1; i >= 0; --i) {  // the diagonal and back substitution
      double s = y[i] * inv_d_[i];
      UVMS_UNROLL for (int k = i + 1; k < N; ++k) s -= L_[k][i] * z[k];
      z[i] = s;
    }
    double e[6] = {g[0], g[1], g[2], g[3], g[4], g[5]};
    UVMS_UNROLL for (int c = 0; c < N; ++c) {
      zeta_m[c] = z[c];
      UVMS_UNROLL for (int k = 0; k < 6; ++k) e[k] -= G_[c][k] * z[c];
    }
    UVMS_UNROLL for (int k = 0; k < 3; ++k) {  // B e: R₀ᵀ on both halves
      zeta_v[k] = R0_(0, k) * e[0] + R0_(1, k) * e[1] + R0_(2, k) * e[2];
      zeta_v[3 + k] = R0_(0, k) * e[3] + R0_(1, k) * e[4] + R0_(2, k) * e[5];
    }
  }

  int n_ = 0;
  Matrix3 R0_ = Matrix3::Identity();
  Vector3 r_ = Vector3::Zero();
  double G_[NMax][6] = {};     // G = P J_m, by columns
  double L_[NMax][NMax] = {};  // strictly lower part of L
  double d_[NMax] = {};
  double inv_d_[NMax] = {};
};

}  // namespace uvms::detail
