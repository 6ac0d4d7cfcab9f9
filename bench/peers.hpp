#pragma once
/// @file
/// The peers' models built from uvms ChainParameters (the dry, rigid-body part only: neither
/// Pinocchio nor MuJoCo has the paper's hydrodynamics), and the state conversions.
///
/// Frames. uvms frame i = frame i-1 ∘ A_i(q_i), A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i), with the
/// mount in front of A_1. Since Rz(θ + q) = Rz(q) Rz(θ) and Tz(q) commutes with Rz(θ),
/// A_i(q) = M_i(q) T_i with the joint motion M_i = Rz(q) (revolute) or Tz(q) (prismatic) and the
/// constant DH tail T_i = A_i(0). The peers' joint frame J_i is uvms frame i-1 moved by M_i, so
///  - J_i sits in J_{i-1} at T_{i-1} (at the mount, in the vehicle frame, for i = 1),
///  - link i's inertia, given in uvms frame i = J_i ∘ T_i, is moved to J_i by T_i.
///
/// State. uvms: p₀ (inertial), Q₀ = [η, ε], ν₀ = [v; ω] in the body frame, q, q̇.
///  - Pinocchio free flyer: q = [p₀; ε; η] (xyzw), v = [v; ω] (local frame): ν₀ itself.
///  - MuJoCo free joint: qpos = [p₀; η; ε], qvel = [R₀ v; ω] (linear velocity in the world frame,
///    angular in the body frame), so qacc_lin = R₀ (v̇ + ω × v); generalized forces
///    [R₀ f; m; τ].
/// Gravity is +g along the inertial z axis (NED, as uvms).

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>

#include "uvms/uvms.hpp"

#if UVMS_BENCH_HAVE_PINOCCHIO
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#endif

#if UVMS_BENCH_HAVE_MUJOCO
#include <mujoco/mujoco.h>
#endif

