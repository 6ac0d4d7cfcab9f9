#pragma once
/// @file
/// Control allocation: the vehicle's generalized force h₀ of Eq. (18) distributed to the
/// thrusters of model/thrusters.hpp, within their limits, every control period:
///
///     minimise  ‖W_v (B u − h₀)‖² + ε ‖W_u (u − u_p)‖²   subject to  u_min ≤ u ≤ u_max
///
/// (the weighted least squares of Härkegård, "Efficient active set algorithms for solving
/// constrained least squares problems in aircraft control allocation", CDC 2002, identical to
/// the slack formulation of Johansen & Fossen, "Control allocation — a survey", Automatica 49,
/// 2013). W_v (diagonal) sets the priority of the degrees of freedom, by default attitude
/// before translation; ε > 0 and W_u > 0 make the solution unique (the stacked matrix
/// A = [W_v B; √ε W_u] has full column rank).
///
/// Solved by a primal active-set method (Björck, Numerical Methods for Least Squares Problems,
/// SIAM 1996, §5.2), warm-started from the previous period's working set and iterate: each
/// iteration finds the minimum on the free thrusters with the others held, then either steps to
/// the first bound met (adding it to the working set) or, at the subspace minimum, frees the
/// thruster whose multiplier has the wrong sign. allocate() runs the iterations in a fixed-size
/// kernel on the precomputed H⁻¹ (detail/allocation_kernels.hpp: an updated Cholesky factor of
/// its working-set block, or, with at most three thrusters free, the free block of H);
/// allocate_reference(), its readable form, solves each subspace
/// minimum by a Householder QR of the free columns. Every iterate is feasible, so a call that
/// stops at the iteration cap (a fixed budget per control period, as in real-time QP practice)
/// still returns thrusts within the limits, reports converged = false, and the next period
/// continues from its working set. An unsaturated demand takes the precomputed weighted
/// pseudo-inverse (no iteration). All storage is fixed-size (kMaxThrusters): the allocate()
/// step allocates nothing, throws nothing, prints nothing.
///
/// Thruster health (model/thrusters.hpp) enters as bounds (failed [0, 0], stuck [s, s]) and
/// columns (degraded η B_i); a change rebuilds the pseudo-inverse and, through
/// analyse_layout(), the rank and the capacity per degree of freedom, outside the step.

#include <Eigen/Core>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "uvms/detail/allocation_kernels.hpp"
#include "uvms/detail/validate.hpp"
#include "uvms/fields.hpp"
#include "uvms/model/thrusters.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Rows of the stacked least-squares matrix A = [W_v B; √ε W_u]: 6 + N.
inline constexpr int kMaxAllocationRows = 6 + kMaxThrusters;

/// The default iteration cap: one active-set iteration per call, the budget of a control
/// period. Measured on the BlueROV2 Heavy (8 thrusters, bench/bench_allocation.cpp): a call
/// stopped at one iteration, cold on the hardest demands, takes about 0.4 control steps at the
/// median and 0.7-1.1 at the 99th percentile; warm-started, the closed loops of the fault table
/// and of the BlueROV2 + Alpha 5 scenario reach the optimum again in the next period and their
/// errors do not change (README, "Thrusters and allocation"). An analysis that needs the optimum
/// of every call sets max_iterations (e.g. 50).
inline constexpr int kDefaultAllocatorIterations = 1;

/// Options of the allocator.
struct AllocatorConfig {
  /// W_v: the weight of each degree of freedom of h₀ ([force; moment]); by default attitude
  /// (moments) before translation (forces).
  Vector6 dof_weights = (Vector6() << 1.0, 1.0, 1.0, 10.0, 10.0, 10.0).finished();
  /// ε > 0. Its cost: an unsaturated h₀ is met to about 3 ε relative (the Tikhonov bias);
  /// its benefit: the thrusts are determined to about κ(A)² 1e-16 ‖h₀ − B u‖ / ε.
  double regularization = 1e-5;
  VectorX thrust_weights;    ///< W_u diagonal (N entries > 0; empty = ones)
  VectorX preferred_thrust;  ///< u_p (N entries; empty = zeros) [N]
  int max_iterations = 0;    ///< active-set iteration cap (≤ 0: kDefaultAllocatorIterations)
  bool warm_start = true;    ///< start from the previous period's working set
  /// A degree of freedom k is reported limited when the limits cost it more than
  /// limit_tolerance (1 + |h₀_k|): |(h₀ − B u)_k − (h₀ − B u_pinv)_k|, u_pinv the unconstrained
  /// optimum (so the ε-regularisation's own residual never counts).
  double limit_tolerance = 1e-6;

