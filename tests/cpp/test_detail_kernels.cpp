// The hand-scalarised kernels of cpp/include/uvms/detail/ against the readable forms of the
// public headers they stand for, on random inputs: equal to 1e-14 relative to the size of the
// result (most are equal bit for bit, which is not required), aliasing included where allowed.

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "support/expect.hpp"
#include "support/random.hpp"
#include "uvms/control/regressor.hpp"
#include "uvms/detail/allocation_kernels.hpp"
#include "uvms/detail/body_kernels.hpp"
#include "uvms/detail/quaternion_kernels.hpp"
#include "uvms/detail/regressor_kernels.hpp"
#include "uvms/detail/spatial_kernels.hpp"
#include "uvms/detail/trig_kernels.hpp"
#include "uvms/detail/whole_system_kernels.hpp"
#include "uvms/dynamics/kinematics.hpp"
#include "uvms/model/body.hpp"
#include "uvms/model/hydrodynamics.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/spatial/cross.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/spatial/transform.hpp"

namespace uvms::detail_kernels_test {
namespace {

using detail::MatrixK;
using detail::VectorK;

constexpr int kSamples = 200;
constexpr double kRel = 1e-14;

/// 1e-14 of the larger of 1 and the size of the expected result.
template <typename Derived>
double tol(const Eigen::MatrixBase<Derived>& expected) {
  return kRel * std::max(1.0, expected.cwiseAbs().maxCoeff());
}

Transform random_transform(std::mt19937& rng) {
  Transform X;
  X.R = test::random_rotation(rng);
  X.r = test::random_vector3(rng, -2.0, 2.0);
  return X;
}

TEST(DetailKernels, ComposeAndMultiply3EqualTheReadableComposition) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Transform a = random_transform(rng), b = random_transform(rng);
    Transform expected;
    compose(a, b, expected);
    Transform out;
    detail::compose(a, b, out);
    EXPECT_MATRIX_NEAR(out.R, expected.R, tol(expected.R)) << "sample " << k;
    EXPECT_MATRIX_NEAR(out.r, expected.r, tol(expected.r)) << "sample " << k;
    Transform lhs = a, rhs = b;
    detail::compose(lhs, b, lhs);
    detail::compose(a, rhs, rhs);
    EXPECT_MATRIX_NEAR(lhs.R, expected.R, tol(expected.R)) << "sample " << k;
    EXPECT_MATRIX_NEAR(rhs.r, expected.r, tol(expected.r)) << "sample " << k;
    Matrix3 C = b.R;
    detail::multiply3(a.R, C, C);
    EXPECT_MATRIX_NEAR(C, expected.R, tol(expected.R)) << "sample " << k;
  }
}

TEST(DetailKernels, Eq1Eq2TransportsAndPropagationsEqualTheReadableForms) {
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> rate(-2.0, 2.0);
  for (int k = 0; k < kSamples; ++k) {
    const Transform X = random_transform(rng);
    const Vector6 nu = test::random_vector6(rng, -3.0, 3.0);
    const Vector6 h = test::random_vector6(rng, -30.0, 30.0);
    const Vector6 own = test::random_vector6(rng, -30.0, 30.0);
    const Vector6 axis = test::random_vector6(rng);
    const double qdot = rate(rng);
    // Eq. (1)
    const Vector6 w = transport_wrench(X, h);
    EXPECT_MATRIX_NEAR(detail::transport_wrench(X, h), w, tol(w)) << "sample " << k;
    Vector6 expected;
    propagate_wrench(own, X, h, expected);
    Vector6 out;
    detail::propagate_wrench(own, X, h, out);
    EXPECT_MATRIX_NEAR(out, expected, tol(expected)) << "sample " << k;
    Vector6 a = own, b = h;
    detail::propagate_wrench(a, X, h, a);
    detail::propagate_wrench(own, X, b, b);
    EXPECT_MATRIX_NEAR(a, expected, tol(expected)) << "sample " << k;
    EXPECT_MATRIX_NEAR(b, expected, tol(expected)) << "sample " << k;
    // Eq. (2)
    const Vector6 t = transport_twist(X, nu);
    EXPECT_MATRIX_NEAR(detail::transport_twist(X, nu), t, tol(t)) << "sample " << k;
    double t_arr[6];
    detail::transport_twist_into(X, nu.data(), t_arr);
    EXPECT_MATRIX_NEAR(Vector6::Map(t_arr), t, tol(t)) << "sample " << k;
    propagate_twist(X, nu, qdot, axis, expected);
    detail::propagate_twist(X, nu, qdot, axis, out);
    EXPECT_MATRIX_NEAR(out, expected, tol(expected)) << "sample " << k;
    Vector6 in_place = nu;
    detail::propagate_twist(X, in_place, qdot, axis, in_place);
    EXPECT_MATRIX_NEAR(in_place, expected, tol(expected)) << "sample " << k;
  }
}

