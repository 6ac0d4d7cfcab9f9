// Axis chains (URDF form) to standard DH (model/dh_from_axes.hpp): the DH frames reproduce the
// axis chain's link frames at every configuration, the conventions for parallel, coincident and
// intersecting axes hold, z_{i-1} is the file's axis (no flip), and bodies re-expressed or
// combined keep their rigid-body and added-mass inertia.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "support/expect.hpp"
#include "support/random.hpp"
#include "uvms/model/dh_from_axes.hpp"
#include "uvms/model/rigid_body.hpp"

namespace uvms::dh_from_axes_test {
namespace {

using test::kSeed;
using test::random_rotation;
using test::random_vector3;

constexpr double kTol = 1e-12;
constexpr double kPi = 3.14159265358979323846;

enum class Relation { Skew, Parallel, Antiparallel, Coincident, Intersecting };

/// A random axis chain of n joints whose consecutive axes (in the base frame at q = 0) have the
/// given relation; half of the axes along a coordinate axis of their joint frame.
AxisChain random_chain(std::mt19937& rng, int n, Relation rel) {
  AxisChain c;
  Transform parent;  // link i-1 in the base frame at q = 0
  Vector3 prev_p = Vector3::Zero(), prev_u = Vector3::UnitZ();
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    Transform J;  // the joint frame in the base frame
    J.R = random_rotation(rng);
    J.r = random_vector3(rng, -0.5, 0.5);
    Vector3 u = random_vector3(rng).normalized();
    if (i > 0 && rel != Relation::Skew) {
      const double t = u01(rng) - 0.5;
      if (rel == Relation::Parallel) u = prev_u;
      if (rel == Relation::Antiparallel) u = -prev_u;
      if (rel == Relation::Coincident) {
        u = prev_u;
        J.r = prev_p + t * prev_u;
      }
      if (rel == Relation::Intersecting) J.r = prev_p + t * prev_u;
    }
    AxisJoint j;
    j.name = "j" + std::to_string(i + 1);
    j.type = u01(rng) < 0.4 ? JointType::Prismatic : JointType::Revolute;
    j.origin = parent.inverse() * J;
    j.axis = (J.R.transpose() * u).normalized();
    if (rel == Relation::Skew && u01(rng) < 0.5) j.axis = Vector3::UnitY();
    c.joints.push_back(j);
    parent = parent * j.origin;
    prev_p = parent.r;
    prev_u = parent.R * j.axis;
  }
  c.tip.R = random_rotation(rng);
  c.tip.r = random_vector3(rng, -0.3, 0.3);
  return c;
}

/// The DH chain's frames at q: link i's own frame (via link_in_dh) and the tip, in the base.
std::vector<Transform> dh_frames(const DhConversion& dh, const VectorX& q) {
  std::vector<Transform> T;
  Transform F = dh.base_dh0;
  for (std::size_t i = 0; i < dh.joints.size(); ++i) {
    F = F * dh_transform(dh.joints[i], q[static_cast<Eigen::Index>(i)]);
    T.push_back(F * dh.link_in_dh[i]);
  }
  T.push_back(F * dh.tool);
  return T;
}

void expect_same_frames(const AxisChain& c, const DhConversion& dh, std::mt19937& rng,
                        const std::string& what) {
  for (int k = 0; k < 5; ++k) {
    const VectorX q = test::random_vector(rng, static_cast<Eigen::Index>(c.joints.size()), -3, 3);
    const std::vector<Transform> a = axis_chain_frames(c, q), b = dh_frames(dh, q);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_MATRIX_NEAR(a[i].R, b[i].R, kTol) << what << " frame " << i;
      EXPECT_MATRIX_NEAR(a[i].r, b[i].r, kTol) << what << " frame " << i;
    }
  }
}

TEST(DhFromAxes, RandomChainsAreReproducedAtEveryConfiguration) {
  std::mt19937 rng(kSeed);
  for (const Relation rel : {Relation::Skew, Relation::Parallel, Relation::Antiparallel,
                             Relation::Coincident, Relation::Intersecting}) {
    for (int n = 1; n <= 7; ++n) {
      const AxisChain c = random_chain(rng, n, rel);
      const DhConversion dh = dh_from_axes(c);
      ASSERT_EQ(dh.joints.size(), c.joints.size());
      expect_same_frames(
          c, dh, rng,
          "relation " + std::to_string(static_cast<int>(rel)) + " n " + std::to_string(n));
    }
  }
}