  void validate(int n) const {
    using detail::fail;
    using detail::format_value;
    detail::require_finite("dof_weights", dof_weights);
    if ((dof_weights.array() <= 0.0).any())
      fail("dof_weights", "entries must be > 0", format_value(dof_weights.transpose()));
    detail::require_positive("regularization", regularization);
    if (thrust_weights.size() != 0) {
      if (thrust_weights.size() != n)
        fail("thrust_weights", "must have one entry per thruster (" + std::to_string(n) + ")",
             std::to_string(thrust_weights.size()));
      detail::require_finite("thrust_weights", thrust_weights);
      if ((thrust_weights.array() <= 0.0).any())
        fail("thrust_weights", "entries must be > 0", format_value(thrust_weights.transpose()));
    }
    if (preferred_thrust.size() != 0) {
      if (preferred_thrust.size() != n)
        fail("preferred_thrust", "must have one entry per thruster (" + std::to_string(n) + ")",
             std::to_string(preferred_thrust.size()));
      detail::require_finite("preferred_thrust", preferred_thrust);
    }
    detail::require_positive("limit_tolerance", limit_tolerance);
  }
};

/// The fields of an AllocatorConfig (uvms/fields.hpp); the sizes N are checked by validate().
constexpr auto fields(Tag<AllocatorConfig>) {
  using A = AllocatorConfig;
  return std::make_tuple(
      field("dof_weights", &A::dof_weights, "W_v diagonal [force; moment]").optional(),
      field("regularization", &A::regularization, "eps > 0").optional(),
      field("thrust_weights", &A::thrust_weights, "W_u diagonal (N entries > 0; empty = ones)")
          .optional(),
      field("preferred_thrust", &A::preferred_thrust, "u_p [N] (N entries; empty = zeros)")
          .optional(),
      field("max_iterations", &A::max_iterations, "active-set iteration cap per call (<= 0: 1)")
          .range(0, 100000)
          .optional(),
      field("warm_start", &A::warm_start, "start from the previous period's working set")
          .optional(),
      field("limit_tolerance", &A::limit_tolerance, "relative").optional());
}

/// What one allocate() did.
struct AllocationReport {
  VectorT thrust;                         ///< u per thruster [N]
  Vector6 demand = Vector6::Zero();       ///< h₀ asked for
  Vector6 achieved = Vector6::Zero();     ///< B u (with the allocator's health)
  Vector6 unallocated = Vector6::Zero();  ///< h₀ − B u
  std::uint32_t thrusters_limited = 0;    ///< bit i: thruster i at a limit (not by health)
  std::uint8_t dofs_limited = 0;          ///< bit k: DOF k short by the limits
  int iterations = 0;                     ///< active-set iterations (0: the pseudo-inverse)
  bool converged = true;                  ///< false: stopped at the iteration cap
  [[nodiscard]] bool limited() const noexcept { return dofs_limited != 0; }
  [[nodiscard]] bool thruster_limited(int i) const noexcept {
    return ((thrusters_limited >> i) & 1u) != 0;
  }
  [[nodiscard]] bool dof_limited(int k) const noexcept { return ((dofs_limited >> k) & 1u) != 0; }
};

namespace detail {

using MatrixA =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAllocationRows, kMaxThrusters>;
using VectorA = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxAllocationRows, 1>;

/// x = argmin ‖A x − c‖ for A (m × f, full column rank) by Householder QR; A and c are
/// overwritten. Fixed-size storage, no allocation.
inline void householder_least_squares(MatrixA& A, VectorA& c, VectorT& x) noexcept {
  const Eigen::Index m = A.rows(), f = A.cols();
  for (Eigen::Index k = 0; k < f; ++k) {
    double norm2 = 0.0;
    for (Eigen::Index i = k; i < m; ++i) norm2 += A(i, k) * A(i, k);
    const double norm = std::sqrt(norm2);
    if (norm == 0.0) continue;
    const double alpha = A(k, k) > 0.0 ? -norm : norm;
    // v = a_k − α e_k (stored in column k below the diagonal), vᵀv = 2 (norm² − α a_kk)
    const double v0 = A(k, k) - alpha;
    const double vtv = norm2 - A(k, k) * A(k, k) + v0 * v0;
    A(k, k) = v0;
    for (Eigen::Index j = k + 1; j < f; ++j) {
      double s = 0.0;
      for (Eigen::Index i = k; i < m; ++i) s += A(i, k) * A(i, j);
      s *= 2.0 / vtv;
      for (Eigen::Index i = k; i < m; ++i) A(i, j) -= s * A(i, k);
    }
    double s = 0.0;
    for (Eigen::Index i = k; i < m; ++i) s += A(i, k) * c[i];
    s *= 2.0 / vtv;
    for (Eigen::Index i = k; i < m; ++i) c[i] -= s * A(i, k);
    A(k, k) = alpha;  // R's diagonal
  }
  x.resize(f);
  for (Eigen::Index k = f - 1; k >= 0; --k) {
    double s = c[k];
    for (Eigen::Index j = k + 1; j < f; ++j) s -= A(k, j) * x[j];
    x[k] = s / A(k, k);
  }
}

}  // namespace detail