TEST(DetailKernels, Eq3CrossProductsEqualTheReadableForms) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Vector6 nu = test::random_vector6(rng, -3.0, 3.0);
    const Vector6 m = test::random_vector6(rng, -30.0, 30.0);
    const Vector6 mc = motion_cross(nu, m);
    EXPECT_MATRIX_NEAR(detail::motion_cross(nu, m), mc, tol(mc)) << "sample " << k;
    const Vector6 fc = force_cross(nu, m);
    double f_arr[6];
    detail::force_cross_into(nu.data(), m.data(), f_arr);
    EXPECT_MATRIX_NEAR(Vector6::Map(f_arr), fc, tol(fc)) << "sample " << k;
  }
}

TEST(DetailKernels, Eq14Eq16RegressorProductsEqualTheReadableForms) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Matrix3 R = test::random_rotation(rng);
    const Vector9 theta = test::random_vector(rng, 9, -300.0, 300.0);
    const Vector6 s = test::random_vector6(rng, -2.0, 2.0);
    const Vector6 w = regressor_times(R, theta);
    Vector6 w_kernel;
    detail::regressor_times(R, theta, w_kernel);
    EXPECT_MATRIX_NEAR(w_kernel, w, tol(w)) << "sample " << k;
    const Vector9 g = regressor_transpose_times(R, s);
    EXPECT_MATRIX_NEAR(detail::regressor_transpose_times(R, s), g, tol(g)) << "sample " << k;
  }
}

Damping random_damping(std::mt19937& rng, int k) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Damping d;
  d.D_lin = test::random_spd6(rng, 0.1, 100.0);
  if (k % 2 == 0) d.D_lin = Matrix6(d.D_lin.diagonal().asDiagonal());
  d.D_quad = test::random_vector6(rng, 0.0, 100.0);
  d.drag_norm = k % 5 == 0 ? 0.0 : 50.0 * unit(rng);
  d.r_D = test::random_vector3(rng, -1.0, 1.0);
  return d;
}

TEST(DetailKernels, Eq3DampingEqualsTheReadableLawOnBothDLinPaths) {
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < kSamples; ++k) {
    const Damping d = random_damping(rng, k);
    const Vector6 nu = test::random_vector6(rng, -2.0, 2.0);
    const Vector6 dense = damping_wrench(d, nu);
    double w[6];
    detail::damping_wrench_into(d, false, nullptr, nu.data(), w);
    EXPECT_MATRIX_NEAR(Vector6::Map(w), dense, tol(dense)) << "sample " << k;
    const Vector6 diag = d.D_lin.diagonal();
    Damping unread = d;
    unread.D_lin.setConstant(std::numeric_limits<double>::quiet_NaN());
    Damping diagonal = d;
    diagonal.D_lin = Matrix6(diag.asDiagonal());
    const Vector6 expected = damping_wrench(diagonal, nu);
    detail::damping_wrench_into(unread, true, diag.data(), nu.data(), w);
    EXPECT_MATRIX_NEAR(Vector6::Map(w), expected, tol(expected)) << "sample " << k;
    // in place (w may alias nu_rel)
    double inout[6];
    for (int j = 0; j < 6; ++j) inout[j] = nu[j];
    detail::damping_wrench_into(d, false, nullptr, inout, inout);
    EXPECT_MATRIX_NEAR(Vector6::Map(inout), dense, tol(dense)) << "sample " << k;
  }
}

