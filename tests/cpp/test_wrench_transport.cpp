// Tests of spatial/transform.hpp, spatial/cross.hpp and spatial/inertia.hpp: the matrix U below
// Eq. (2), the transports of Eqs. (1) and (2), the spatial cross products of the body equations
// (3) and the inertia transports and shifts.

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "support/expect.hpp"
#include "support/random.hpp"
#include "uvms/detail/spatial_kernels.hpp"
#include "uvms/model/rigid_body.hpp"
#include "uvms/spatial/cross.hpp"
#include "uvms/spatial/inertia.hpp"
#include "uvms/spatial/skew.hpp"
#include "uvms/spatial/transform.hpp"

namespace uvms::wrench_transport_test {
namespace {

constexpr int kSamples = 100;

// Products of a few 6x6 matrices with O(1)-O(10) entries: round-off of ~1e4 eps on O(10) values.
constexpr double kTransportTol = 1e-11;

Transform random_transform(std::mt19937& rng) {
  Transform X;
  X.R = test::random_rotation(rng);
  X.r = test::random_vector3(rng, -2.0, 2.0);
  return X;
}

TEST(WrenchTransport, KnownValuePureTranslationGivesMomentRCrossF) {
  // R = I, r = [1, 0, 0], f = [0, 2, 0], m = 0: moment about o_i is r × f = [0, 0, 2].
  Transform X;
  X.r = Vector3(1.0, 0.0, 0.0);
  Vector6 h;
  h << 0.0, 2.0, 0.0, 0.0, 0.0, 0.0;
  Vector6 expected;
  expected << 0.0, 2.0, 0.0, 0.0, 0.0, 2.0;
  EXPECT_MATRIX_NEAR(transport_wrench(X, h), expected, 0.0);
  EXPECT_MATRIX_NEAR(wrench_transport(X.R, X.r) * h, expected, 0.0);
}

TEST(WrenchTransport, KnownValueTwistOfRigidBodyMotion) {
  // Frame i spinning at ω = [0, 0, 1] about o_i; o_{i+1} = [1, 0, 0], frame i+1 rotated 90° about
  // z: the point moves at ω × r = [0, 1, 0] in frame i, which is [1, 0, 0] in frame i+1.
  Transform X;
  X.R << 0.0, -1.0, 0.0,  //
      1.0, 0.0, 0.0,      //
      0.0, 0.0, 1.0;
  X.r = Vector3(1.0, 0.0, 0.0);
  Vector6 nu;
  nu << 0.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  Vector6 expected;
  expected << 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  EXPECT_MATRIX_NEAR(transport_twist(X, nu), expected, test::kExact);
}

TEST(WrenchTransport, ComposesAlongTheChain) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Matrix3 R01 = test::random_rotation(rng), R12 = test::random_rotation(rng);
    const Vector3 r01 = test::random_vector3(rng), r12 = test::random_vector3(rng);
    // transporting 2 -> 0 in one step must equal 2 -> 1 -> 0
    const Matrix6 direct = wrench_transport(R01 * R12, r01 + R01 * r12);
    const Matrix6 chained = wrench_transport(R01, r01) * wrench_transport(R12, r12);
    EXPECT_MATRIX_NEAR(direct, chained, test::kExact) << "sample " << k;
  }
}

TEST(WrenchTransport, TransformCompositionMatchesTheProductOfU) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Transform A = random_transform(rng);
    const Transform B = random_transform(rng);
    const Transform AB = A * B;
    EXPECT_MATRIX_NEAR(wrench_transport(AB.R, AB.r),
                       wrench_transport(A.R, A.r) * wrench_transport(B.R, B.r), kTransportTol)
        << "sample " << k;
    EXPECT_MATRIX_NEAR(AB.matrix(), A.matrix() * B.matrix(), kTransportTol) << "sample " << k;
    const Transform I = A * A.inverse();
    EXPECT_MATRIX_NEAR(I.matrix(), Eigen::Matrix4d::Identity(), kTransportTol) << "sample " << k;
  }
}

TEST(WrenchTransport, Eq1TransportWrenchEqualsUTimesH) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Transform X = random_transform(rng);
    const Vector6 h = test::random_vector6(rng, -10.0, 10.0);
    EXPECT_MATRIX_NEAR(transport_wrench(X, h), wrench_transport(X.R, X.r) * h, kTransportTol)
        << "sample " << k;
  }
}

TEST(WrenchTransport, Eq2TransportTwistEqualsUTransposeTimesNu) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Transform X = random_transform(rng);
    const Vector6 nu = test::random_vector6(rng, -10.0, 10.0);
    EXPECT_MATRIX_NEAR(transport_twist(X, nu), wrench_transport(X.R, X.r).transpose() * nu,
                       kTransportTol)
        << "sample " << k;
  }
}