/// The box-constrained weighted least-squares allocator (see the file comment).
class Allocator {
 public:
  Allocator() = default;
  /// Validates the layout and the options (std::invalid_argument naming the field); all
  /// thrusters healthy.
  explicit Allocator(const ThrusterLayout& layout, const AllocatorConfig& config = {})
      : layout_(layout), cfg_(config) {
    layout_.validate();
    if (layout_.ideal()) detail::fail("layout", "has no thrusters to allocate to", "'ideal'");
    n_ = layout_.size();
    cfg_.validate(n_);
    if (cfg_.thrust_weights.size() == 0) cfg_.thrust_weights = VectorX::Ones(n_);
    if (cfg_.preferred_thrust.size() == 0) cfg_.preferred_thrust = VectorX::Zero(n_);
    max_iter_ = cfg_.max_iterations > 0 ? cfg_.max_iterations : kDefaultAllocatorIterations;
    set_health(ThrusterHealthMask(n_));
  }

  [[nodiscard]] const ThrusterLayout& layout() const noexcept { return layout_; }
  [[nodiscard]] const AllocatorConfig& config() const noexcept { return cfg_; }
  [[nodiscard]] int size() const noexcept { return n_; }
  [[nodiscard]] int max_iterations() const noexcept { return max_iter_; }
  /// B with the allocator's health (degraded columns scaled by η).
  [[nodiscard]] const Matrix6T& allocation_matrix() const noexcept { return B_; }
  [[nodiscard]] const VectorT& lower() const noexcept { return lo_; }
  [[nodiscard]] const VectorT& upper() const noexcept { return hi_; }
  [[nodiscard]] const ThrusterHealthMask& health() const noexcept { return health_; }
  [[nodiscard]] const AllocationReport& report() const noexcept { return rep_; }

  /// Install a health mask (validated): bounds, columns, the stacked matrix and the
  /// pseudo-inverse of the thrusters left free are rebuilt; the warm start is dropped. Outside
  /// the step (it may throw). Re-analyse the layout with analyse_layout() for rank/capacity.
  void set_health(const ThrusterHealthMask& health) {
    apply_health(layout_, health, B_, lo_, hi_);
    health_ = health;
    rebuild();
  }

  /// Forget the previous working set (the next allocate() starts cold).
  void reset() noexcept {
    have_warm_ = false;
    last_pinv_ = false;
    factor_valid_ = false;
    status_.fill(0);
  }

  /// Allocate h₀: fills and returns report(). No allocation. The iterations run in the
  /// kernel detail::active_set_schur() (detail/allocation_kernels.hpp), which computes what
  /// allocate_reference() computes.
  const AllocationReport& allocate(const Vector6& h0) noexcept { return solve(h0, true); }

  /// The readable form of allocate(), the reference its kernel is tested against: the same
  /// start, steps and multiplier tests, each subspace minimum by a Householder QR of the free
  /// columns of A. Shares the warm start with allocate(). No allocation.
  const AllocationReport& allocate_reference(const Vector6& h0) noexcept {
    return solve(h0, false);
  }

 private:
  static constexpr std::int8_t kFree = detail::kThrusterFree, kLower = detail::kThrusterLower,
                               kUpper = detail::kThrusterUpper, kFixed = detail::kThrusterFixed;

  const AllocationReport& solve(const Vector6& h0, bool kernel) noexcept {
    rep_.demand = h0;
    // the unconstrained optimum: the precomputed pseudo-inverse, u = K h₀ + c, and beside it
    // B u = G h₀ + g (G = B K, g = B c precomputed), written to the report whatever the verdict
    const bool inside = n_ <= 8 ? detail::pinv_allocate<8>(K_, c_, lo_pad_, hi_pad_, G_, g_, h0,
                                                           u_pad_, rep_.achieved)
                                : detail::pinv_allocate<kMaxThrusters>(
                                      K_, c_, lo_pad_, hi_pad_, G_, g_, h0, u_pad_, rep_.achieved);
    if (inside) {
      // the working set of the next call, if warm: status_pinv_ (see below); rep_.thrust has n_
      // entries (rebuild()), copied at a fixed size for 8
      if (n_ == 8)
        rep_.thrust.head<8>() = u_pad_.head<8>();
      else
        rep_.thrust = u_pad_.head(n_);
      for (int k = 0; k < 6; ++k) rep_.unallocated[k] = h0[k] - rep_.achieved[k];
      rep_.thrusters_limited = 0;
      rep_.dofs_limited = 0;
      rep_.iterations = 0;
      rep_.converged = true;
      have_warm_ = true;
      last_pinv_ = true;
      return rep_;
    }
    if (last_pinv_) {  // every thruster free but the held ones: an empty working set
      status_ = status_pinv_;
      factor_.w = 0;
      factor_valid_ = true;
    }
    last_pinv_ = false;
    if (kernel) return n_ <= 8 ? solve_kernel<8>(h0) : solve_kernel<kMaxThrusters>(h0);
    return solve_reference(h0);
  }