TEST(DetailKernels, Eq3BodyBiasEqualsTheReadableBias) {
  // random bodies (full M_A, both D_lin paths, drag, offset r_D, r_G, r_B), attitudes, currents
  std::mt19937 rng(test::kSeed);
  const Environment env;
  for (int k = 0; k < kSamples; ++k) {
    BodyParameters p;
    p.mass = 10.0 + 40.0 * (k % 3);
    p.r_G = test::random_vector3(rng, -0.5, 0.5);
    p.r_B = test::random_vector3(rng, -0.5, 0.5);
    p.I_G = test::random_spd3(rng, 1.0, 10.0);
    p.volume = 0.01 * (1 + k % 4);
    p.M_A = test::random_spd6(rng, 0.01, 30.0);
    p.damping = random_damping(rng, k);
    const BodyModel body(p, env, "body");
    const Matrix3 R = test::random_rotation(rng);
    const Vector3 v_c = test::random_vector3(rng, -1.0, 1.0);
    const Vector6 nu = test::random_vector6(rng, -2.0, 2.0);
    const Vector6 expected = body.bias(nu, R, v_c);
    Vector6 out;
    detail::body_bias(body, nu, R, v_c, out);
    EXPECT_MATRIX_NEAR(out, expected, tol(expected)) << "sample " << k;
  }
}

