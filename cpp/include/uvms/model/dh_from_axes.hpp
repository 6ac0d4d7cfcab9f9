#pragma once
/// @file
/// A serial chain given by joint axes and origins (the form of a URDF file) converted exactly to
/// the engine's standard-DH frames (paper Sec. 2, A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i), joint i
/// moving about z_{i-1}), and the re-expression of a body's parameters in another frame. Pure
/// geometry: no file format here (io/urdf.hpp reads the files).
///
/// Input: joints 1..n, each with its origin (the joint frame J_i in the frame of link i-1 at
/// q = 0; link 0 is the chain's base frame B), its unit axis u_i in J_i and its type; link i's
/// frame is J_i moved by the joint (rotated by q_i about u_i, or translated by q_i along it), as
/// in URDF. A tip frame is given in link n's frame.
///
/// Construction, at q = 0 with every line in B [Craig, Introduction to Robotics, Sec. 3.4;
/// Spong, Robot Modeling and Control, Sec. 3.2]:
///  - z_{i-1} is u_i itself (same direction, never flipped), so q_i of the file is q_i of the
///    engine: no per-joint sign is needed (the engine has none);
///  - frame 0: origin at the foot of B's origin on axis 1; x_0 along B's x axis made orthogonal to
///    z_0 (B's y axis if x is within 6° of the axis); the mount (frame 0 in B) absorbs the rest;
///  - frame i (1 ≤ i < n): x_i along the common normal of axes i and i+1, from axis i to axis
///    i+1, origin where it meets axis i+1;
///      - intersecting axes (distance ≤ kDhIntersectTol): x_i = z_{i-1} × z_i / ‖·‖, a_i = 0;
///      - parallel axes (‖z_{i-1} × z_i‖ ≤ kDhParallelTol): the normal through o_{i-1}, so
///        d_i = 0 (the convention of Craig and Spong); coincident axes: x_i = x_{i-1}, a_i = 0;
///  - frame n (its z is free: there is no joint n+1): when the tip's z axis (the approach
///    direction) meets axis n at an angle, as a tool frame at a wrist centre does, z_n is the
///    tip's z, x_n = z_{n-1} × z_n / ‖·‖ (a_n = 0, α_n ∈ (0, π)) and the origin is where the two
///    meet, so the tool transform is a turn about z_n and a shift along it (Craig's tool frame
///    {T} on the wrist frame); otherwise z_n = z_{n-1}, x_n = x_{n-1}, a_n = α_n = θ_n = 0, origin
///    at the foot of the tip origin on axis n (d_n); the tool transform (tip in frame n) absorbs
///    the rest;
///  - θ_i, d_i, a_i, α_i are read off X = F_{i-1}⁻¹ F_i, and F_i is then rebuilt as
///    F_{i-1} A_i(0), so the frames are exactly those of the DH table.
/// Joint offsets: the θ_i (revolute) and d_i (prismatic) found at q = 0 are the DH offsets, so
/// q = 0 of the file is q = 0 of the engine.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "uvms/detail/validate.hpp"
#include "uvms/model/body.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/spatial/transform.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Two joint axes closer to parallel than this (‖u_i × u_{i+1}‖) are treated as parallel.
inline constexpr double kDhParallelTol = 1e-10;
/// Two joint axes closer than this [m] are treated as intersecting (a_i = 0).
inline constexpr double kDhIntersectTol = 1e-12;

/// One 1-DOF joint of an axis chain (URDF form).
struct AxisJoint {
  std::string name = "joint";
  JointType type = JointType::Revolute;
  Transform origin;                 ///< joint frame J_i in the frame of link i-1, at q = 0
  Vector3 axis = Vector3::UnitZ();  ///< unit axis u_i in J_i
};

/// The chain's joints 1..n and its tip frame (in link n's frame; in the base frame if n = 0).
struct AxisChain {
  std::vector<AxisJoint> joints;
  Transform tip;
};