  /// allocate_reference() past the pseudo-inverse (u_pad_ its thrust).
  const AllocationReport& solve_reference(const Vector6& h0) noexcept {
    factor_valid_ = false;  // the reference moves status_ without the factor
    u_ = u_pad_.head(n_);
    build_rhs(h0);
    r_pinv_.noalias() = B_ * u_;
    r_pinv_ = h0 - r_pinv_;
    // starting point: the previous working set (warm) or the clipped pseudo-inverse (cold)
    if (!(cfg_.warm_start && have_warm_)) start_status(u_.data(), lo_.data(), hi_.data(), n_);
    for (int i = 0; i < n_; ++i) {
      if (status_[i] == kLower) u_[i] = lo_[i];
      if (status_[i] == kUpper) u_[i] = hi_[i];
      if (status_[i] == kFree) u_[i] = std::clamp(rep_.thrust[i], lo_[i], hi_[i]);  // previous
      if (status_[i] == kFixed) u_[i] = lo_[i];
    }
    const double gtol =
        1e-11 * (1.0 + a_scale_ * (a_scale_ * u_scale_ + b_.head(m_).cwiseAbs().maxCoeff()));
    int it = 0;
    bool converged = false;
    reference_iterations(gtol, it, converged);
    have_warm_ = true;
    finish(it, converged, true);
    return rep_;
  }

  /// allocate() past the pseudo-inverse, on the first R rows of the padded storage (n ≤ R):
  /// the same start and tolerance as allocate_reference(), the iterations in
  /// detail::active_set_schur() with the factor of the working set kept from the previous call.
  template <int R>
  const AllocationReport& solve_kernel(const Vector6& h0) noexcept {
    const int m = n_ < R ? n_ : R;
    // h₀ − B u₀, the unconstrained optimum's residual (B u₀ from pinv_allocate())
    for (int k = 0; k < 6; ++k) r_pinv_[k] = h0[k] - rep_.achieved[k];
    // starting point: the previous working set (warm) or the clipped pseudo-inverse (cold)
    if (!(cfg_.warm_start && have_warm_)) {
      start_status(u_pad_.data(), lo_pad_.data(), hi_pad_.data(), m);
      factor_valid_ = false;
    }
    for (int i = 0; i < m; ++i) {
      const std::int8_t st = status_[i];
      it_pad_[i] = st == kUpper  ? hi_pad_[i]
                   : st == kFree ? std::clamp(rep_.thrust[i], lo_pad_[i], hi_pad_[i])  // previous
                                 : lo_pad_[i];  // lower, or held by its health (lo = hi)
    }
    // the multipliers' tolerance of allocate_reference(), max |b| without forming b
    double bmax = b_up_max_;
    for (int k = 0; k < 6; ++k) bmax = std::max(bmax, std::abs(cfg_.dof_weights[k] * h0[k]));
    const double gtol = 1e-11 * (1.0 + a_scale_ * (a_scale_ * u_scale_ + bmax));
    const detail::ActiveSetResult res =
        detail::active_set_schur<R>(nf_, h0, u_pad_, lo_pad_, hi_pad_, m, max_iter_, gtol,
                                    status_.data(), factor_, factor_valid_, it_pad_);
    factor_valid_ = res.factor_valid;
    have_warm_ = true;
    if (n_ == R)  // rep_.thrust has n_ entries (rebuild()): a fixed-size copy
      rep_.thrust.template head<R>() = it_pad_.template head<R>();
    else
      rep_.thrust = it_pad_.head(n_);
    rep_.achieved.noalias() = nf_.B.template leftCols<R>() * it_pad_.template head<R>();
    std::uint32_t limited = 0;
    for (int i = 0; i < m; ++i)
      limited |= static_cast<std::uint32_t>(
                     at_limit(status_[i], it_pad_[i], lo_pad_[i], hi_pad_[i], res.converged))
                 << i;
    rep_.thrusters_limited = limited;
    std::uint8_t dofs = 0;
    for (int k = 0; k < 6; ++k) {
      rep_.unallocated[k] = h0[k] - rep_.achieved[k];
      dofs |= static_cast<std::uint8_t>(static_cast<unsigned>(dof_short(k, h0)) << k);
    }
    rep_.dofs_limited = dofs;
    rep_.iterations = res.iterations;
    rep_.converged = res.converged;
    return rep_;
  }