TEST(DhFromAxes, ZAxesAreTheFileAxesAndQZeroIsQZero) {
  std::mt19937 rng(kSeed + 1);
  const AxisChain c = random_chain(rng, 6, Relation::Skew);
  const DhConversion dh = dh_from_axes(c);
  Transform F = dh.base_dh0, X;
  for (std::size_t i = 0; i < c.joints.size(); ++i) {
    X = X * c.joints[i].origin;
    EXPECT_MATRIX_NEAR(F.R.col(2), X.R * c.joints[i].axis, kTol) << "joint " << i + 1;
    F = F * dh_transform(dh.joints[i], 0.0);
  }
  // q = 0 of the file: the link frames at q = 0 are the DH frames at q = 0 times link_in_dh
  expect_same_frames(c, dh, rng, "q0");
}

TEST(DhFromAxes, ConventionsForParallelCoincidentAndIntersectingAxes) {
  std::mt19937 rng(kSeed + 2);
  for (int k = 0; k < 20; ++k) {
    // parallel: the normal through the previous origin, d = 0, alpha 0
    DhConversion dh = dh_from_axes(random_chain(rng, 3, Relation::Parallel));
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(dh.joints[i].d, 0.0, kTol);
      EXPECT_NEAR(dh.joints[i].alpha, 0.0, 1e-10);
      EXPECT_GT(dh.joints[i].a, 0.0);
    }
    dh = dh_from_axes(random_chain(rng, 3, Relation::Antiparallel));
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(std::abs(dh.joints[i].alpha), kPi, 1e-10);
    // coincident: the same frame moved by nothing (a = d = theta = 0)
    dh = dh_from_axes(random_chain(rng, 3, Relation::Coincident));
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(dh.joints[i].a, 0.0, kTol);
      EXPECT_NEAR(dh.joints[i].d, 0.0, kTol);
      EXPECT_NEAR(dh.joints[i].theta, 0.0, kTol);
    }
    // intersecting: a = 0 and x_i = z_{i-1} x z_i, so 0 < alpha < pi
    dh = dh_from_axes(random_chain(rng, 3, Relation::Intersecting));
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(dh.joints[i].a, 0.0, kTol);
      EXPECT_GT(dh.joints[i].alpha, 0.0);
      EXPECT_LT(dh.joints[i].alpha, kPi);
    }
    // skew: a > 0, the distance between the axes
    dh = dh_from_axes(random_chain(rng, 3, Relation::Skew));
    for (int i = 0; i < 2; ++i) EXPECT_GT(dh.joints[i].a, 0.0);
  }
}

TEST(DhFromAxes, PlanarArmGivesItsLinkLengths) {
  // three parallel z axes 0.4 and 0.3 m apart along x: a = 0.4, 0.3, alpha = d = theta = 0;
  // the tip 0.2 m beyond the last axis and 0.1 m up: tool r = (0.2, 0, 0.1) after d_3 = 0
  AxisChain c;
  for (const double x : {0.0, 0.4, 0.3}) {
    AxisJoint j;
    j.origin.r = Vector3(x, 0.0, 0.0);
    c.joints.push_back(j);
  }
  c.tip.r = Vector3(0.2, 0.0, 0.1);
  const DhConversion dh = dh_from_axes(c);
  EXPECT_NEAR(dh.joints[0].a, 0.4, kTol);
  EXPECT_NEAR(dh.joints[1].a, 0.3, kTol);
  EXPECT_NEAR(dh.joints[2].a, 0.0, kTol);
  EXPECT_NEAR(dh.joints[2].d, 0.1, kTol);
  for (const JointParameters& j : dh.joints) {
    EXPECT_NEAR(j.alpha, 0.0, kTol);
    EXPECT_NEAR(j.theta, 0.0, kTol);
  }
  EXPECT_MATRIX_NEAR(dh.tool.r, Vector3(0.2, 0.0, 0.0), kTol);
  EXPECT_MATRIX_NEAR(dh.base_dh0.R, Matrix3::Identity(), kTol);
}

