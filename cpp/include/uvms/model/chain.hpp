#pragma once
/// @file
/// The UVMS as a serial chain on a floating base (paper Sec. 2): the validated, immutable
/// ChainModel (vehicle, standard-DH joints, links, mounting and tool transforms, water), the
/// State, and the ChainData workspace sized from a model (pinocchio's Model/Data split).

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "uvms/detail/spatial_kernels.hpp"
#include "uvms/detail/trig_kernels.hpp"
#include "uvms/detail/validate.hpp"
#include "uvms/fields.hpp"
#include "uvms/model/body.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/spatial/transform.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Joint kind: a revolute joint adds q to the DH angle θ, a prismatic one adds q to the offset d.
enum class JointType { Revolute, Prismatic };

/// Names of the joint kinds in scenario files.
constexpr std::array<std::pair<const char*, JointType>, 2> enum_names(Tag<JointType>) {
  return {{{"revolute", JointType::Revolute}, {"prismatic", JointType::Prismatic}}};
}

/// One standard-DH joint: A_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i), joint i moving about z_{i-1}.
struct JointParameters {
  JointType type = JointType::Revolute;
  double a = 0.0;         ///< link length [m]
  double alpha = 0.0;     ///< link twist [rad]
  double d = 0.0;         ///< link offset [m] (prismatic: offset added to q)
  double theta = 0.0;     ///< joint angle offset [rad] (revolute: offset added to q)
  double friction = 0.0;  ///< viscous joint friction [N m s/rad or N s/m], ≥ 0
};

/// The fields of a JointParameters (see uvms/fields.hpp); one line each in a scenario file.
constexpr auto fields(Tag<JointParameters>) {
  using J = JointParameters;
  return std::make_tuple(
      field("type", &J::type, "revolute or prismatic").defaulted(),
      field("a", &J::a, "link length [m]"), field("alpha", &J::alpha, "link twist [rad]"),
      field("d", &J::d, "link offset [m] (prismatic: added to q)"),
      field("theta", &J::theta, "joint angle offset [rad] (revolute: added to q)").defaulted(),
      field("friction", &J::friction, "viscous friction [N m s/rad or N s/m], >= 0"));
}

/// Everything that defines a UVMS, as plain data. With no joints (n = 0) the mount is unused and
/// the tool frame is given in the vehicle frame.
struct ChainParameters {
  std::string name = "uvms";
  Environment environment;
  BodyParameters vehicle;               ///< body 0
  Transform mount;                      ///< arm base (DH frame "0") in the vehicle frame
  std::vector<JointParameters> joints;  ///< joints 1..n
  std::vector<BodyParameters> links;    ///< bodies 1..n, each in its DH frame i
  Transform tool;                       ///< end-effector frame n+1 in frame n
};

/// The fields of a ChainParameters (see uvms/fields.hpp), in the order of a scenario file.
constexpr auto fields(Tag<ChainParameters>) {
  using C = ChainParameters;
  return std::make_tuple(
      field("name", &C::name, "model name"), field("environment", &C::environment, "the water"),
      field("vehicle", &C::vehicle, "body 0"),
      field("mount", &C::mount, "arm base (DH frame 0) in the vehicle frame"),
      field("tool", &C::tool, "end-effector frame in frame n (default: identity)").optional(),
      field("joints", &C::joints, "standard DH: A_i = Rz(theta + q) Tz(d) Tx(a) Rx(alpha) [m, rad]")
          .flow(),
      field("links", &C::links, "bodies 1..n, each in its DH frame"));
}

/// The DH angle θ of joint j at the joint value q: θ_j + q revolute, θ_j prismatic.
[[nodiscard]] inline double dh_theta(const JointParameters& j, double q) noexcept {
  return j.type == JointType::Revolute ? j.theta + q : j.theta;
}

/// Standard-DH transform of frame i in frame i-1 for the joint value q (without the mount),
/// given ct = cos θ, st = sin θ of θ = dh_theta(j, q) and ca = cos α, sa = sin α (constant:
/// ChainModel computes them once). Writes into X.
inline void dh_transform(const JointParameters& j, double q, double ct, double st, double ca,
                         double sa, Transform& X) noexcept {
  const double d = j.type == JointType::Revolute ? j.d : j.d + q;
  X.R(0, 0) = ct;
  X.R(1, 0) = st;
  X.R(2, 0) = 0.0;
  X.R(0, 1) = -st * ca;
  X.R(1, 1) = ct * ca;
  X.R(2, 1) = sa;
  X.R(0, 2) = st * sa;
  X.R(1, 2) = -ct * sa;
  X.R(2, 2) = ca;
  X.r[0] = j.a * ct;
  X.r[1] = j.a * st;
  X.r[2] = d;
}