  /// The cold start's working set from the unconstrained optimum u (n thrusters, lo and hi
  /// their bounds): held by its health (fixed), at or beyond a bound (lower, upper), else free.
  /// Without branches: a thruster not fixed has lo < hi, so at most one of its two tests holds
  /// (neither for a NaN: free).
  void start_status(const double* u, const double* lo, const double* hi, int n) noexcept {
    static_assert(kLower == -1 && kUpper == 1 && kFree == 0, "the sum of the two tests");
    for (int i = 0; i < n; ++i) {
      const int side = static_cast<int>(u[i] >= hi[i]) - static_cast<int>(u[i] <= lo[i]);
      status_[i] = fixed_[i] ? kFixed : static_cast<std::int8_t>(side);
    }
  }

  /// The iterations of allocate_reference() (see the file comment), from u_ and status_.
  void reference_iterations(double gtol, int& it, bool& converged) noexcept {
    while (it < max_iter_) {
      ++it;
      // the minimum over the free thrusters, the others held: min ‖A_F x − (b − A_W u_W)‖
      int f = 0;
      for (int i = 0; i < n_; ++i)
        if (status_[i] == kFree) sub_idx_[f++] = i;
      if (f > 0) {
        Af_.resize(m_, f);
        rhs_ = b_;
        for (int i = 0; i < n_; ++i)
          if (status_[i] != kFree) rhs_ -= A_.col(i) * u_[i];
        for (int a = 0; a < f; ++a) Af_.col(a) = A_.col(sub_idx_[a]);
        detail::householder_least_squares(Af_, rhs_, x_);
        // step towards x; stop at the first bound met
        double alpha = 1.0;
        int block = -1;
        for (int a = 0; a < f; ++a) {
          const int i = sub_idx_[a];
          const double p = x_[a] - u_[i];
          if (x_[a] < lo_[i] && p < 0.0) {
            const double t = (lo_[i] - u_[i]) / p;
            if (t < alpha) alpha = t, block = a;
          } else if (x_[a] > hi_[i] && p > 0.0) {
            const double t = (hi_[i] - u_[i]) / p;
            if (t < alpha) alpha = t, block = a;
          }
        }
        if (block >= 0) {
          alpha = std::max(alpha, 0.0);
          for (int a = 0; a < f; ++a) {
            const int i = sub_idx_[a];
            u_[i] = std::clamp(u_[i] + alpha * (x_[a] - u_[i]), lo_[i], hi_[i]);
          }
          const int i = sub_idx_[block];
          const bool low = x_[block] < lo_[i];
          u_[i] = low ? lo_[i] : hi_[i];
          status_[i] = low ? kLower : kUpper;
          continue;
        }
        for (int a = 0; a < f; ++a) u_[sub_idx_[a]] = x_[a];
      }
      // at the subspace minimum: the multipliers of the bounds held, g = Aᵀ(A u − b)
      r_.noalias() = A_ * u_;
      r_ -= b_;
      int worst = -1;
      double worst_v = gtol;
      for (int i = 0; i < n_; ++i) {
        if (status_[i] != kLower && status_[i] != kUpper) continue;
        const double g = A_.col(i).dot(r_);
        const double v = status_[i] == kLower ? -g : g;  // > 0: moving inward lowers the cost
        if (v > worst_v) worst_v = v, worst = i;
      }
      if (worst < 0) {
        converged = true;
        // one step of iterative refinement on the final working set: the correction
        // d = argmin ‖A_F d − (b − A u)‖ (a QR's solution carries a κ(A)² ‖r‖ term, about
        // 1e-10 relative on saturated demands; the step takes it to about 1e-14)
        int nf = 0;
        for (int i = 0; i < n_; ++i)
          if (status_[i] == kFree) sub_idx_[nf++] = i;
        if (nf > 0) {
          Af_.resize(m_, nf);
          for (int a = 0; a < nf; ++a) Af_.col(a) = A_.col(sub_idx_[a]);
          rhs_ = -r_;
          detail::householder_least_squares(Af_, rhs_, x_);
          for (int a = 0; a < nf; ++a) {
            const int i = sub_idx_[a];
            u_[i] = std::clamp(u_[i] + x_[a], lo_[i], hi_[i]);
          }
        }
        break;
      }
      status_[worst] = kFree;
    }
  }

