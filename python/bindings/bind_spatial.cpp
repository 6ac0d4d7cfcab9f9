/// @file
/// Bindings of cpp/include/uvms/spatial/: S(.), unit quaternions (scalar first), the transport
/// matrix U of Eqs. (1)-(2), spatial cross products and the Transform type.

#include <optional>
#include <string>

#include "bind_fields.hpp"
#include "bind_util.hpp"
#include "uvms/spatial/cross.hpp"
#include "uvms/spatial/inertia.hpp"
#include "uvms/spatial/quaternion.hpp"
#include "uvms/spatial/skew.hpp"
#include "uvms/spatial/transform.hpp"

using uvms::bind::ArrayD;
using uvms::bind::Finite;
using uvms::bind::to_matrix;
using uvms::bind::to_vector;

namespace {

/// A Transform argument with finite entries (Transform itself is plain data).
const uvms::Transform& checked(const uvms::Transform& X, const std::string& name) {
  uvms::detail::require_finite(name + ".R", X.R);
  uvms::detail::require_finite(name + ".r", X.r);
  return X;
}

}  // namespace

void bind_spatial(py::module_& m) {
  using namespace uvms;

  // --- S(.) -------------------------------------------------------------------------------
  m.def(
      "skew", [](const ArrayD& a) { return skew(to_vector<3>(a, "a")); }, py::arg("a"),
      "Skew-symmetric S(a) with S(a) b = a x b (paper Sec. 2); a (3,) -> (3, 3).");
  m.def(
      "unskew", [](const ArrayD& S) { return unskew(to_matrix<3, 3>(S, "S")); }, py::arg("S"),
      "Inverse of skew(): a from S(a) (the skew part if S is not exact); S (3, 3) -> (3,).");

  // --- quaternions [eta, eps] ---------------------------------------------------------------
  m.def(
      "quat_to_rotation", [](const ArrayD& q) { return quat_to_rotation(to_vector<4>(q, "q")); },
      py::arg("q"),
      "Rotation matrix R (frame -> inertial) of a unit quaternion q = [eta, eps_x, eps_y, eps_z] "
      "(scalar first) (4,) -> (3, 3).");
  m.def(
      "rotation_to_quat", [](const ArrayD& R) { return rotation_to_quat(to_matrix<3, 3>(R, "R")); },
      py::arg("R"), "Unit quaternion [eta, eps] (eta >= 0, scalar first) of a rotation R (3, 3).");
  m.def(
      "quat_multiply",
      [](const ArrayD& a, const ArrayD& b) {
        return quat_multiply(to_vector<4>(a, "a"), to_vector<4>(b, "b"));
      },
      py::arg("a"), py::arg("b"), "Quaternion product a (x) b, scalar first; (4,), (4,) -> (4,).");
  m.def(
      "quat_conjugate", [](const ArrayD& q) { return quat_conjugate(to_vector<4>(q, "q")); },
      py::arg("q"), "Conjugate [eta, -eps] (the inverse of a unit quaternion); (4,) -> (4,).");
  m.def(
      "quat_error",
      [](const ArrayD& q, const ArrayD& q_d) {
        return quat_error(to_vector<4>(q, "q"), to_vector<4>(q_d, "q_d"));
      },
      py::arg("q"), py::arg("q_d"),
      "Error quaternion conj(q) (x) q_d of Eq. (11), eta >= 0, vector part in the body frame; "
      "(4,), (4,) -> (4,).");
  m.def(
      "quat_derivative",
      [](const ArrayD& q, const ArrayD& omega) {
        return quat_derivative(to_vector<4>(q, "q"), to_vector<3>(omega, "omega"));
      },
      py::arg("q"), py::arg("omega"),
      "Quaternion rate 1/2 q (x) [0, omega], omega the body angular velocity [rad/s] (3,); "
      "-> (4,).");
  m.def(
      "quat_exp", [](const ArrayD& phi) { return quat_exp(to_vector<3>(phi, "phi")); },
      py::arg("phi"), "Quaternion of the rotation vector phi = axis * angle [rad] (3,) -> (4,).");
  m.def(
      "quat_from_axis_angle",
      [](const ArrayD& axis, double angle) {
        return quat_from_axis_angle(to_vector<3>(axis, "axis"),
                                    uvms::bind::to_finite(angle, "angle"));
      },
      py::arg("axis"), py::arg("angle"),
      "Quaternion of a rotation about axis (3,) (normalised here) by angle [rad]; -> (4,).");

  // --- Transform --------------------------------------------------------------------------
  py::class_<Transform> transform(
      m, "Transform",
      "Rigid transform of frame b in frame a: R (b -> a) (3, 3), origin r of b "
      "in a (3,) [m]. Plain data: values are checked where a model is built.");
  transform.def(py::init([](const std::optional<ArrayD>& R, const std::optional<ArrayD>& r) {
                  Transform X;
                  if (R) X.R = to_matrix<3, 3>(*R, "R", Finite::Allow);
                  if (r) X.r = to_vector<3>(*r, "r", Finite::Allow);
                  return X;
                }),
                py::arg("R") = py::none(), py::arg("r") = py::none(),
                "Transform from R (3, 3) and r (3,) [m]; None: identity rotation, zero offset.");
  uvms::bind::bind_fields(transform);
  uvms::bind::def_copy(transform);
  transform.def("matrix", &Transform::matrix, "4x4 homogeneous matrix [[R, r], [0, 1]].")
      .def("inverse", &Transform::inverse, "Inverse transform (frame a in frame b).")
      .def("__mul__", &Transform::operator*, py::arg("other"),
           "Composition self * other: frame c (other's child) in frame a.", py::is_operator())
      .def("__repr__", [](const Transform& X) {
        return "Transform(R=" + detail::format_value(X.R) + ", r=" + detail::format_value(X.r) +
               ")";
      });

  // --- U and spatial cross products ---------------------------------------------------------
  m.def(
      "wrench_transport",
      [](const ArrayD& R_i_ip1, const ArrayD& r_i_ip1) {
        return wrench_transport(to_matrix<3, 3>(R_i_ip1, "R_i_ip1"),
                                to_vector<3>(r_i_ip1, "r_i_ip1"));
      },
      py::arg("R_i_ip1"), py::arg("r_i_ip1"),
      "Wrench transport U_{i+1}^i below Eq. (2): U = [[R, 0], [S(r) R, R]] (6, 6) from R (3, 3) "
      "and r (3,) [m]; U maps wrenches i+1 -> i (1), U^T twists i -> i+1 (2).");
  m.def(
      "transport_wrench",
      [](const Transform& X, const ArrayD& h) {
        return transport_wrench(checked(X, "X"), to_vector<6>(h, "h"));
      },
      py::arg("X"), py::arg("h"),
      "U h of Eq. (1): wrench h (6,) [N, N m] of frame i+1 in frame i (X: i+1 in i), moment "
      "about o_i.");
  m.def(
      "transport_twist",
      [](const Transform& X, const ArrayD& nu) {
        return transport_twist(checked(X, "X"), to_vector<6>(nu, "nu"));
      },
      py::arg("X"), py::arg("nu"),
      "U^T nu of Eq. (2): twist nu (6,) [m/s, rad/s] of frame i seen at o_{i+1} in frame i+1.");
  m.def(
      "transport_inertia",
      [](const Transform& X, const ArrayD& M) {
        return transport_inertia(checked(X, "X"), to_matrix<6, 6>(M, "M"));
      },
      py::arg("X"), py::arg("M"), "U M U^T: inertia M (6, 6) of frame i+1 seen in frame i.");
  m.def(
      "motion_cross",
      [](const ArrayD& nu, const ArrayD& m_) {
        return motion_cross(to_vector<6>(nu, "nu"), to_vector<6>(m_, "m"));
      },
      py::arg("nu"), py::arg("m"),
      "Motion cross product nu x m = [w x m_l + v x m_a; w x m_a], [linear; angular] (6,).");
  m.def(
      "force_cross",
      [](const ArrayD& nu, const ArrayD& f) {
        return force_cross(to_vector<6>(nu, "nu"), to_vector<6>(f, "f"));
      },
      py::arg("nu"), py::arg("f"),
      "Force cross product nu x* f = [w x f; v x f + w x m], [force; moment] (6,); "
      "C(nu) nu = nu x* (M nu) in Eq. (3).");
  m.def(
      "coriolis_matrix",
      [](const ArrayD& M, const ArrayD& nu) {
        return coriolis_matrix(to_matrix<6, 6>(M, "M"), to_vector<6>(nu, "nu"));
      },
      py::arg("M"), py::arg("nu"),
      "Skew-symmetric Coriolis matrix C(nu) (6, 6) of Eq. (3) for a symmetric inertia M (6, 6), "
      "C(nu) nu = nu x* (M nu) [Fossen1994].");
  m.def(
      "shift_inertia",
      [](const ArrayD& M_c, const ArrayD& r_c) {
        return shift_inertia(to_matrix<6, 6>(M_c, "M_c"), to_vector<3>(r_c, "r_c"));
      },
      py::arg("M_c"), py::arg("r_c"),
      "6x6 inertia M_c given at the point r_c (3,) [m] moved to the origin: X^T M_c X (6, 6).");
}