/// The standard-DH description of an AxisChain.
struct DhConversion {
  Transform base_dh0;                   ///< DH frame 0 in the chain's base frame B
  std::vector<JointParameters> joints;  ///< a, α, d, θ of joints 1..n (friction 0)
  std::vector<Transform> link_in_dh;    ///< [i-1]: link i's own frame in DH frame i (constant)
  Transform tool;                       ///< tip frame in DH frame n (in frame 0 if n = 0)
};

namespace detail {

/// Rotation of the frame whose z axis is z and whose x axis is x (both unit, orthogonal).
inline Matrix3 frame_from_zx(const Vector3& z, const Vector3& x) {
  Matrix3 R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

/// The motion of a joint about/along `axis` (in its own frame) by q.
inline Transform joint_motion(const AxisJoint& j, double q) {
  Transform M;
  if (j.type == JointType::Revolute) {
    M.R = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
  } else {
    M.r = q * j.axis;
  }
  return M;
}

}  // namespace detail

/// Frames of the links of an axis chain in its base frame at joint values q (link i's frame at
/// [i-1]; the tip frame last): the direct URDF kinematics, used to check the conversion.
[[nodiscard]] inline std::vector<Transform> axis_chain_frames(const AxisChain& c,
                                                              const VectorX& q) {
  std::vector<Transform> T;
  Transform X;
  for (std::size_t i = 0; i < c.joints.size(); ++i) {
    X = X * c.joints[i].origin * detail::joint_motion(c.joints[i], q[static_cast<Eigen::Index>(i)]);
    T.push_back(X);
  }
  T.push_back(X * c.tip);
  return T;
}

/// The exact standard-DH form of `c` (see @file). Throws std::invalid_argument naming the joint
/// for a zero or non-finite axis, a non-rotation origin or a non-finite origin.
[[nodiscard]] inline DhConversion dh_from_axes(const AxisChain& c) {
  using detail::fail;
  const std::size_t n = c.joints.size();
  DhConversion out;
  // the joint axes at q = 0, in the base frame B: point p[i] and direction u[i]
  std::vector<Vector3> p(n), u(n);
  std::vector<Transform> link(n);  // link i+1's frame in B at q = 0
  Transform X;
  for (std::size_t i = 0; i < n; ++i) {
    const AxisJoint& j = c.joints[i];
    const std::string field = "joint '" + j.name + "'";
    detail::require_finite(field + " origin", j.origin.R);
    detail::require_finite(field + " origin", j.origin.r);
    if ((j.origin.R.transpose() * j.origin.R - Matrix3::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
        j.origin.R.determinant() < 0.0)
      fail(field + " origin", "must be a rotation", detail::format_value(j.origin.R));
    detail::require_finite(field + " axis", j.axis);
    if (std::abs(j.axis.norm() - 1.0) > 1e-9)
      fail(field + " axis", "must be a unit vector", detail::format_value(j.axis));
    X = X * j.origin;
    p[i] = X.r;
    u[i] = X.R * j.axis;
    link[i] = X;
  }
  const Transform tip_B = (n == 0 ? Transform{} : link[n - 1]) * c.tip;
  if (n == 0) {
    out.tool = c.tip;
    return out;
  }

  // frame 0: z along axis 1, origin at the foot of B's origin on it, x from B's x (or y)
  Transform F;
  {
    const Vector3& z = u[0];
    F.r = p[0] - p[0].dot(z) * z;
    Vector3 x = Vector3::UnitX() - z.x() * z;
    if (x.norm() < 0.1) x = Vector3::UnitY() - z.y() * z;
    F.R = detail::frame_from_zx(z, x.normalized());
  }
  out.base_dh0 = F;

  for (std::size_t i = 0; i < n; ++i) {
    const Vector3 z = F.R.col(2), o = F.r;  // axis i+1 (1-based: joint i+1 moves about it)
    Transform G;                            // the next frame, at q = 0
    if (i + 1 < n) {
      const Vector3 &un = u[i + 1], &pn = p[i + 1];
      const Vector3 cr = z.cross(un);
      const double s = cr.norm();
      Vector3 x, on;
      if (s > kDhParallelTol) {
        // closest points o + t z and pn + r un of the two lines
        const Vector3 w = o - pn;
        const double b = z.dot(un), dz = z.dot(w), du = un.dot(w), den = 1.0 - b * b;
        const double t = (b * du - dz) / den;
        const double r = du + t * b;
        const Vector3 c1 = o + t * z, c2 = pn + r * un;
        const Vector3 v = c2 - c1;
        x = v.norm() > kDhIntersectTol ? Vector3(v.normalized()) : Vector3(cr / s);
        on = c2;
      } else {
        // parallel: the common normal through o (d = 0)
        on = pn + (o - pn).dot(un) * un;
        Vector3 v = on - o;
        v -= v.dot(z) * z;
        x = v.norm() > kDhIntersectTol ? Vector3(v.normalized()) : Vector3(F.R.col(0));
      }
      x = (x - x.dot(un) * un).normalized();
      G.R = detail::frame_from_zx(un, x);
      G.r = on;
    } else {
      const Vector3 zt = tip_B.R.col(2), pt = tip_B.r;
      const Vector3 cr = z.cross(zt);
      const double s = cr.norm();
      bool meets = false;
      if (s > kDhParallelTol) {
        // closest point of axis n to the tip's z line: the two meet if their distance is ~0
        const Vector3 w = o - pt;
        const double b = z.dot(zt), t = (b * zt.dot(w) - z.dot(w)) / (1.0 - b * b);
        const Vector3 c1 = o + t * z;
        const Vector3 v = (c1 - pt) - (c1 - pt).dot(zt) * zt;  // c1 off the tip's z line
        meets = v.norm() <= kDhIntersectTol * std::max(1.0, (c1 - pt).norm());
        if (meets) {
          G.R = detail::frame_from_zx(zt, cr / s);
          G.r = c1;
        }
      }
      if (!meets) {
        // frame n-1 moved along its z to the foot of the tip origin
        G.R = F.R;
        G.r = o + (tip_B.r - o).dot(z) * z;
      }
    }
    const Transform A = F.inverse() * G;
    JointParameters jp;
    jp.type = c.joints[i].type;
    // angles in (−π, π]: atan2 gives −π for a −0 sine, the same rotation as +π
    auto angle = [](double y, double x) {
      const double t = std::atan2(y, x);
      return t <= -3.141592653589793 + 1e-15 ? t + 6.283185307179586 : t;
    };
    jp.theta = angle(A.R(1, 0), A.R(0, 0));
    jp.alpha = angle(A.R(2, 1), A.R(2, 2));
    jp.d = A.r.z();
    jp.a = std::cos(jp.theta) * A.r.x() + std::sin(jp.theta) * A.r.y();
    out.joints.push_back(jp);
    F = F * dh_transform(jp, 0.0);  // exactly the frame of the DH table
    out.link_in_dh.push_back(F.inverse() * link[i]);
  }
  out.tool = F.inverse() * tip_B;
  return out;
}

// --- a body's parameters in another frame, and rigid bodies combined --------------------------

/// A rotation that maps each axis onto ± another (within 1e-9): its signed permutation, as
/// perm[k] = the new axis of old axis k. Returns false otherwise.
inline bool signed_permutation(const Matrix3& R, int (&perm)[3]) {
  for (int k = 0; k < 3; ++k) {
    int best = -1;
    for (int j = 0; j < 3; ++j)
      if (std::abs(std::abs(R(j, k)) - 1.0) <= 1e-9) best = j;
    if (best < 0) return false;
    perm[k] = best;
  }
  return true;
}

/// Body parameters given in frame b, expressed in frame a, for X = frame b in frame a: r_G, r_B,
/// r_D as points, I_G and D_lin rotated, M_A by the congruence Φᵀ M_A Φ (kinetic energy kept;
/// Φ = Uᵀ of Eq. (2) maps a twist of frame a at o_a to frame b at o_b). The diagonal quadratic
/// damping D_quad is exact only when X.R is a signed permutation (its entries are then permuted):
/// otherwise std::invalid_argument naming `field`.
[[nodiscard]] inline BodyParameters express_body(const Transform& X, const BodyParameters& b,
                                                 const std::string& field) {
  BodyParameters o = b;
  o.r_G = X.R * b.r_G + X.r;
  o.I_G = X.R * b.I_G * X.R.transpose();
  o.r_B = X.R * b.r_B + X.r;
  const Matrix6 P = wrench_transport(X.R, X.r).transpose();
  o.M_A = P.transpose() * b.M_A * P;
  o.M_A = 0.5 * (o.M_A + o.M_A.transpose()).eval();
  Matrix6 Rb = Matrix6::Zero();
  Rb.topLeftCorner<3, 3>() = X.R;
  Rb.bottomRightCorner<3, 3>() = X.R;
  o.damping.D_lin = Rb * b.damping.D_lin * Rb.transpose();
  o.damping.r_D = X.R * b.damping.r_D + X.r;
  if (b.damping.D_quad.any()) {
    int perm[3];
    if (!signed_permutation(X.R, perm))
      detail::fail(field + " quadratic damping",
                   "is diagonal in its own axes, which are not aligned with the frame it must be "
                   "expressed in (give it as drag_norm, or align the link frame); rotation",
                   detail::format_value(X.R));
    for (int k = 0; k < 3; ++k) {
      o.damping.D_quad[perm[k]] = b.damping.D_quad[k];
      o.damping.D_quad[3 + perm[k]] = b.damping.D_quad[3 + k];
    }
  }
  return o;
}

/// Rigid bodies given in one frame combined into one (a fixed joint folded): masses and volumes
/// add, centres of gravity and of buoyancy are the weighted means, inertias about the common
/// centre of gravity by the parallel-axis theorem I = Σ I_k + m_k (‖c_k‖² I₃ − c_k c_kᵀ), added
/// masses add (each already about the common origin). Damping acts at one point per body: parts
/// with damping must share r_D (else std::invalid_argument naming `names`). Mass 0 and volume 0
/// are accepted here (a part without inertial or hydrodynamics).
[[nodiscard]] inline BodyParameters combine_bodies(const std::vector<BodyParameters>& parts,
                                                   const std::string& name,
                                                   const std::string& names) {
  BodyParameters o;
  o.name = name;
  o.mass = 0.0;
  o.volume = 0.0;
  o.r_G.setZero();
  o.r_B.setZero();
  o.I_G.setZero();
  o.M_A.setZero();
  for (const BodyParameters& b : parts) {
    o.mass += b.mass;
    o.r_G += b.mass * b.r_G;
    o.volume += b.volume;
    o.r_B += b.volume * b.r_B;
    o.M_A += b.M_A;
  }
  if (o.mass > 0.0) o.r_G /= o.mass;
  if (o.volume > 0.0) o.r_B /= o.volume;
  bool damped = false;
  for (const BodyParameters& b : parts) {
    const Vector3 c = b.r_G - o.r_G;
    o.I_G += b.I_G + b.mass * (c.squaredNorm() * Matrix3::Identity() - c * c.transpose());
    const Damping& d = b.damping;
    if (!d.D_lin.any() && !d.D_quad.any() && d.drag_norm == 0.0) continue;
    if (damped && (d.r_D - o.damping.r_D).norm() > 1e-12)
      detail::fail(names, "damping of rigidly joined links must act at one point r_D",
                   detail::format_value(d.r_D) + " and " + detail::format_value(o.damping.r_D));
    if (!damped) o.damping.r_D = d.r_D;
    damped = true;
    o.damping.D_lin += d.D_lin;
    o.damping.D_quad += d.D_quad;
    o.damping.drag_norm += d.drag_norm;
  }
  return o;
}

}  // namespace uvms