/// The same, given only ca = cos α and sa = sin α (cos θ and sin θ by detail::sincos, the
/// kernel forward_kinematics uses for all joints at once, so both give the same transform).
inline void dh_transform(const JointParameters& j, double q, double ca, double sa,
                         Transform& X) noexcept {
  double st, ct;
  detail::sincos(dh_theta(j, q), st, ct);
  dh_transform(j, q, ct, st, ca, sa, X);
}

/// The same, returned.
[[nodiscard]] inline Transform dh_transform(const JointParameters& j, double q, double ca,
                                            double sa) noexcept {
  Transform X;
  dh_transform(j, q, ca, sa, X);
  return X;
}

/// Standard-DH transform of frame i in frame i-1 for the joint value q (without the mount).
[[nodiscard]] inline Transform dh_transform(const JointParameters& j, double q) noexcept {
  return dh_transform(j, q, std::cos(j.alpha), std::sin(j.alpha));
}

struct ChainData;

/// The validated, immutable model. Build once; share between workspaces and threads.
class ChainModel {
 public:
  explicit ChainModel(const ChainParameters& p) : params_(p) {
    using namespace detail;
    const int n = static_cast<int>(p.joints.size());
    if (p.links.size() != p.joints.size())
      fail("links", "must have one entry per joint (" + std::to_string(n) + ")",
           std::to_string(p.links.size()));
    require_nonnegative("environment.rho", p.environment.rho);
    require_nonnegative("environment.g", p.environment.g);
    require_finite("environment.current_W", p.environment.current_W);
    check_transform("mount", p.mount);
    check_transform("tool", p.tool);
    bodies_.reserve(n + 1);
    bodies_.emplace_back(p.vehicle, p.environment, "vehicle");
    axes_.assign(n + 1, Vector6::Zero());
    cos_alpha_.assign(n + 1, 1.0);
    sin_alpha_.assign(n + 1, 0.0);
    for (int i = 1; i <= n; ++i) {
      const JointParameters& j = p.joints[i - 1];
      const std::string jp = "joints[" + std::to_string(i - 1) + "]";
      require_finite(jp + ".a", j.a);
      require_finite(jp + ".alpha", j.alpha);
      require_finite(jp + ".d", j.d);
      require_finite(jp + ".theta", j.theta);
      require_nonnegative(jp + ".friction", j.friction);
      bodies_.emplace_back(p.links[i - 1], p.environment, "links[" + std::to_string(i - 1) + "]");
      // z_{i-1}^i of Eq. (2): joint axis z_{i-1} through o_{i-1}, constant in frame i for DH.
      // In frame i: z = [0, sin α, cos α], o_{i-1} − o_i = −[a, d sin α, d cos α].
      const double sa = std::sin(j.alpha), ca = std::cos(j.alpha);
      cos_alpha_[i] = ca;
      sin_alpha_[i] = sa;
      const Vector3 z(0.0, sa, ca);
      if (j.type == JointType::Revolute) {
        const Vector3 p_im1_i(j.a, j.d * sa, j.d * ca);  // o_{i-1} → o_i in frame i
        axes_[i].head<3>() = z.cross(p_im1_i);
        axes_[i].tail<3>() = z;
      } else {
        axes_[i].head<3>() = z;
      }
      // No x components: x_i is the common normal, ⊥ z_{i-1}, and z × p = a z × x_i ⊥ x_i too
      // (the cross product leaves a rounding residue in [0]); forward_dynamics relies on it.
      axes_[i][0] = 0.0;
      axes_[i][3] = 0.0;
    }
  }