TEST(DetailKernels, UnsaturatedAllocationEqualsTheReadableForm) {
  // random pseudo-inverses, offsets, bounds (some rows held: lo = hi; the padding rows zero),
  // 1..12 thrusters (the kernel on 8 rows up to 8, on 12 above), demands inside and outside:
  // the verdict identical, u and B u to 1e-14
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int inside = 0, outside = 0;
  for (int k = 0; k < 20 * kSamples; ++k) {
    const int n = 1 + k % kMaxThrusters;
    MatrixK K = MatrixK::Zero();
    VectorK c = VectorK::Zero(), lo = VectorK::Zero(), hi = VectorK::Zero();
    for (int i = 0; i < n; ++i) {
      const bool held = k % 7 == 0 && i % 3 == 0;
      if (!held) K.row(i) = test::random_vector6(rng, -2.0, 2.0).transpose();
      c[i] = 5.0 * U(rng);
      lo[i] = held ? c[i] : -40.0 - 10.0 * U(rng);
      hi[i] = held ? c[i] : 50.0 + 10.0 * U(rng);
    }
    Matrix6 G;
    for (int j = 0; j < 6; ++j) G.col(j) = test::random_vector6(rng, -3.0, 3.0);
    const Vector6 g = test::random_vector6(rng, -1.0, 1.0);
    const Vector6 h0 = test::random_vector6(rng, -1.0, 1.0) * (k % 2 == 0 ? 5.0 : 60.0);
    VectorK u_readable, u;
    Vector6 w_readable = Vector6::Zero(), w = Vector6::Zero();
    const bool in_readable =
        detail::pinv_allocate_readable(K, c, lo, hi, G, g, h0, u_readable, w_readable);
    u = VectorK::Constant(7.0);
    const bool in = n <= 8 ? detail::pinv_allocate<8>(K, c, lo, hi, G, g, h0, u, w)
                           : detail::pinv_allocate<kMaxThrusters>(K, c, lo, hi, G, g, h0, u, w);
    const int rows = n <= 8 ? 8 : kMaxThrusters;
    ASSERT_EQ(in, in_readable) << "sample " << k;
    EXPECT_MATRIX_NEAR(u.head(rows), u_readable.head(rows), tol(u_readable)) << "sample " << k;
    if (in) {
      EXPECT_MATRIX_NEAR(w, w_readable, tol(w_readable)) << "sample " << k;
    }
    // the kernel writes B u whatever the verdict (the allocator's saturated path reads it):
    // G h₀ + g written out by components
    Vector6 w_expected;
    for (int r = 0; r < 6; ++r) {
      w_expected[r] = g[r];
      for (int j = 0; j < 6; ++j) w_expected[r] += G(r, j) * h0[j];
    }
    EXPECT_MATRIX_NEAR(w, w_expected, tol(w_expected)) << "sample " << k;
    (in ? inside : outside)++;
  }
  EXPECT_GT(inside, kSamples);  // both verdicts are exercised
  EXPECT_GT(outside, kSamples);
  // a NaN demand is never inside, nor a NaN in one entry, nor an infinite demand
  VectorK u;
  Vector6 w;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int j = -1; j < 6; ++j) {
    Vector6 h = Vector6::Constant(nan);
    if (j >= 0) h = Vector6::Zero(), h[j] = nan;
    EXPECT_FALSE(detail::pinv_allocate<8>(MatrixK::Ones(), VectorK::Zero(), VectorK::Constant(-1.0),
                                          VectorK::Constant(1.0), Matrix6::Zero(), Vector6::Zero(),
                                          h, u, w))
        << "NaN in entry " << j;
    if (j >= 0) {
      h = Vector6::Zero(), h[j] = inf;
      EXPECT_FALSE(detail::pinv_allocate<8>(MatrixK::Ones(), VectorK::Zero(),
                                            VectorK::Constant(-1.0), VectorK::Constant(1.0),
                                            Matrix6::Zero(), Vector6::Zero(), h, u, w))
          << "inf in entry " << j;
    }
  }
  // a NaN in one thruster's thrust only (through c; the others 0, inside): still outside
  for (int i = 0; i < 8; ++i) {
    VectorK c = VectorK::Zero();
    c[i] = nan;
    EXPECT_FALSE(detail::pinv_allocate<8>(MatrixK::Zero(), c, VectorK::Constant(-1.0),
                                          VectorK::Constant(1.0), Matrix6::Zero(), Vector6::Zero(),
                                          Vector6::Zero(), u, w))
        << "NaN thrust " << i;
  }
}

TEST(DetailKernels, SmallAngleQuatExpEqualsQuatExp) {
  // the series against libm's cos and sin in quat_exp, to a few units in the last place
  // (the components are at most 1), from 1e-15 rad to the series' limit, and quat_exp itself
  // beyond it
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> log_angle(std::log(1e-15),
                                                   std::log(detail::kSmallAngleExpMax));
  for (int k = 0; k < 20 * kSamples; ++k) {
    const Vector3 axis = test::random_vector3(rng).normalized();
    const double angle = k == 0 ? detail::kSmallAngleExpMax : std::exp(log_angle(rng));
    const Vector3 phi = angle * axis;
    EXPECT_MATRIX_NEAR(detail::quat_exp_small_angle(phi), quat_exp(phi), 1e-15)
        << "angle " << angle;
  }
  EXPECT_EQ(detail::quat_exp_small_angle(Vector3::Zero()), quat_exp(Vector3::Zero()));
  for (const double angle : {std::nextafter(detail::kSmallAngleExpMax, 1.0), 0.5, 3.0}) {
    const Vector3 phi = angle * test::random_vector3(rng).normalized();
    EXPECT_EQ(detail::quat_exp_small_angle(phi), quat_exp(phi)) << "angle " << angle;
  }
}