TEST(WrenchTransport, Eq2PropagateTwistAddsTheJointTwist) {
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> rate(-2.0, 2.0);
  for (int k = 0; k < kSamples; ++k) {
    const Transform X = random_transform(rng);
    const Vector6 nu = test::random_vector6(rng);
    const Vector6 axis = test::random_vector6(rng);
    const double qdot = rate(rng);
    const Matrix6 U = wrench_transport(X.R, X.r);
    const Vector6 expected = U.transpose() * nu + qdot * axis;
    Vector6 out;
    propagate_twist(U, nu, qdot, axis, out);
    EXPECT_MATRIX_NEAR(out, expected, kTransportTol) << "sample " << k;
    // the fused form through the transform, into a separate output and in place
    propagate_twist(X, nu, qdot, axis, out);
    EXPECT_MATRIX_NEAR(out, expected, kTransportTol) << "sample " << k;
    Vector6 in_place = nu;
    propagate_twist(X, in_place, qdot, axis, in_place);
    EXPECT_MATRIX_NEAR(in_place, expected, kTransportTol) << "sample " << k;
  }
}

TEST(WrenchTransport, Eq1PropagateWrenchAddsTheTransportedChildWrench) {
  // h_own + U h_child against the formed U, into a separate output and aliasing either input
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Transform X = random_transform(rng);
    const Vector6 own = test::random_vector6(rng);
    const Vector6 child = test::random_vector6(rng);
    const Vector6 expected = own + wrench_transport(X.R, X.r) * child;
    Vector6 out;
    propagate_wrench(own, X, child, out);
    EXPECT_MATRIX_NEAR(out, expected, kTransportTol) << "sample " << k;
    Vector6 a = own;
    propagate_wrench(a, X, child, a);
    EXPECT_MATRIX_NEAR(a, expected, kTransportTol) << "sample " << k;
    Vector6 b = child;
    propagate_wrench(own, X, b, b);
    EXPECT_MATRIX_NEAR(b, expected, kTransportTol) << "sample " << k;
  }
}

TEST(WrenchTransport, ComposeAndMultiply3MatchEigensProductsAlsoInPlace) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Transform a = random_transform(rng);
    const Transform b = random_transform(rng);
    Transform expected;
    expected.R = a.R * b.R;
    expected.r = a.R * b.r + a.r;
    Transform out;
    compose(a, b, out);
    EXPECT_MATRIX_NEAR(out.R, expected.R, kTransportTol) << "sample " << k;
    EXPECT_MATRIX_NEAR(out.r, expected.r, kTransportTol) << "sample " << k;
    Transform lhs = a;
    compose(lhs, b, lhs);
    EXPECT_MATRIX_NEAR(lhs.R, expected.R, kTransportTol) << "sample " << k;
    EXPECT_MATRIX_NEAR(lhs.r, expected.r, kTransportTol) << "sample " << k;
    Transform rhs = b;
    compose(a, rhs, rhs);
    EXPECT_MATRIX_NEAR(rhs.R, expected.R, kTransportTol) << "sample " << k;
    EXPECT_MATRIX_NEAR(rhs.r, expected.r, kTransportTol) << "sample " << k;
    Matrix3 C = b.R;
    detail::multiply3(a.R, C, C);
    EXPECT_MATRIX_NEAR(C, expected.R, kTransportTol) << "sample " << k;
  }
}

TEST(WrenchTransport, Eq1Eq2PowerIsInvariant) {
  // (Uᵀ ν)·h = ν·(U h): the same power computed in frame i+1 and in frame i.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Transform X = random_transform(rng);
    const Vector6 nu = test::random_vector6(rng, -10.0, 10.0);
    const Vector6 h = test::random_vector6(rng, -10.0, 10.0);
    const double p_child = transport_twist(X, nu).dot(h);
    const double p_parent = nu.dot(transport_wrench(X, h));
    // O(1e3) power from products of O(10) entries
    EXPECT_NEAR(p_child, p_parent, 1e-10) << "sample " << k;
  }
}

TEST(WrenchTransport, TransportInertiaEqualsUMUTransposeAndKeepsKineticEnergy) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Transform X = random_transform(rng);
    const Matrix6 M = test::random_spd6(rng, 0.1, 5.0);
    const Matrix6 U = wrench_transport(X.R, X.r);
    const Matrix6 M_i = transport_inertia(X, M);
    EXPECT_MATRIX_NEAR(M_i, U * M * U.transpose(), kTransportTol) << "sample " << k;
    const Vector6 nu = test::random_vector6(rng);
    const Vector6 nu_ip1 = transport_twist(X, nu);
    EXPECT_NEAR(nu.dot(M_i * nu), nu_ip1.dot(M * nu_ip1), kTransportTol) << "sample " << k;
    // the accumulating form adds to what is there (composite and articulated inertias)
    const Matrix6 base = test::random_spd6(rng, 0.1, 5.0);
    Matrix6 acc = base;
    add_transported_inertia(X, M, acc);
    EXPECT_MATRIX_NEAR(acc, base + U * M * U.transpose(), kTransportTol) << "sample " << k;
    // and the form with a separate base (forward dynamics: M_{i-1} + U I^a Uᵀ), bit for bit
    Matrix6 sum = Matrix6::Constant(std::numeric_limits<double>::quiet_NaN());
    transported_inertia_plus(X, M, base, sum);
    EXPECT_MATRIX_NEAR(sum, acc, 0.0) << "sample " << k;
  }
}