  [[nodiscard]] const ChainParameters& parameters() const noexcept { return params_; }
  /// Number of links (joints) n.
  [[nodiscard]] int n_links() const noexcept { return static_cast<int>(bodies_.size()) - 1; }
  /// Number of bodies n + 1 (vehicle and links).
  [[nodiscard]] int n_bodies() const noexcept { return static_cast<int>(bodies_.size()); }
  /// Dimension of ζ = [ν₀; q̇], Eq. (6): 6 + n.
  [[nodiscard]] int nv() const noexcept { return 6 + n_links(); }
  [[nodiscard]] const BodyModel& body(int i) const noexcept { return bodies_[i]; }
  [[nodiscard]] const Environment& environment() const noexcept { return params_.environment; }
  [[nodiscard]] const JointParameters& joint(int i) const noexcept { return params_.joints[i - 1]; }
  /// Motion axis z_{i-1}^i of joint i (i = 1..n) in frame i, as the 6-vector of Eq. (2). Its
  /// coefficients 0 and 3 (the x components) are exactly zero (standard DH).
  [[nodiscard]] const Vector6& joint_axis(int i) const noexcept { return axes_[i]; }

  /// Transform of frame i in frame i-1 at joint value q_i (the mount is included for i = 1).
  [[nodiscard]] Transform joint_transform(int i, double q_i) const noexcept {
    Transform X;
    joint_transform(i, q_i, X);
    return X;
  }
  /// The same, written into X (no temporary: see dh_transform).
  void joint_transform(int i, double q_i, Transform& X) const noexcept {
    double st, ct;
    detail::sincos(dh_theta(params_.joints[i - 1], q_i), st, ct);
    joint_transform(i, q_i, ct, st, X);
  }
  /// The same, given ct = cos θ_i and st = sin θ_i of its DH angle (see joint_sincos).
  void joint_transform(int i, double q_i, double ct, double st, Transform& X) const noexcept {
    const JointParameters& j = params_.joints[i - 1];
    if (i == 1) {
      Transform A;
      dh_transform(j, q_i, ct, st, cos_alpha_[i], sin_alpha_[i], A);
      detail::compose(params_.mount, A, X);
    } else {
      dh_transform(j, q_i, ct, st, cos_alpha_[i], sin_alpha_[i], X);
    }
  }
  /// sin θ_i and cos θ_i of every joint's DH angle at q (i = 1..n) into data.sin_theta[i] and
  /// data.cos_theta[i], in one call of detail::sincos_n (the angles are independent: no chain of
  /// n libm calls). Defined after ChainData.
  void joint_sincos(const Eigen::Ref<const VectorX>& q, ChainData& data) const noexcept;

 private:
  static void check_transform(const std::string& field, const Transform& X) {
    detail::require_finite(field + ".R", X.R);
    detail::require_finite(field + ".r", X.r);
    const double orth = (X.R.transpose() * X.R - Matrix3::Identity()).cwiseAbs().maxCoeff();
    if (orth > 1e-9 || X.R.determinant() < 0.0)
      detail::fail(field + ".R", "must be a rotation matrix", detail::format_value(X.R));
  }

  ChainParameters params_;
  std::vector<BodyModel> bodies_;
  std::vector<Vector6> axes_;
  std::vector<double> cos_alpha_, sin_alpha_;  // of each joint's DH α, index i = 1..n
};

/// The state of the floating-base chain (paper Sec. 2): vehicle position in the inertial frame,
/// vehicle attitude as a unit quaternion (scalar first), body twist ν₀ of Eq. (6), q and q̇.
struct State {
  Vector3 p0_W = Vector3::Zero();
  Vector4 Q0 = quat_identity();
  Vector6 nu0 = Vector6::Zero();
  VectorX q;
  VectorX qdot;

  State() = default;
  /// The rest state of an n-link chain (n ≥ 0; a negative n gives an empty state).
  explicit State(int n) : q(VectorX::Zero(std::max(n, 0))), qdot(VectorX::Zero(std::max(n, 0))) {}
};

/// The fields of a State (see uvms/fields.hpp).
constexpr auto fields(Tag<State>) {
  return std::make_tuple(
      field("p0_W", &State::p0_W, "[m]"), field("Q0", &State::Q0, "[eta, eps], unit"),
      field("nu0", &State::nu0, "body twist"), field("q", &State::q, "[rad]").per_joint(),
      field("qdot", &State::qdot, "[rad/s]").per_joint());
}