  /// Thruster i at a limit (not by health): held by the working set; a call stopped at the cap
  /// may also leave a thruster just freed from a bound still on it (its next step moves it).
  /// (Status st, thrust u, bounds lo and hi; both forms, without branches.)
  [[nodiscard]] static bool at_limit(std::int8_t st, double u, double lo, double hi,
                                     bool converged) noexcept {
    const bool held = st == kLower || st == kUpper;
    const bool on_bound = st == kFree && (u <= lo || u >= hi);
    return held || (!converged && on_bound);
  }

  /// DOF k short by the limits: the unallocated part (rep_.unallocated) differs from the
  /// unconstrained optimum's residual r_pinv_ by more than the tolerance.
  [[nodiscard]] bool dof_short(int k, const Vector6& h0) const noexcept {
    return std::abs(rep_.unallocated[k] - r_pinv_[k]) >
           cfg_.limit_tolerance * (1.0 + std::abs(h0[k]));
  }

  void build_rhs(const Vector6& h0) noexcept {
    for (int k = 0; k < 6; ++k) b_[k] = cfg_.dof_weights[k] * h0[k];
    for (int i = 0; i < n_; ++i) b_[6 + i] = sqrt_eps_ * cfg_.thrust_weights[i] * up_[i];
  }

  void finish(int iterations, bool converged, bool clipped) noexcept {
    rep_.thrust = u_;
    rep_.achieved.noalias() = B_ * u_;
    rep_.unallocated = rep_.demand - rep_.achieved;
    rep_.thrusters_limited = 0;
    for (int i = 0; i < n_; ++i)
      if (at_limit(status_[i], u_[i], lo_[i], hi_[i], converged)) rep_.thrusters_limited |= 1u << i;
    rep_.dofs_limited = 0;
    for (int k = 0; clipped && k < 6; ++k)
      if (dof_short(k, rep_.demand)) rep_.dofs_limited |= static_cast<std::uint8_t>(1u << k);
    rep_.iterations = iterations;
    rep_.converged = converged;
  }

  /// The stacked matrix, and the pseudo-inverse of the free thrusters: u_F = K h₀ + c.
  void rebuild() {
    m_ = 6 + n_;
    sqrt_eps_ = std::sqrt(cfg_.regularization);
    up_ = cfg_.preferred_thrust;
    A_.setZero(m_, n_);
    for (int k = 0; k < 6; ++k) A_.row(k) = cfg_.dof_weights[k] * B_.row(k);
    for (int i = 0; i < n_; ++i) A_(6 + i, i) = sqrt_eps_ * cfg_.thrust_weights[i];
    a_scale_ = A_.cwiseAbs().maxCoeff();
    b_up_max_ = 0.0;  // max |√ε W_u u_p|, the constant rows of b
    for (int i = 0; i < n_; ++i)
      b_up_max_ = std::max(b_up_max_, std::abs(sqrt_eps_ * cfg_.thrust_weights[i] * up_[i]));
    u_scale_ = std::max(hi_.cwiseAbs().maxCoeff(), lo_.cwiseAbs().maxCoeff());
    fixed_u_.setZero(n_);
    n_free_ = 0;
    for (int i = 0; i < n_; ++i) {
      fixed_[i] = lo_[i] == hi_[i];
      if (fixed_[i])
        fixed_u_[i] = lo_[i];
      else
        free_idx_[n_free_++] = i;
    }
    // columns of the pseudo-inverse: the free least squares for b = W_v e_k, and for the
    // constant part (u_p rows, the fixed thrusters' wrench)
    Kf_.setZero(n_free_, 6);
    c_free_.setZero(n_free_);
    if (n_free_ > 0) {
      for (int col = 0; col <= 6; ++col) {
        Af_.resize(m_, n_free_);
        for (int a = 0; a < n_free_; ++a) Af_.col(a) = A_.col(free_idx_[a]);
        rhs_.setZero(m_);
        if (col < 6) {
          rhs_[col] = cfg_.dof_weights[col];
        } else {
          for (int i = 0; i < n_; ++i) rhs_[6 + i] = sqrt_eps_ * cfg_.thrust_weights[i] * up_[i];
          for (int i = 0; i < n_; ++i)
            if (fixed_[i]) rhs_ -= A_.col(i) * fixed_u_[i];
        }
        detail::householder_least_squares(Af_, rhs_, x_);
        if (col < 6)
          Kf_.col(col) = x_;
        else
          c_free_ = x_;
      }
    }
    // P = H⁻¹ = (A_Fᵀ A_F)⁻¹ on the free thrusters (the kernel's Schur complements), from the
    // QR A_F = Q R: P = R⁻¹ R⁻ᵀ; in thruster order, padded
    nf_ = detail::NormalForm{};
    nf_.B.leftCols(n_) = B_;
    nf_.wv2 = cfg_.dof_weights.cwiseAbs2();
    for (int i = 0; i < n_; ++i) {
      nf_.ew2[i] = cfg_.regularization * cfg_.thrust_weights[i] * cfg_.thrust_weights[i];
      nf_.up[i] = up_[i];
    }
    // H = A_Fᵀ A_F = Bᵀ W_v² B + ε W_u² on the free thrusters (the kernel's free side)
    for (int a = 0; a < n_free_; ++a)
      for (int b = 0; b < n_free_; ++b)
        nf_.H(free_idx_[a], free_idx_[b]) = A_.col(free_idx_[a]).dot(A_.col(free_idx_[b]));
    if (n_free_ > 0) {
      Af_.resize(m_, n_free_);
      for (int a = 0; a < n_free_; ++a) Af_.col(a) = A_.col(free_idx_[a]);
      rhs_.setZero(m_);
      detail::householder_least_squares(Af_, rhs_, x_);  // R: Af_'s upper triangle
      using MatrixF =
          Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxThrusters, kMaxThrusters>;
      MatrixF Rinv = MatrixF::Zero(n_free_, n_free_);  // R X = I by back substitution
      for (int j = 0; j < n_free_; ++j)
        for (int k = j; k >= 0; --k) {
          double v = k == j ? 1.0 : 0.0;
          for (int l = k + 1; l <= j; ++l) v -= Af_(k, l) * Rinv(l, j);
          Rinv(k, j) = v / Af_(k, k);
        }
      const MatrixF Pf = Rinv * Rinv.transpose();
      for (int a = 0; a < n_free_; ++a)
        for (int b = 0; b < n_free_; ++b) nf_.P(free_idx_[a], free_idx_[b]) = Pf(a, b);
    }
    // the same in thruster order, padded (detail/allocation_kernels.hpp): K's rows of the
    // thrusters held are zero and c holds their thrust; G = B K, g = B c
    K_.setZero();
    c_.setZero();
    lo_pad_.setZero();
    hi_pad_.setZero();
    c_.head(n_) = fixed_u_;
    for (int a = 0; a < n_free_; ++a) {
      K_.row(free_idx_[a]) = Kf_.row(a);
      c_[free_idx_[a]] = c_free_[a];
    }
    lo_pad_.head(n_) = lo_;
    hi_pad_.head(n_) = hi_;
    G_.noalias() = B_ * K_.topRows(n_);
    g_.noalias() = B_ * c_.head(n_);
    for (int i = 0; i < n_; ++i) status_pinv_[i] = fixed_[i] ? kFixed : kFree;
    status_.fill(0);
    have_warm_ = false;
    last_pinv_ = false;
    factor_valid_ = false;
    r_.setZero(m_);
    b_.setZero(m_);
    u_ = fixed_u_;
    rep_ = AllocationReport{};
    rep_.thrust = u_;
  }

