#pragma once
/// @file
/// Scalar and fixed-size Eigen aliases, and the ordering conventions of the whole library.
///
/// Conventions (fixed once; symbol table in README "Equation map"):
///  - inertial frame NED (z down); body frames x forward, z down;
///  - 6-vectors: twists [linear; angular], wrenches [force; moment] (paper Sec. 2);
///  - quaternions scalar first (η, ε) at every API boundary, as a Vector4 [η, ε_x, ε_y, ε_z];
///  - body 0 is the vehicle, bodies 1..n the links, frame n+1 the end effector;
///  - R_i maps vectors of frame i to the inertial frame (v_W = R_i v_i).

#include <Eigen/Core>

namespace uvms {

using Vector3 = Eigen::Matrix<double, 3, 1>;
using Vector4 = Eigen::Matrix<double, 4, 1>;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Vector9 = Eigen::Matrix<double, 9, 1>;
using Matrix3 = Eigen::Matrix<double, 3, 3>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix9 = Eigen::Matrix<double, 9, 9>;
using Matrix69 = Eigen::Matrix<double, 6, 9>;
using VectorX = Eigen::VectorXd;
using MatrixX = Eigen::MatrixXd;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
/// Row-major dynamic matrix: the logs, written one row (sample) at a time.
using MatrixXr = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Number of adapted parameters per body in the paper's minimum regressor, Eq. (14).
inline constexpr int kParamsPerBody = 9;

/// The inertial z axis (down, NED): the direction of gravity.
inline const Vector3 kZ = Vector3::UnitZ();

}  // namespace uvms
