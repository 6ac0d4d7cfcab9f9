#pragma once
/// @file
/// Deterministic random inputs for tests: always std::mt19937 seeded with kSeed (or a value
/// derived from it), never Eigen::Random or rand() (STYLE.md section 8).
///
/// Coefficients are drawn one at a time in index order, never as several calls in one
/// constructor argument list, whose evaluation order is unspecified: the same seed gives the same
/// samples with every compiler.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <random>

namespace uvms::test {

/// The fixed seed of every test.
inline constexpr unsigned kSeed = 20021;

namespace detail {
/// Fills `v` coefficient by coefficient, in index order, uniform in [lo, hi].
template <typename Vector>
void fill_uniform(std::mt19937& rng, Vector& v, double lo, double hi) {
  std::uniform_real_distribution<double> dist(lo, hi);
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = dist(rng);
}
}  // namespace detail

/// Vector of `n` coefficients, each uniform in [lo, hi].
inline Eigen::VectorXd random_vector(std::mt19937& rng, Eigen::Index n, double lo = -1.0,
                                     double hi = 1.0) {
  Eigen::VectorXd v(n);
  detail::fill_uniform(rng, v, lo, hi);
  return v;
}

/// 3-vector with coefficients uniform in [lo, hi].
inline Eigen::Vector3d random_vector3(std::mt19937& rng, double lo = -1.0, double hi = 1.0) {
  Eigen::Vector3d v;
  detail::fill_uniform(rng, v, lo, hi);
  return v;
}

/// 6-vector with coefficients uniform in [lo, hi].
inline Eigen::Matrix<double, 6, 1> random_vector6(std::mt19937& rng, double lo = -1.0,
                                                  double hi = 1.0) {
  Eigen::Matrix<double, 6, 1> v;
  detail::fill_uniform(rng, v, lo, hi);
  return v;
}

/// Unit quaternion uniformly distributed on S^3 (hence a uniform rotation): four independent
/// standard normals, normalised. Both signs of the scalar part occur.
inline Eigen::Quaterniond random_unit_quaternion(std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::Vector4d c;
  do {
    for (Eigen::Index i = 0; i < 4; ++i) c(i) = gauss(rng);
  } while (c.norm() < 1e-6);  // practically never; keeps the normalisation well conditioned
  c.normalize();
  return Eigen::Quaterniond(c(0), c(1), c(2), c(3));  // (w, x, y, z)
}

/// Uniformly distributed rotation matrix, from random_unit_quaternion().
inline Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  return random_unit_quaternion(rng).toRotationMatrix();
}

/// Random N x N orthogonal matrix: Q factor of a Gaussian matrix (Householder QR).
template <int N>
Eigen::Matrix<double, N, N> random_orthogonal(std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::Matrix<double, N, N> a;
  for (Eigen::Index j = 0; j < N; ++j) {
    for (Eigen::Index i = 0; i < N; ++i) a(i, j) = gauss(rng);
  }
  return Eigen::HouseholderQR<Eigen::Matrix<double, N, N>>(a).householderQ();
}

/// Random symmetric positive definite N x N matrix R diag(λ) Rᵀ, with R random orthogonal and
/// eigenvalues λ uniform in [min_eig, max_eig] (requires 0 < min_eig <= max_eig).
template <int N>
Eigen::Matrix<double, N, N> random_spd(std::mt19937& rng, double min_eig, double max_eig) {
  const Eigen::Matrix<double, N, N> r = random_orthogonal<N>(rng);
  std::uniform_real_distribution<double> dist(min_eig, max_eig);
  Eigen::Matrix<double, N, 1> eig;
  for (Eigen::Index i = 0; i < N; ++i) eig(i) = dist(rng);
  const Eigen::Matrix<double, N, N> m = r * eig.asDiagonal() * r.transpose();
  return 0.5 * (m + m.transpose());  // exactly symmetric, not just to rounding
}

/// Random SPD 3x3 matrix (e.g. an inertia tensor), eigenvalues in [min_eig, max_eig].
inline Eigen::Matrix3d random_spd3(std::mt19937& rng, double min_eig = 0.1, double max_eig = 1.0) {
  return random_spd<3>(rng, min_eig, max_eig);
}

/// Random SPD 6x6 matrix (e.g. a spatial or added-mass inertia), eigenvalues in
/// [min_eig, max_eig].
inline Eigen::Matrix<double, 6, 6> random_spd6(std::mt19937& rng, double min_eig = 0.1,
                                               double max_eig = 1.0) {
  return random_spd<6>(rng, min_eig, max_eig);
}

}  // namespace uvms::test