  ThrusterLayout layout_;
  AllocatorConfig cfg_;
  ThrusterHealthMask health_;
  int n_ = 0, m_ = 6, max_iter_ = 0, n_free_ = 0;
  double sqrt_eps_ = 0.0, a_scale_ = 1.0, u_scale_ = 1.0, b_up_max_ = 0.0;
  Matrix6T B_;
  Vector6 r_pinv_ = Vector6::Zero();  // h₀ − B u_pinv of the last clipped call
  VectorT lo_, hi_, up_, fixed_u_, u_, x_, c_free_;
  detail::MatrixA A_, Af_;
  Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxThrusters, 6> Kf_;  // free thrusters' rows
  detail::MatrixK K_ = detail::MatrixK::Zero();  // u = K h₀ + c, thruster order, padded
  detail::VectorK c_ = detail::VectorK::Zero(), lo_pad_ = detail::VectorK::Zero(),
                  hi_pad_ = detail::VectorK::Zero(), u_pad_ = detail::VectorK::Zero(),
                  it_pad_ = detail::VectorK::Zero();
  detail::NormalForm nf_;        // H⁻¹ of the free thrusters and the residual's pieces, padded
  Matrix6 G_ = Matrix6::Zero();  // B K
  Vector6 g_ = Vector6::Zero();  // B c
  detail::VectorA b_, rhs_, r_;
  std::array<std::int8_t, kMaxThrusters> status_{}, status_pinv_{};
  std::array<bool, kMaxThrusters> fixed_{};
  std::array<int, kMaxThrusters> free_idx_{}, sub_idx_{};
  detail::SchurFactor factor_;  // P_WW's factor, W the working set in status_
  bool factor_valid_ = false;   // factor_ factors status_'s working set
  bool have_warm_ = false;
  bool last_pinv_ = false;  // the last call took the pseudo-inverse (status_ not yet set)
  AllocationReport rep_;
};