/// |got − ref| in units of the last place of ref rounded to double (long double reference).
double ulps(double got, long double ref) {
  const double r = std::abs(static_cast<double>(ref));
  const double ulp = std::nextafter(r, std::numeric_limits<double>::infinity()) - r;
  return static_cast<double>(std::abs(static_cast<long double>(got) - ref) / ulp);
}

TEST(DetailKernels, SinCosKernelIsWithinOneUlpOfTheCorrectlyRoundedValues) {
  // sincos_n against long double std::sin and std::cos (64-bit mantissa, so within 2⁻¹¹ ulp of
  // the exact values) on random angles of every scale up to its limit, the doubles next to
  // k π/2 (where the reduction cancels) and every length n of the loop; beyond its limit, and
  // for inf and NaN, libm's values exactly (what std::sin and std::cos give).
  std::mt19937 rng(test::kSeed);
  double worst = 0.0;
  const auto check = [&](const std::vector<double>& x) {
    std::vector<double> s(x.size()), c(x.size());
    detail::sincos_n(x.data(), s.data(), c.data(), static_cast<int>(x.size()));
    for (std::size_t i = 0; i < x.size(); ++i) {
      const long double xl = x[i];
      const double e = std::max(ulps(s[i], std::sin(xl)), ulps(c[i], std::cos(xl)));
      worst = std::max(worst, e);
      ASSERT_LE(e, 1.0) << "x = " << x[i] << ": sin " << s[i] << ", cos " << c[i];
    }
  };
  for (const double range : {0.5, 3.2, 10.0, 1e3, detail::kSinCosFastMax}) {
    std::uniform_real_distribution<double> u(-range, range);
    for (int k = 0; k < 50 * kSamples; ++k) {
      std::vector<double> x(1 + k % 9);  // n = 1..9
      for (double& v : x) v = u(rng);
      check(x);
    }
  }
  std::vector<double> near;
  for (int k = -2000; k <= 2000; ++k) {
    double x = k * 1.5707963267948966;  // k π/2, rounded
    for (int step = 0; step < 3; ++step) x = std::nextafter(x, -1e9);
    for (int step = 0; step < 7; ++step, x = std::nextafter(x, 1e9))
      if (x != 0.0) near.push_back(x);
  }
  check(near);
  check({0.0, 1e-300, -1e-300, 1e-8, -1e-8, 0.785398163397448, -2.356194490192345});
  EXPECT_GT(worst, 0.5);  // the check can fail: the kernel is not libm's correctly rounded form
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> outside = {
      std::nextafter(detail::kSinCosFastMax, inf), -3e6, 1e300, inf, -inf,
      std::numeric_limits<double>::quiet_NaN()};
  std::vector<double> s(outside.size()), c(outside.size());
  detail::sincos_n(outside.data(), s.data(), c.data(), static_cast<int>(outside.size()));
  for (std::size_t i = 0; i < outside.size(); ++i) {
    if (std::isnan(std::sin(outside[i]))) {
      EXPECT_TRUE(std::isnan(s[i]) && std::isnan(c[i])) << outside[i];
    } else {
      EXPECT_EQ(s[i], std::sin(outside[i])) << outside[i];
      EXPECT_EQ(c[i], std::cos(outside[i])) << outside[i];
    }
  }
  double s1 = 0.0, c1 = 0.0;  // the single angle is the same kernel
  detail::sincos(near[5], s1, c1);
  std::vector<double> sn(near.size()), cn(near.size());
  detail::sincos_n(near.data(), sn.data(), cn.data(), static_cast<int>(near.size()));
  EXPECT_EQ(s1, sn[5]);
  EXPECT_EQ(c1, cn[5]);
}

