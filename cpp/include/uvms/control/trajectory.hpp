#pragma once
/// @file
/// End-effector references (paper Sec. 4): pose waypoints joined by straight lines with a
/// 5th-order polynomial time law and a constant-axis rotation, then a hold. The paper's task
/// (a 35 cm line travelled four times, 4 s each, constant orientation) is one such sequence.

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "uvms/control/reference.hpp"
#include "uvms/detail/validate.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Quintic time law s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on τ = t/T ∈ [0, 1], with zero velocity and
/// acceleration at both ends. Returns s, ds/dt, d²s/dt².
struct QuinticLaw {
  double s, s_dot, s_ddot;
};
[[nodiscard]] inline QuinticLaw quintic(double t, double T) noexcept {
  if (t <= 0.0) return {0.0, 0.0, 0.0};
  if (t >= T) return {1.0, 0.0, 0.0};
  const double u = t / T;
  const double u2 = u * u, u3 = u2 * u;
  return {u3 * (10.0 - 15.0 * u + 6.0 * u2), u2 * (30.0 - 60.0 * u + 30.0 * u2) / T,
          u * (60.0 - 180.0 * u + 120.0 * u2) / (T * T)};
}

/// Waypoints W_0..W_m reached at the ends of segments of given durations, then held.
/// Segment k: p = p_k + s (p_{k+1} − p_k); Q = Q_k ⊗ exp(s φ_k), φ_k the rotation vector of
/// Q_k⁻¹ ⊗ Q_{k+1} (body frame of W_k), s the quintic law. Evaluation allocates nothing.
class WaypointTrajectory {
 public:
  WaypointTrajectory() = default;
  WaypointTrajectory(std::vector<Pose> waypoints, std::vector<double> durations)
      : wp_(std::move(waypoints)), T_(std::move(durations)) {
    if (wp_.empty()) throw std::invalid_argument("waypoints: must hold at least one pose (got 0)");
    if (T_.size() + 1 != wp_.size())
      detail::fail("durations",
                   "must have one entry per segment (" + std::to_string(wp_.size() - 1) + ")",
                   std::to_string(T_.size()));
    t_start_.resize(T_.size() + 1, 0.0);
    phi_.resize(T_.size());
    for (std::size_t k = 0; k < wp_.size(); ++k) {
      detail::require_finite("waypoints[" + std::to_string(k) + "].p", wp_[k].p);
      detail::require_finite("waypoints[" + std::to_string(k) + "].Q", wp_[k].Q);
      if (std::abs(wp_[k].Q.norm() - 1.0) > 1e-6)
        detail::fail("waypoints[" + std::to_string(k) + "].Q", "must be a unit quaternion",
                     detail::format_value(wp_[k].Q));
      wp_[k].Q /= wp_[k].Q.norm();
    }
    for (std::size_t k = 0; k < T_.size(); ++k) {
      detail::require_positive("durations[" + std::to_string(k) + "]", T_[k]);
      t_start_[k + 1] = t_start_[k] + T_[k];
      const Vector4 dq = quat_error(wp_[k].Q, wp_[k + 1].Q);  // Q_k⁻¹ ⊗ Q_{k+1}, η ≥ 0
      const double sin_half = dq.tail<3>().norm();
      const double angle = 2.0 * std::atan2(sin_half, dq[0]);
      phi_[k] = sin_half > 1e-15 ? Vector3(dq.tail<3>() * (angle / sin_half)) : Vector3::Zero();
    }
  }

  /// The paper's task: a straight line from `start` by `displacement` and back, travelled
  /// `n_travels` times (alternating: out, back, ...) in `travel_time` each, constant orientation.
  [[nodiscard]] static WaypointTrajectory line(const Pose& start, const Vector3& displacement,
                                               int n_travels, double travel_time) {
    if (n_travels < 1) detail::fail("n_travels", "must be >= 1", std::to_string(n_travels));
    std::vector<Pose> wps{start};
    for (int k = 0; k < n_travels; ++k) {
      Pose w = start;
      if (k % 2 == 0) w.p += displacement;
      wps.push_back(w);
    }
    return WaypointTrajectory(wps, std::vector<double>(n_travels, travel_time));
  }

  /// Time at which the last waypoint is reached [s].
  [[nodiscard]] double duration() const noexcept { return t_start_.back(); }
  [[nodiscard]] const std::vector<Pose>& waypoints() const noexcept { return wp_; }

  /// The reference at time t (held at the last waypoint after duration()).
  [[nodiscard]] PoseReference evaluate(double t) const noexcept {
    PoseReference r;
    if (T_.empty() || t >= duration()) {
      r.p = wp_.back().p;
      r.Q = wp_.back().Q;
      return r;
    }
    std::size_t k = 0;
    while (k + 1 < T_.size() && t >= t_start_[k + 1]) ++k;
    const QuinticLaw law = quintic(t - t_start_[k], T_[k]);
    const Vector3 dp = wp_[k + 1].p - wp_[k].p;
    r.p = wp_[k].p + law.s * dp;
    r.v = law.s_dot * dp;
    r.a = law.s_ddot * dp;
    r.Q = quat_multiply(wp_[k].Q, quat_exp(law.s * phi_[k]));
    // constant axis: ω = R_k φ ṡ, ω̇ = R_k φ s̈ (inertial)
    const Vector3 axis_W = quat_to_rotation(wp_[k].Q) * phi_[k];
    r.omega = law.s_dot * axis_W;
    r.omega_dot = law.s_ddot * axis_W;
    return r;
  }

 private:
  std::vector<Pose> wp_;
  std::vector<double> T_;
  std::vector<double> t_start_;
  std::vector<Vector3> phi_;
};

}  // namespace uvms