/// Rank and capacity of a layout under a health mask (outside the hot path; allocates).
struct LayoutAnalysis {
  int rank = 0;                               ///< rank of the columns of the thrusters with a range
  Vector6 singular_values = Vector6::Zero();  ///< of those columns (descending; 0 padded)
  /// Unit wrench directions that cannot be produced (the left null space), one per column.
  Matrix6X lost_directions;
  /// Largest pure wrench along +e_k and −e_k (the other five components zero), within the
  /// limits: max s with B u = ±s e_k (stuck thrusters held; 0 if none).
  Vector6 capacity_positive = Vector6::Zero();
  Vector6 capacity_negative = Vector6::Zero();
  std::uint8_t dofs_unproducible = 0;  ///< bit k: capacity 0 both ways
  std::string message;                 ///< empty at full rank; else names the lost directions
};

/// Rank (singular values of B's columns with a nonzero range, tolerance 1e-9 σ_max), the lost
/// wrench directions named by their dominant degrees of freedom, and the capacity per degree
/// of freedom, by bisection on s with the allocator (a pure wrench s e_k is feasible iff the
/// box-constrained least squares reaches it, residual ≤ 1e-7 s; a capacity below 1e-9 of the
/// search range counts as 0). Validates.
[[nodiscard]] inline LayoutAnalysis analyse_layout(const ThrusterLayout& layout,
                                                   const ThrusterHealthMask& health) {
  if (layout.ideal()) detail::fail("layout", "has no thrusters to analyse", "'ideal'");
  Matrix6T B;
  VectorT lo, hi;
  apply_health(layout, health, B, lo, hi);
  const int n = layout.size();
  LayoutAnalysis out;
  Matrix6X Bf(6, n);
  int f = 0;
  for (int i = 0; i < n; ++i)
    if (lo[i] < hi[i]) Bf.col(f++) = B.col(i);
  Bf.conservativeResize(6, f);
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(6, std::max(f, 6));
  full.leftCols(f) = Bf;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(full, Eigen::ComputeFullU);
  out.singular_values = svd.singularValues().head<6>();
  const double smax = out.singular_values[0];
  const double tol = 1e-9 * std::max(smax, 1.0);
  for (int k = 0; k < 6; ++k)
    if (out.singular_values[k] > tol) ++out.rank;
  out.lost_directions = svd.matrixU().rightCols(6 - out.rank);
  for (int j = 0; j < out.lost_directions.cols(); ++j) {
    auto v = out.lost_directions.col(j);
    Eigen::Index kmax = 0;
    v.cwiseAbs().maxCoeff(&kmax);
    if (v[kmax] < 0.0) v = -v;
    std::string names;
    for (int k = 0; k < 6; ++k)
      if (std::abs(v[k]) > 0.1) names += (names.empty() ? "" : " + ") + std::string(dof_name(k));
    out.message += (out.message.empty() ? "" : "; ") + std::string("cannot produce ") + names +
                   " along " + detail::format_value(v.transpose());
  }
  if (out.rank < 6) out.message = "rank " + std::to_string(out.rank) + " < 6: " + out.message;
  // capacity by bisection: a tiny regularisation, the pure wrench weighted equally
  if (n > 0) {
    AllocatorConfig cfg;
    cfg.dof_weights.setOnes();
    cfg.regularization = 1e-14;
    cfg.warm_start = false;
    cfg.max_iterations = 20 * n + 20;
    Allocator alloc(layout, cfg);
    alloc.set_health(health);
    const double umax = std::max(hi.cwiseAbs().maxCoeff(), lo.cwiseAbs().maxCoeff());
    const double smax_cap = 2.0 * umax * B.cwiseAbs().sum() + 1.0;
    for (int k = 0; k < 6; ++k) {
      for (int sign : {1, -1}) {
        auto feasible = [&](double s) {
          const AllocationReport& r = alloc.allocate(Vector6::Unit(k) * (sign * s));
          return r.unallocated.norm() <= 1e-7 * std::max(s, 1e-3);
        };
        double a = 0.0, b = smax_cap;
        if (!feasible(1e-9)) {
          b = 0.0;
        } else {
          for (int it = 0; it < 80 && b - a > 1e-12 * b; ++it) {
            const double mid = 0.5 * (a + b);
            (feasible(mid) ? a : b) = mid;
          }
        }
        // below 1e-9 of the search range it is the feasibility test's own tolerance: none
        (sign > 0 ? out.capacity_positive : out.capacity_negative)[k] =
            (b == 0.0 || a < 1e-9 * smax_cap) ? 0.0 : a;
      }
      if (out.capacity_positive[k] == 0.0 && out.capacity_negative[k] == 0.0)
        out.dofs_unproducible |= static_cast<std::uint8_t>(1u << k);
    }
  }
  return out;
}

}  // namespace uvms