TEST(DetailKernels, ForwardKinematicsBatchedSinCosEqualsOneJointTransformAtATime) {
  // forward_kinematics takes every joint's sin θ, cos θ in one sincos_n; each of its X[i] is
  // bit for bit ChainModel::joint_transform(i, q_i) (and so dh_transform), one angle at a time
  const ChainModel model(paper_parameters());
  ChainData data(model);
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> angle(-7.0, 7.0);
  for (int k = 0; k < kSamples; ++k) {
    VectorX q(model.n_links());
    for (Eigen::Index j = 0; j < q.size(); ++j) q[j] = angle(rng);
    forward_kinematics(model, data, Vector3::Zero(), quat_identity(), q);
    for (int i = 1; i <= model.n_links(); ++i) {
      const Transform X = model.joint_transform(i, q[i - 1]);
      EXPECT_EQ(data.X[i].R, X.R) << "joint " << i;
      EXPECT_EQ(data.X[i].r, X.r) << "joint " << i;
    }
  }
}

TEST(DetailKernels, WholeSystemMinNormEqualsTheReadableFormAndThePseudoInverse) {
  // J = [J_v J_m], J_v = [R₀, −[r×] R₀; 0, R₀], random R₀, r (up to 3 m), J_m (1..6 columns):
  // the kernel against the readable form (1e-14 of the result's size), and the readable form
  // against ν + J⁺ (v − J_v ν) from Jᵀ (J Jᵀ)⁻¹ and from a complete orthogonal decomposition
  // (condition of J Jᵀ ≲ 1e3 here: 1e-12)
  std::mt19937 rng(test::kSeed);
  for (int k = 0; k < 6 * kSamples; ++k) {
    const int n = 1 + k % 6;
    const Matrix3 R0 = test::random_rotation(rng);
    const Vector3 r = test::random_vector3(rng, -3.0, 3.0) * (k % 3 == 0 ? 0.1 : 1.0);
    MatrixX Jm(6, n);
    for (int c = 0; c < n; ++c) Jm.col(c) = test::random_vector6(rng, -1.5, 1.5);
    const Vector6 v = test::random_vector6(rng, -1.0, 1.0);
    const Vector6 nu = k % 2 == 0 ? Vector6::Zero() : test::random_vector6(rng, -1.0, 1.0);
    Vector6 zv_readable;
    VectorX zm_readable;
    detail::whole_system_min_norm_readable(R0, r, Jm, v, nu, zv_readable, zm_readable);

    detail::WholeSystemMinNorm<6> kernel;
    kernel.compute(R0, r, Jm.data(), n);
    ASSERT_EQ(kernel.size(), n);
    Vector6 zv;
    VectorX zm = VectorX::Constant(n, 7.0);
    if (k % 2 == 0)
      kernel.solve(v, zv, zm.data());
    else
      kernel.solve(v, nu, zv, zm.data());
    VectorX z(6 + n), z_readable(6 + n);
    z << zv, zm;
    z_readable << zv_readable, zm_readable;
    EXPECT_MATRIX_NEAR(z, z_readable, tol(z_readable)) << "sample " << k;

    MatrixX J(6, 6 + n);
    J.leftCols<6>() << R0, -skew(r) * R0, Matrix3::Zero(), R0;
    J.rightCols(n) = Jm;
    VectorX z0 = VectorX::Zero(6 + n);
    z0.head<6>() = nu;
    const Vector6 v_res = v - J * z0;
    const MatrixX JJt = J * J.transpose();
    const VectorX z_normal = z0 + J.transpose() * JJt.llt().solve(v_res);
    const VectorX z_cod = z0 + Eigen::CompleteOrthogonalDecomposition<MatrixX>(J).solve(v_res);
    const double scale = std::max(1.0, z_cod.cwiseAbs().maxCoeff());
    EXPECT_MATRIX_NEAR(z_readable, z_normal, 1e-12 * scale) << "sample " << k;
    EXPECT_MATRIX_NEAR(z_readable, z_cod, 1e-12 * scale) << "sample " << k;
    EXPECT_MATRIX_NEAR(J * z_readable, v, 1e-12 * scale) << "sample " << k;
  }
}

}  // namespace
}  // namespace uvms::detail_kernels_test