TEST(DhFromAxes, TheLastFrameTakesTheTipZWhereItMeetsTheLastAxis) {
  // two joints: axis 1 along z at the origin, axis 2 along z at x = 0.3; the tip on axis 2,
  // 0.1 m up, its z along the base's x (a tool pointing forward from a wrist centre) and turned
  // by 0.3 rad about it: frame 2 takes the tip's z, x_2 = z_1 x z_2 = y (theta_2 = pi/2 from
  // x_1 = x), alpha_2 = pi/2, a_2 = 0, origin at the tip, so the tool is Rz(0.3 - pi/2) alone
  AxisChain c;
  for (const double x : {0.0, 0.3}) {
    AxisJoint j;
    j.origin.r = Vector3(x, 0.0, 0.0);
    c.joints.push_back(j);
  }
  const Matrix3 Ry = Eigen::AngleAxisd(kPi / 2, Vector3::UnitY()).toRotationMatrix();
  c.tip.R = Ry * Eigen::AngleAxisd(0.3, Vector3::UnitZ()).toRotationMatrix();
  c.tip.r = Vector3(0.0, 0.0, 0.1);
  DhConversion dh = dh_from_axes(c);
  EXPECT_NEAR(dh.joints[1].a, 0.0, kTol);
  EXPECT_NEAR(dh.joints[1].alpha, kPi / 2, kTol);
  EXPECT_NEAR(dh.joints[1].d, 0.1, kTol);
  EXPECT_NEAR(dh.joints[1].theta, kPi / 2, kTol);
  EXPECT_MATRIX_NEAR(dh.tool.r, Vector3::Zero(), kTol);
  const Matrix3 Rz = Eigen::AngleAxisd(0.3 - kPi / 2, Vector3::UnitZ()).toRotationMatrix();
  EXPECT_MATRIX_NEAR(dh.tool.R, Rz, kTol);
  std::mt19937 rng(kSeed + 3);
  expect_same_frames(c, dh, rng, "tip z meets axis 2");
  // the tip 0.05 m off axis 2 (along y): its z line misses the axis, frame 2 keeps z_1 and the
  // tool absorbs the turn and the offset
  c.tip.r = Vector3(0.0, 0.05, 0.1);
  dh = dh_from_axes(c);
  EXPECT_NEAR(dh.joints[1].alpha, 0.0, kTol);
  EXPECT_NEAR(dh.joints[1].theta, 0.0, kTol);
  EXPECT_MATRIX_NEAR(dh.tool.R, c.tip.R, kTol);
  EXPECT_MATRIX_NEAR(dh.tool.r, Vector3(0.0, 0.05, 0.0), kTol);
  expect_same_frames(c, dh, rng, "tip z misses axis 2");
}

TEST(DhFromAxes, RejectsAZeroOrNonUnitAxisAndABadOriginNamingTheJoint) {
  AxisChain c;
  AxisJoint j;
  j.name = "elbow";
  j.axis = Vector3::Zero();
  c.joints.push_back(j);
  try {
    (void)dh_from_axes(c);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'elbow' axis: must be a unit vector"),
              std::string::npos)
        << e.what();
  }
  c.joints[0].axis = Vector3::UnitZ();
  c.joints[0].origin.R(0, 0) = 2.0;
  EXPECT_THROW((void)dh_from_axes(c), std::invalid_argument);
}

// --- bodies ------------------------------------------------------------------------------------

BodyParameters random_body(std::mt19937& rng) {
  BodyParameters b;
  b.mass = 0.5 + std::abs(random_vector3(rng)[0]);
  b.r_G = random_vector3(rng);
  b.I_G = test::random_spd3(rng, 0.05, 0.5);
  b.volume = 1e-3;
  b.r_B = random_vector3(rng);
  b.M_A = test::random_spd6(rng, 0.1, 2.0);
  b.damping.D_lin = test::random_spd6(rng, 0.1, 2.0);
  b.damping.D_quad << 1, 2, 3, 4, 5, 6;
  b.damping.r_D = random_vector3(rng);
  return b;
}