/// Throws std::invalid_argument naming the field if the state does not fit the model or holds a
/// non-finite value or a quaternion far from unit (|‖Q‖ − 1| > 1e-6).
inline void validate_state(const ChainModel& model, const State& x) {
  using namespace detail;
  const auto n = static_cast<Eigen::Index>(model.n_links());
  if (x.q.size() != n)
    fail("state.q", "must have size n = " + std::to_string(n), std::to_string(x.q.size()));
  if (x.qdot.size() != n)
    fail("state.qdot", "must have size n = " + std::to_string(n), std::to_string(x.qdot.size()));
  require_finite("state.p0_W", x.p0_W);
  require_finite("state.Q0", x.Q0);
  if (std::abs(x.Q0.norm() - 1.0) > 1e-6)
    fail("state.Q0", "must be a unit quaternion [eta, eps] (norm within 1e-6 of 1)",
         format_value(x.Q0));
  require_finite("state.nu0", x.nu0);
  require_finite("state.q", x.q);
  require_finite("state.qdot", x.qdot);
}

/// Workspace of the recursions, sized from a model; index = body number (0..n), n+1 = tool.
/// Every algorithm writes here and allocates nothing.
struct ChainData {
  std::vector<Transform> X;     ///< X[i]: frame i in frame i-1 (i ≥ 1); X[n+1] = tool
  std::vector<Transform> T_W;   ///< T_W[i]: frame i in the inertial frame (0..n+1)
  std::vector<Vector6> nu;      ///< body twists ν_i^i, Eq. (2)
  std::vector<Vector6> nu_dot;  ///< body accelerations ν̇_i^i
  std::vector<Vector6> bias;    ///< per-body bias b_i (see model/body.hpp)
  std::vector<Vector6> h;       ///< h_i^i: wrench of body i-1 on body i, Eq. (1)
  /// DH angle θ_i of joint i (i = 1..n) and its sine and cosine (ChainModel::joint_sincos)
  std::vector<double> theta, sin_theta, cos_theta;
  /// forward_dynamics: the articulated inertia I^A_0 of the vehicle and, for the links, the
  /// projected I^a_i = I^A_i − (I^A_i z_i)(I^A_i z_i)ᵀ / (z_iᵀ I^A_i z_i); mass_matrix: the
  /// composite inertias
  std::vector<Matrix6> IA;
  std::vector<Vector6> pA;            ///< articulated bias wrenches p^A_i
  std::vector<Vector6> IA_z;          ///< I^A_i z_i (Featherstone's U_i)
  std::vector<Vector6> c;             ///< velocity-product accelerations ν_i × z_i q̇_i
  std::vector<double> inv_z_IA_z;     ///< 1 / (z_iᵀ I^A_i z_i) (Featherstone's 1 / D_i)
  std::vector<double> u;              ///< τ_i − f_v q̇_i − z_iᵀ p^A_i (Featherstone's u_i)
  VectorX generalized_force;          ///< [h₀; τ] of Eq. (8), output of inverse dynamics
  Vector6 nu0_dot = Vector6::Zero();  ///< output of forward dynamics
  VectorX qddot;                      ///< output of forward dynamics
  MatrixX H;                          ///< joint-space mass matrix (6+n)², output of mass_matrix
  MatrixX J;                          ///< end-effector Jacobian 6 × (6+n), Eq. (7)

  explicit ChainData(const ChainModel& model) {
    const int nb = model.n_bodies();
    X.assign(nb + 1, Transform{});
    T_W.assign(nb + 1, Transform{});
    nu.assign(nb, Vector6::Zero());
    nu_dot.assign(nb, Vector6::Zero());
    bias.assign(nb, Vector6::Zero());
    h.assign(nb, Vector6::Zero());
    theta.assign(nb, 0.0);
    sin_theta.assign(nb, 0.0);
    cos_theta.assign(nb, 1.0);
    IA.assign(nb, Matrix6::Zero());
    pA.assign(nb, Vector6::Zero());
    IA_z.assign(nb, Vector6::Zero());
    c.assign(nb, Vector6::Zero());
    inv_z_IA_z.assign(nb, 0.0);
    u.assign(nb, 0.0);
    generalized_force = VectorX::Zero(model.nv());
    qddot = VectorX::Zero(model.n_links());
    H = MatrixX::Zero(model.nv(), model.nv());
    J = MatrixX::Zero(6, model.nv());
  }
};

inline void ChainModel::joint_sincos(const Eigen::Ref<const VectorX>& q,
                                     ChainData& data) const noexcept {
  const int n = n_links();
  for (int i = 1; i <= n; ++i) data.theta[i] = dh_theta(params_.joints[i - 1], q[i - 1]);
  detail::sincos_n(data.theta.data() + 1, data.sin_theta.data() + 1, data.cos_theta.data() + 1, n);
}

}  // namespace uvms
