/// @file
/// Bindings of cpp/include/uvms/dynamics/: kinematics, the twist recursion (2), the Jacobian of
/// Eq. (7), Newton-Euler inverse dynamics (1)-(5), the mass matrix (CRBA) and forward dynamics
/// (ABA). Each function takes a ChainModel and a State, validates every input first (ValueError
/// naming the argument), evaluates in its own ChainData workspace and returns copies.

#include <utility>

#include "bind_util.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/dynamics/newton_euler.hpp"
#include "uvms/model/chain.hpp"

using uvms::bind::ArrayD;
using uvms::bind::to_vector;
using uvms::bind::to_vectorx;

namespace {

using namespace uvms;

/// (n+1) × 6 per-body quantities, one row per body, C-contiguous in NumPy.
using BodyRows = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

/// A workspace for `model` after checking `state` against it.
ChainData checked_data(const ChainModel& model, const State& state) {
  validate_state(model, state);
  return ChainData(model);
}

BodyRows stack_rows(const std::vector<Vector6>& v) {
  BodyRows out(static_cast<Eigen::Index>(v.size()), 6);
  for (std::size_t i = 0; i < v.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return out;
}

}  // namespace

void bind_dynamics(py::module_& m) {
  using namespace uvms;

  // --- kinematics.hpp --------------------------------------------------------------------------
  m.def(
      "twist_transport_matrix",
      [](const Transform& X) {
        detail::require_finite("X.R", X.R);
        detail::require_finite("X.r", X.r);
        return twist_transport_matrix(X);
      },
      py::arg("X"),
      "Twist transport U^T of Eq. (2) (6, 6) for X = frame b in frame a: twists a -> b.");
  m.def(
      "forward_kinematics",
      [](const ChainModel& model, const State& state) {
        ChainData data = checked_data(model, state);
        forward_kinematics(model, data, state.p0_W, state.Q0, state.q);
        const auto nf = static_cast<py::ssize_t>(model.n_links() + 2);
        py::array_t<double> T({nf, py::ssize_t{4}, py::ssize_t{4}});
        auto t = T.mutable_unchecked<3>();
        for (py::ssize_t i = 0; i < nf; ++i) {
          const Eigen::Matrix4d Ti = data.T_W[static_cast<std::size_t>(i)].matrix();
          for (py::ssize_t r = 0; r < 4; ++r)
            for (py::ssize_t c = 0; c < 4; ++c) t(i, r, c) = Ti(r, c);
        }
        return T;
      },
      py::arg("model"), py::arg("state"),
      "Poses of frames 0..n+1 (vehicle, links, end effector) in the inertial frame as 4x4 "
      "homogeneous transforms, shape (n+2, 4, 4) [m].");
  m.def(
      "body_twists",
      [](const ChainModel& model, const State& state) {
        ChainData data = checked_data(model, state);
        forward_kinematics(model, data, state.p0_W, state.Q0, state.q);
        forward_velocity(model, data, state.nu0, state.qdot);
        return stack_rows(data.nu);
      },
      py::arg("model"), py::arg("state"),
      "Body twists nu_i^i = [v; w] (each in its own frame) of bodies 0..n by the recursion of "
      "Eq. (2), shape (n+1, 6) [m/s, rad/s].");
  m.def(
      "end_effector_twist",
      [](const ChainModel& model, const State& state) {
        ChainData data = checked_data(model, state);
        forward_kinematics(model, data, state.p0_W, state.Q0, state.q);
        forward_velocity(model, data, state.nu0, state.qdot);
        return end_effector_twist(model, data);
      },
      py::arg("model"), py::arg("state"),
      "End-effector twist nu_e^e in the end-effector frame (6,) [m/s, rad/s], Eqs. (2), (7).");
  m.def(
      "jacobian",
      [](const ChainModel& model, const State& state) -> MatrixX {
        ChainData data = checked_data(model, state);
        forward_kinematics(model, data, state.p0_W, state.Q0, state.q);
        return jacobian(model, data);
      },
      py::arg("model"), py::arg("state"),
      "System Jacobian J of Eq. (7), body form: nu_e^e = J zeta, zeta = [nu_0^0; qdot] (6); "
      "shape (6, 6+n).");
  m.def(
      "jacobian_world",
      [](const ChainModel& model, const State& state) -> MatrixX {
        ChainData data = checked_data(model, state);
        forward_kinematics(model, data, state.p0_W, state.Q0, state.q);
        MatrixX J_W(6, model.nv());
        jacobian_world(model, data, J_W);
        return J_W;
      },
      py::arg("model"), py::arg("state"),
      "Jacobian of Eq. (7) in inertial form: [p_e_dot; w_e] (inertial) = J_W zeta; shape "
      "(6, 6+n).");

  // --- newton_euler.hpp ------------------------------------------------------------------------
  m.def(
      "inverse_dynamics",
      [](const ChainModel& model, const State& state, const ArrayD& nu0_dot,
         const ArrayD& qddot) -> VectorX {
        ChainData data = checked_data(model, state);
        const Vector6 a0 = to_vector<6>(nu0_dot, "nu0_dot");
        const VectorX qdd = to_vectorx(qddot, "qddot", model.n_links());
        return inverse_dynamics(model, data, state, a0, qdd);
      },
      py::arg("model"), py::arg("state"), py::arg("nu0_dot"), py::arg("qddot"),
      "Inverse dynamics by Newton-Euler, Eqs. (1)-(5), (8).\n\n"
      "Parameters\n----------\nmodel : ChainModel\nstate : State\n"
      "nu0_dot : (6,) vehicle body acceleration [m/s^2, rad/s^2]\n"
      "qddot : (n,) joint accelerations [rad/s^2 or m/s^2]\n\n"
      "Returns\n-------\n(6+n,) generalized force h = [h_0^0; tau] [N, N m; N m or N], with "
      "hydrodynamics, restoring forces and joint friction.");
  m.def(
      "mass_matrix",
      [](const ChainModel& model, const State& state) -> MatrixX {
        ChainData data = checked_data(model, state);
        return mass_matrix(model, data, state);
      },
      py::arg("model"), py::arg("state"),
      "Mass matrix H(q) in zeta coordinates (6), added mass included, by composite inertias; "
      "shape (6+n, 6+n).");
  m.def(
      "forward_dynamics",
      [](const ChainModel& model, const State& state, const ArrayD& h0, const ArrayD& tau) {
        ChainData data = checked_data(model, state);
        const Vector6 h0v = to_vector<6>(h0, "h0");
        const VectorX tauv = to_vectorx(tau, "tau", model.n_links());
        forward_dynamics(model, data, state, h0v, tauv);
        return py::make_tuple(Vector6(data.nu0_dot), VectorX(data.qddot));
      },
      py::arg("model"), py::arg("state"), py::arg("h0"), py::arg("tau"),
      "Forward dynamics by the articulated-body algorithm (Eq. (3) for every body).\n\n"
      "Parameters\n----------\nmodel : ChainModel\nstate : State\n"
      "h0 : (6,) vehicle generalized force, body frame [N, N m]\n"
      "tau : (n,) joint torques [N m or N]\n\n"
      "Returns\n-------\n(nu0_dot (6,), qddot (n,)): vehicle body acceleration and joint "
      "accelerations.");
  m.def(
      "kinetic_energy",
      [](const ChainModel& model, const State& state) {
        ChainData data = checked_data(model, state);
        update_state_terms(model, data, state);
        return kinetic_energy(model, data);
      },
      py::arg("model"), py::arg("state"),
      "Kinetic energy of the bodies and their added fluid, sum 1/2 nu^T M_RB nu + "
      "1/2 nu_r^T M_A nu_r [J].");
  m.def(
      "body_bias",
      [](const ChainModel& model, const State& state) {
        ChainData data = checked_data(model, state);
        update_state_terms(model, data, state);
        return stack_rows(data.bias);
      },
      py::arg("model"), py::arg("state"),
      "Per-body bias wrenches b_i(nu_i, R_i) of Eq. (3) (everything but M_i nu_dot_i), body "
      "frames, shape (n+1, 6) [N, N m].");
}