namespace uvms_bench {

/// The constant DH tail T_i = A_i(0) of joint i (see @file).
[[nodiscard]] inline uvms::Transform dh_tail(const uvms::JointParameters& j) noexcept {
  return uvms::dh_transform(j, 0.0);
}

/// Body inertia of `b` (given in its own frame) seen in frame a, with X = that frame in a:
/// mass, centre of gravity in a, inertia about the centre of gravity in a's axes.
struct InertiaIn {
  double mass;
  uvms::Vector3 com;
  uvms::Matrix3 I_com;
};

[[nodiscard]] inline InertiaIn inertia_in(const uvms::BodyParameters& b,
                                          const uvms::Transform& X) noexcept {
  return {b.mass, X.R * b.r_G + X.r, X.R * b.I_G * X.R.transpose()};
}

/// Joint i's inertia expressed in the peers' joint frame J_i.
[[nodiscard]] inline InertiaIn link_inertia_in_joint_frame(const uvms::ChainParameters& p,
                                                           int i) noexcept {
  return inertia_in(p.links[static_cast<std::size_t>(i - 1)],
                    dh_tail(p.joints[static_cast<std::size_t>(i - 1)]));
}

/// Placement of joint frame J_i in J_{i-1} (in the vehicle frame for i = 1).
[[nodiscard]] inline uvms::Transform joint_placement(const uvms::ChainParameters& p,
                                                     int i) noexcept {
  return i == 1 ? p.mount : dh_tail(p.joints[static_cast<std::size_t>(i - 2)]);
}

// ------------------------------------------------------------------------------------------------
#if UVMS_BENCH_HAVE_PINOCCHIO

[[nodiscard]] inline pinocchio::SE3 to_se3(const uvms::Transform& X) { return {X.R, X.r}; }

[[nodiscard]] inline pinocchio::Inertia to_pinocchio(const InertiaIn& I) {
  return {I.mass, I.com, I.I_com};
}

/// Pinocchio model of the rigid-body system of `p` (its water terms are ignored: pass the dry
/// parameters): free flyer for the vehicle, then one RZ / PZ joint per DH joint.
[[nodiscard]] inline pinocchio::Model build_pinocchio_model(const uvms::ChainParameters& p) {
  pinocchio::Model model;
  model.name = p.name;
  model.gravity.linear(uvms::Vector3(0.0, 0.0, p.environment.g));  // NED: gravity along +z
  model.gravity.angular().setZero();
  const uvms::Transform vehicle_frame;  // identity
  pinocchio::JointIndex parent =
      model.addJoint(0, pinocchio::JointModelFreeFlyer(), pinocchio::SE3::Identity(), "vehicle");
  model.appendBodyToJoint(parent, to_pinocchio(inertia_in(p.vehicle, vehicle_frame)),
                          pinocchio::SE3::Identity());
  const int n = static_cast<int>(p.joints.size());
  for (int i = 1; i <= n; ++i) {
    const auto& j = p.joints[static_cast<std::size_t>(i - 1)];
    const pinocchio::SE3 placement = to_se3(joint_placement(p, i));
    const std::string name = "joint" + std::to_string(i);
    const pinocchio::JointIndex id =
        j.type == uvms::JointType::Revolute
            ? model.addJoint(parent, pinocchio::JointModelRZ(), placement, name)
            : model.addJoint(parent, pinocchio::JointModelPZ(), placement, name);
    model.appendBodyToJoint(id, to_pinocchio(link_inertia_in_joint_frame(p, i)),
                            pinocchio::SE3::Identity());
    parent = id;
  }
  return model;
}

/// Pinocchio configuration and velocity of a uvms state.
inline void to_pinocchio_state(const uvms::State& x, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  const auto n = x.q.size();
  q.resize(7 + n);
  v.resize(6 + n);
  q.head<3>() = x.p0_W;
  q.segment<3>(3) = x.Q0.tail<3>();  // ε
  q[6] = x.Q0[0];                    // η
  q.tail(n) = x.q;
  v.head<6>() = x.nu0;
  v.tail(n) = x.qdot;
}

#endif  // UVMS_BENCH_HAVE_PINOCCHIO

// ------------------------------------------------------------------------------------------------
// MJCF is plain text: built without MuJoCo too (run.py's Python fallback loads these strings).

namespace detail {
inline std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
inline std::string fmt3(const uvms::Vector3& v) {
  return fmt(v[0]) + " " + fmt(v[1]) + " " + fmt(v[2]);
}
inline std::string pose_attributes(const uvms::Transform& X) {
  const uvms::Vector4 Q = uvms::rotation_to_quat(X.R);  // [η, ε]: MuJoCo's order too
  return "pos=\"" + fmt3(X.r) + "\" quat=\"" + fmt(Q[0]) + " " + fmt(Q[1]) + " " + fmt(Q[2]) + " " +
         fmt(Q[3]) + "\"";
}
inline std::string inertial_element(const InertiaIn& I) {
  const uvms::Matrix3& J = I.I_com;
  return "<inertial pos=\"" + fmt3(I.com) + "\" mass=\"" + fmt(I.mass) + "\" fullinertia=\"" +
         fmt(J(0, 0)) + " " + fmt(J(1, 1)) + " " + fmt(J(2, 2)) + " " + fmt(J(0, 1)) + " " +
         fmt(J(0, 2)) + " " + fmt(J(1, 2)) + "\"/>";
}
}  // namespace detail

/// MJCF of the rigid-body system of `p` (pass the dry parameters): a free-joint vehicle body and
/// nested link bodies with hinge (slide) joints about (along) their z axis, inertias from
/// <inertial> only (no geoms, so the collision and contact phases are empty); RK4 at 1 kHz.
/// With `fluid`, MuJoCo's inertia-box fluid model is on (density 1000, viscosity 0.0009): drag
/// only, no added mass and no buoyancy, so *not* the uvms wet model, just its cost analogue.
[[nodiscard]] inline std::string build_mjcf(const uvms::ChainParameters& p, bool fluid) {
  std::ostringstream s;
  s << "<mujoco model=\"" << p.name << (fluid ? "_fluid" : "") << "\">\n"
    << "  <compiler angle=\"radian\"/>\n"
    << "  <option timestep=\"0.001\" integrator=\"RK4\" gravity=\"0 0 "
    << detail::fmt(p.environment.g) << "\"";
  if (fluid) s << " density=\"1000\" viscosity=\"0.0009\"";
  s << "/>\n  <worldbody>\n    <body name=\"vehicle\">\n      <freejoint name=\"vehicle\"/>\n"
    << "      " << detail::inertial_element(inertia_in(p.vehicle, uvms::Transform{})) << "\n";
  const int n = static_cast<int>(p.joints.size());
  std::string indent = "      ";
  for (int i = 1; i <= n; ++i) {
    const auto& j = p.joints[static_cast<std::size_t>(i - 1)];
    s << indent << "<body name=\"link" << i << "\" "
      << detail::pose_attributes(joint_placement(p, i)) << ">\n";
    indent += "  ";
    s << indent << "<joint name=\"joint" << i << "\" type=\""
      << (j.type == uvms::JointType::Revolute ? "hinge" : "slide") << "\" axis=\"0 0 1\"/>\n"
      << indent << detail::inertial_element(link_inertia_in_joint_frame(p, i)) << "\n";
  }
  for (int i = n; i >= 1; --i) {
    indent.resize(indent.size() - 2);
    s << indent << "</body>\n";
  }
  s << "    </body>\n  </worldbody>\n</mujoco>\n";
  return s.str();
}

#if UVMS_BENCH_HAVE_MUJOCO

/// Compile an MJCF string (through an in-memory VFS). Throws with MuJoCo's message on failure.
[[nodiscard]] inline mjModel* load_mujoco_model(const std::string& xml) {
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  if (mj_addBufferVFS(&vfs, "uvms.xml", xml.data(), static_cast<int>(xml.size())) != 0) {
    mj_deleteVFS(&vfs);
    throw std::runtime_error("mj_addBufferVFS failed");
  }
  char error[1024] = "";
  mjModel* m = mj_loadXML("uvms.xml", &vfs, error, sizeof error);
  mj_deleteVFS(&vfs);
  if (m == nullptr) throw std::runtime_error(std::string("mj_loadXML: ") + error);
  return m;
}

/// MuJoCo qpos and qvel of a uvms state (arrays of m->nq and m->nv).
inline void to_mujoco_state(const uvms::State& x, mjtNum* qpos, mjtNum* qvel) {
  const auto n = x.q.size();
  const uvms::Matrix3 R = uvms::quat_to_rotation(x.Q0);
  const uvms::Vector3 v_W = R * x.nu0.head<3>();
  for (int k = 0; k < 3; ++k) {
    qpos[k] = x.p0_W[k];
    qvel[k] = v_W[k];
    qvel[3 + k] = x.nu0[3 + k];
  }
  for (int k = 0; k < 4; ++k) qpos[3 + k] = x.Q0[k];
  for (Eigen::Index k = 0; k < n; ++k) {
    qpos[7 + k] = x.q[k];
    qvel[6 + k] = x.qdot[k];
  }
}

/// MuJoCo qacc of uvms accelerations (ν̇₀, q̈) in the state x.
inline void to_mujoco_acceleration(const uvms::State& x, const uvms::Vector6& nu0_dot,
                                   const uvms::VectorX& qddot, mjtNum* qacc) {
  const uvms::Matrix3 R = uvms::quat_to_rotation(x.Q0);
  const uvms::Vector3 a_W =
      R * (nu0_dot.head<3>() + x.nu0.tail<3>().cross(x.nu0.head<3>()));  // d/dt (R v)
  for (int k = 0; k < 3; ++k) {
    qacc[k] = a_W[k];
    qacc[3 + k] = nu0_dot[3 + k];
  }
  for (Eigen::Index k = 0; k < qddot.size(); ++k) qacc[6 + k] = qddot[k];
}

/// uvms generalized force [h₀ (body frame); τ] of MuJoCo's [f (world); m (body); τ].
[[nodiscard]] inline uvms::VectorX from_mujoco_force(const uvms::State& x, const mjtNum* qfrc,
                                                     int nv) {
  const uvms::Matrix3 R = uvms::quat_to_rotation(x.Q0);
  uvms::VectorX h(nv);
  for (int k = 0; k < nv; ++k) h[k] = qfrc[k];
  h.head<3>() = (R.transpose() * h.head<3>()).eval();
  return h;
}

#endif  // UVMS_BENCH_HAVE_MUJOCO

}  // namespace uvms_bench