TEST(SpatialCross, Eq3ForceCrossDoesNoWork) {
  // νᵀ (ν ×* f) = 0 for every f.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector6 nu = test::random_vector6(rng, -5.0, 5.0);
    const Vector6 f = test::random_vector6(rng, -50.0, 50.0);
    EXPECT_NEAR(nu.dot(force_cross(nu, f)), 0.0, 1e-10) << "sample " << k;
  }
}

TEST(SpatialCross, ForceCrossIsMinusTheDualOfMotionCross) {
  // (ν × m)ᵀ f = −mᵀ (ν ×* f): ×* is the dual of × [Featherstone2008, Sec. 2.9].
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector6 nu = test::random_vector6(rng);
    const Vector6 m = test::random_vector6(rng);
    const Vector6 f = test::random_vector6(rng);
    EXPECT_NEAR(motion_cross(nu, m).dot(f), -m.dot(force_cross(nu, f)), test::kExact)
        << "sample " << k;
  }
}

TEST(SpatialCross, KnownValueMotionCross) {
  // ν = [v; ω] = [0, 0, 0; 0, 0, 1], m = [1, 0, 0; 0, 0, 0]: ω × m_l = [0, 1, 0].
  Vector6 nu, m, expected;
  nu << 0.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  m << 1.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  expected << 0.0, 1.0, 0.0, 0.0, 0.0, 0.0;
  EXPECT_MATRIX_NEAR(motion_cross(nu, m), expected, 0.0);
  // ν = [1, 0, 0; 0, 0, 0] (pure translation), m = [0; 0, 1, 0]: v × m_a = [0, 0, 1].
  nu << 1.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  m << 0.0, 0.0, 0.0, 0.0, 1.0, 0.0;
  expected << 0.0, 0.0, 1.0, 0.0, 0.0, 0.0;
  EXPECT_MATRIX_NEAR(motion_cross(nu, m), expected, 0.0);
}

TEST(SpatialCross, Eq3CoriolisMatrixTimesNuIsForceCross) {
  // C(ν) ν = ν ×* (M ν) [Fossen1994, Eq. (2.105)].
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Matrix6 M = test::random_spd6(rng, 0.1, 10.0);
    const Vector6 nu = test::random_vector6(rng, -3.0, 3.0);
    EXPECT_MATRIX_NEAR(coriolis_matrix(M, nu) * nu, force_cross(nu, M * nu), kTransportTol)
        << "sample " << k;
  }
}

TEST(SpatialCross, Eq3CoriolisMatrixIsSkewSymmetricForSymmetricM) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Matrix6 M = test::random_spd6(rng, 0.1, 10.0);
    const Vector6 nu = test::random_vector6(rng, -3.0, 3.0);
    const Matrix6 C = coriolis_matrix(M, nu);
    EXPECT_MATRIX_NEAR(C + C.transpose(), Matrix6::Zero(), 0.0) << "sample " << k;
    // and it is not trivially zero
    EXPECT_GT(C.norm(), 1e-3) << "sample " << k;
  }
}

TEST(ShiftInertia, PreservesKineticEnergy) {
  // The twist at c is ν_c = [v_o + ω × r_c; ω]; ½ ν_cᵀ M_c ν_c = ½ ν_oᵀ M_o ν_o.
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Matrix6 M_c = test::random_spd6(rng, 0.1, 10.0);
    const Vector3 r_c = test::random_vector3(rng, -2.0, 2.0);
    const Vector6 nu_o = test::random_vector6(rng, -3.0, 3.0);
    Vector6 nu_c = nu_o;
    nu_c.head<3>() += nu_o.tail<3>().cross(r_c);
    const Matrix6 M_o = shift_inertia(M_c, r_c);
    EXPECT_NEAR(0.5 * nu_o.dot(M_o * nu_o), 0.5 * nu_c.dot(M_c * nu_c), kTransportTol)
        << "sample " << k;
    EXPECT_MATRIX_NEAR(M_o, M_o.transpose(), kTransportTol) << "sample " << k;
  }
}

TEST(ShiftInertia, OfTheCentroidalInertiaIsTheRigidBodyMassMatrix) {
  // M_RB about the origin (Fossen Eq. (2.91)) = shift of blockdiag(m I, I_G) from r_G.
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> mass(0.5, 50.0);
  for (int k = 0; k < kSamples; ++k) {
    const double m = mass(rng);
    const Vector3 r_G = test::random_vector3(rng, -1.0, 1.0);
    const Matrix3 I_G = test::random_spd3(rng, 0.1, 5.0);
    Matrix6 M_G = Matrix6::Zero();
    M_G.topLeftCorner<3, 3>() = m * Matrix3::Identity();
    M_G.bottomRightCorner<3, 3>() = I_G;
    EXPECT_MATRIX_NEAR(shift_inertia(M_G, r_G), rigid_body_mass_matrix(m, r_G, I_G), 1e-10)
        << "sample " << k;
  }
}

}  // namespace
}  // namespace uvms::wrench_transport_test