TEST(DhFromAxes, ExpressBodyKeepsKineticEnergyAndDampingPower) {
  std::mt19937 rng(kSeed + 3);
  for (int k = 0; k < 20; ++k) {
    BodyParameters b = random_body(rng);
    Transform X;  // frame b in frame a
    X.R = random_rotation(rng);
    X.r = random_vector3(rng);
    b.damping.D_quad.setZero();  // exact only for aligned axes (below)
    const BodyParameters a = express_body(X, b, "body");
    const Vector6 nu_a = test::random_vector6(rng);
    const Vector6 nu_b = transport_twist(X, nu_a);  // the same motion in frame b
    const Matrix6 Mb = rigid_body_mass_matrix(b.mass, b.r_G, b.I_G);
    const Matrix6 Ma = rigid_body_mass_matrix(a.mass, a.r_G, a.I_G);
    EXPECT_NEAR(nu_a.dot(Ma * nu_a), nu_b.dot(Mb * nu_b), 1e-12);
    EXPECT_NEAR(nu_a.dot(a.M_A * nu_a), nu_b.dot(b.M_A * nu_b), 1e-12);
    EXPECT_NEAR(nu_a.dot(damping_wrench(a.damping, nu_a)),
                nu_b.dot(damping_wrench(b.damping, nu_b)), 1e-12);
    // the restoring arm W r_G - B r_B is a point in both frames
    EXPECT_MATRIX_NEAR(a.r_B, X.R * b.r_B + X.r, 1e-15);
  }
}

TEST(DhFromAxes, QuadraticDampingIsPermutedOnAlignedAxesAndRefusedOtherwise) {
  std::mt19937 rng(kSeed + 4);
  BodyParameters b = random_body(rng);
  Transform X;  // x_a = y_b, y_a = -z_b... : a signed permutation
  X.R << 0, 0, -1, 1, 0, 0, 0, -1, 0;
  X.r = random_vector3(rng);
  const BodyParameters a = express_body(X, b, "body");
  for (int k = 0; k < 5; ++k) {
    const Vector6 nu_a = test::random_vector6(rng);
    const Vector6 w_a = damping_wrench(a.damping, nu_a);
    const Vector6 w_b = damping_wrench(b.damping, transport_twist(X, nu_a));
    EXPECT_MATRIX_NEAR(w_a, transport_wrench(X, w_b), 1e-12);
  }
  X.R = random_rotation(rng);
  try {
    (void)express_body(X, b, "link 'm2'");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("link 'm2' quadratic damping:", 0), 0u) << e.what();
  }
}

TEST(DhFromAxes, CombinedBodiesAddTheirSpatialInertias) {
  std::mt19937 rng(kSeed + 5);
  std::vector<BodyParameters> parts;
  Matrix6 M = Matrix6::Zero(), MA = Matrix6::Zero();
  double VrB_x = 0.0, V = 0.0;
  for (int k = 0; k < 4; ++k) {
    BodyParameters b = random_body(rng);
    b.damping = Damping{};
    if (k == 2) b.damping.drag_norm = 0.5;
    M += rigid_body_mass_matrix(b.mass, b.r_G, b.I_G);
    MA += b.M_A;
    V += b.volume;
    VrB_x += b.volume * b.r_B.x();
    parts.push_back(b);
  }
  const BodyParameters c = combine_bodies(parts, "c", "links");
  EXPECT_MATRIX_NEAR(rigid_body_mass_matrix(c.mass, c.r_G, c.I_G), M, 1e-12);
  EXPECT_MATRIX_NEAR(c.M_A, MA, 1e-15);
  EXPECT_NEAR(c.volume, V, 1e-18);
  EXPECT_NEAR(c.r_B.x(), VrB_x / V, 1e-15);
  EXPECT_EQ(c.damping.drag_norm, 0.5);
  // two damped parts at different points cannot be one Damping
  parts[0].damping.drag_norm = 1.0;
  parts[0].damping.r_D = Vector3(1, 0, 0);
  EXPECT_THROW((void)combine_bodies(parts, "c", "links 'a', 'b'"), std::invalid_argument);
}

}  // namespace
}  // namespace uvms::dh_from_axes_test
