#pragma once
/// @file
/// State derivative of the floating-base chain and the fixed-step integrators (RK4 by default,
/// semi-implicit Euler as a cheap alternative). The quaternion is integrated as a 4-vector with
/// Q̇ = ½ Q ⊗ {0, ω} and projected back to unit norm at the end of every step (the RK4 drift
/// before projection is O(dt⁵) per step; afterwards |‖Q‖ − 1| is at round-off, ~1e-16).
/// stable_speed_limits() gives the largest speed of each body for which a step is stable
/// against the body's own damping (the limit of an explicit scheme on the quadratic drag).

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "uvms/dynamics/newton_euler.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Time derivative of a State.
struct StateDerivative {
  Vector3 p0_dot_W = Vector3::Zero();  ///< ṗ₀ = R₀ v₀
  Vector4 Q0_dot = Vector4::Zero();    ///< Q̇₀ = ½ Q₀ ⊗ {0, ω₀}
  Vector6 nu0_dot = Vector6::Zero();   ///< ν̇₀ (forward dynamics)
  VectorX qdot;                        ///< q̇
  VectorX qddot;                       ///< q̈ (forward dynamics)

  StateDerivative() = default;
  explicit StateDerivative(int n) : qdot(VectorX::Zero(n)), qddot(VectorX::Zero(n)) {}
};

/// ẋ = f(x, h₀, τ) by forward dynamics (ABA). O(n), no allocation.
inline void state_derivative(const ChainModel& model, ChainData& data, const State& x,
                             const Vector6& h0, const Eigen::Ref<const VectorX>& tau,
                             StateDerivative& dx) noexcept {
  forward_dynamics(model, data, x, h0, tau);
  dx.p0_dot_W.noalias() = data.T_W[0].R * x.nu0.head<3>();
  dx.Q0_dot = quat_derivative(x.Q0, x.nu0.tail<3>());
  dx.nu0_dot = data.nu0_dot;
  dx.qdot = x.qdot;
  dx.qddot = data.qddot;
}

/// out = x + h dx (no quaternion projection: used for the RK stages).
inline void add_scaled(const State& x, double h, const StateDerivative& dx, State& out) noexcept {
  out.p0_W = x.p0_W + h * dx.p0_dot_W;
  out.Q0 = x.Q0 + h * dx.Q0_dot;
  out.nu0 = x.nu0 + h * dx.nu0_dot;
  out.q = x.q + h * dx.qdot;
  out.qdot = x.qdot + h * dx.qddot;
}

/// Fixed-step integration schemes.
enum class Integrator {
  RK4,                ///< classical 4th-order Runge-Kutta (default)
  SemiImplicitEuler,  ///< velocities first, then positions with the new velocities (1st order)
};

/// Parse "rk4" / "semi_implicit_euler"; throws std::invalid_argument naming the value.
[[nodiscard]] inline Integrator integrator_from_string(const std::string& s) {
  if (s == "rk4") return Integrator::RK4;
  if (s == "semi_implicit_euler") return Integrator::SemiImplicitEuler;
  throw std::invalid_argument("integrator: must be 'rk4' or 'semi_implicit_euler' (got '" + s +
                              "')");
}

/// Preallocated buffers of one integrator instance.
struct IntegratorWorkspace {
  StateDerivative k1, k2, k3, k4;
  State stage;
  explicit IntegratorWorkspace(int n) : k1(n), k2(n), k3(n), k4(n), stage(n) {}
};

/// Advance x by one step dt with inputs held constant over the step (zero-order hold).
/// O(n), no allocation.
inline void integrate_step(const ChainModel& model, ChainData& data, IntegratorWorkspace& w,
                           Integrator scheme, double dt, const Vector6& h0,
                           const Eigen::Ref<const VectorX>& tau, State& x) noexcept {
  if (scheme == Integrator::RK4) {
    state_derivative(model, data, x, h0, tau, w.k1);
    add_scaled(x, 0.5 * dt, w.k1, w.stage);
    state_derivative(model, data, w.stage, h0, tau, w.k2);
    add_scaled(x, 0.5 * dt, w.k2, w.stage);
    state_derivative(model, data, w.stage, h0, tau, w.k3);
    add_scaled(x, dt, w.k3, w.stage);
    state_derivative(model, data, w.stage, h0, tau, w.k4);
    const double c = dt / 6.0;
    // x += dt/6 (k1 + 2 k2 + 2 k3 + k4)
    x.p0_W += c * (w.k1.p0_dot_W + 2.0 * w.k2.p0_dot_W + 2.0 * w.k3.p0_dot_W + w.k4.p0_dot_W);
    x.Q0 += c * (w.k1.Q0_dot + 2.0 * w.k2.Q0_dot + 2.0 * w.k3.Q0_dot + w.k4.Q0_dot);
    x.nu0 += c * (w.k1.nu0_dot + 2.0 * w.k2.nu0_dot + 2.0 * w.k3.nu0_dot + w.k4.nu0_dot);
    x.q += c * (w.k1.qdot + 2.0 * w.k2.qdot + 2.0 * w.k3.qdot + w.k4.qdot);
    x.qdot += c * (w.k1.qddot + 2.0 * w.k2.qddot + 2.0 * w.k3.qddot + w.k4.qddot);
  } else {
    state_derivative(model, data, x, h0, tau, w.k1);
    x.nu0 += dt * w.k1.nu0_dot;
    x.qdot += dt * w.k1.qddot;
    x.p0_W.noalias() += dt * (data.T_W[0].R * x.nu0.head<3>());
    x.Q0 = quat_multiply(x.Q0, quat_exp(dt * x.nu0.tail<3>()));
    x.q += dt * x.qdot;
  }
  // keep the quaternion unit: projection onto ‖Q‖ = 1
  x.Q0 /= x.Q0.norm();
}

/// Real-axis stability bound of a scheme: the largest |λ dt| for which its step of ẋ = λ x
/// (λ < 0) does not grow. RK4: |1 + z + z²/2 + z³/6 + z⁴/24| ≤ 1 on z ∈ [−2.78529356, 0];
/// semi-implicit Euler: its velocity update is explicit Euler, |1 + z| ≤ 1 on z ∈ [−2, 0].
[[nodiscard]] constexpr double stability_bound(Integrator scheme) noexcept {
  return scheme == Integrator::RK4 ? 2.785293563405282 : 2.0;
}

/// The largest speed of each body axis for which a step of `dt` is stable against that body's
/// own damping: row i is body i (0 the vehicle), columns the axes of its twist relative to the
/// water, ν_r = [v_r; ω] in its frame [m/s, rad/s].
///
/// Derivation: along axis k the body obeys m_k ν̇_k = −(d_k + q_k |ν_k|) ν_k + …, with m_k the
/// diagonal entry of M_RB + M_A (mass or inertia, plus added mass, about the body origin), d_k
/// the diagonal of D_lin and q_k the quadratic coefficient D_quad,k (plus the isotropic
/// drag_norm on the linear axes: its derivative along the velocity is 2 drag_norm ‖v‖).
/// Linearised about the speed |ν_k| = s, the eigenvalue is λ = −(d_k + 2 q_k s) / m_k, and the
/// step is stable while |λ| dt ≤ c = stability_bound(scheme), that is, while
///     s ≤ s_max = (c m_k / dt − d_k) / (2 q_k).
/// s_max = +inf without quadratic damping (when c m_k / dt ≥ d_k) and 0 when even the linear
/// damping alone is too stiff for dt (c m_k / dt < d_k).
///
/// A per-body, per-axis estimate: the joints couple the bodies (the arm adds mass to the
/// vehicle's axes, a link with more drag per mass lowers the chain's limit) and the off-diagonal
/// terms of M and D are left out. Above s_max a steady speed and small oscillations about it
/// are integrated wrong (a spurious oscillation); further above, the step diverges to
/// non-finite values within a few steps, which Simulator::step() detects. For one axis with
/// quadratic drag and RK4: when the steady speed of a constant force exceeds about 1.4 s_max,
/// or when a body coasting to rest starts above 1.76 s_max.
[[nodiscard]] inline MatrixX stable_speed_limits(const ChainModel& model, double dt,
                                                 Integrator scheme) {
  const double c = stability_bound(scheme);
  MatrixX limits(model.n_bodies(), 6);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const BodyModel& b = model.body(i);
    const Damping& d = b.params.damping;
    for (int k = 0; k < 6; ++k) {
      const double headroom = c * b.M(k, k) / dt - d.D_lin(k, k);
      const double q = d.D_quad[k] + (k < 3 ? d.drag_norm : 0.0);
      limits(i, k) = headroom < 0.0 ? 0.0
                     : q > 0.0      ? headroom / (2.0 * q)
                                    : std::numeric_limits<double>::infinity();
    }
  }
  return limits;
}

}  // namespace uvms
