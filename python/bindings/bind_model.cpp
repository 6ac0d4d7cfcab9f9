/// @file
/// Bindings of cpp/include/uvms/model/: the body parameters and hydrodynamics of Eq. (3), the
/// serial chain of Sec. 2 (ChainParameters, ChainModel, State) and the Sec. 4 case study.
///
/// Plain-data structs check shapes on assignment and accept any values; ChainModel(params) and
/// validate_state() check the values and raise ValueError naming the field. Their attributes
/// follow the rule of bind_fields.hpp: struct and list attributes (ChainParameters.vehicle,
/// .links) are live views of their owner, array attributes are read-only copies.

#include <pybind11/typing.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bind_fields.hpp"
#include "bind_util.hpp"
#include "uvms/model/body.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/hydrodynamics.hpp"
#include "uvms/model/paper.hpp"
#include "uvms/model/rigid_body.hpp"

using uvms::bind::ArrayD;
using uvms::bind::field;
using uvms::bind::Finite;
using uvms::bind::to_matrix;
using uvms::bind::to_vector;
using uvms::bind::to_vectorx;

namespace {

using namespace uvms;

using OptArray = std::optional<ArrayD>;
using JointTypeLike = py::typing::Union<JointType, py::str>;

/// JointType from the enum or from 'revolute' / 'prismatic'; ValueError naming `field` otherwise.
JointType joint_type_from(const py::handle& h, const std::string& field) {
  if (py::isinstance<JointType>(h)) return h.cast<JointType>();
  if (py::isinstance<py::str>(h)) {
    const auto s = h.cast<std::string>();
    if (s == "revolute") return JointType::Revolute;
    if (s == "prismatic") return JointType::Prismatic;
    throw std::invalid_argument(field +
                                ": must be JointType.Revolute / 'revolute' or "
                                "JointType.Prismatic / 'prismatic' (got '" +
                                s + "')");
  }
  throw py::type_error(field + ": must be a JointType or a str (got " +
                       std::string(py::str(py::type::of(h).attr("__name__"))) + ")");
}

const BodyModel& checked_body(const ChainModel& model, int i) {
  if (i < 0 || i > model.n_links())
    throw py::index_error("i: body index must be in [0, " + std::to_string(model.n_links()) +
                          "] (got " + std::to_string(i) + ")");
  return model.body(i);
}

void check_joint_index(const ChainModel& model, int i) {
  if (i < 1 || i > model.n_links())
    throw py::index_error("i: joint index must be in [1, " + std::to_string(model.n_links()) +
                          "] (got " + std::to_string(i) + ")");
}

std::string state_repr(const State& x) {
  return "State(p0_W=" + detail::format_value(x.p0_W) + ", Q0=" + detail::format_value(x.Q0) +
         ", nu0=" + detail::format_value(x.nu0) + ", q=" + detail::format_value(x.q) +
         ", qdot=" + detail::format_value(x.qdot) + ")";
}

}  // namespace

void bind_model(py::module_& m) {
  using namespace uvms;

  // --- hydrodynamics.hpp ---------------------------------------------------------------------
  py::class_<Environment> env(m, "Environment",
                              "The water: density rho [kg/m^3] (0 = dry), gravity g [m/s^2] and "
                              "a constant current current_W (3,) [m/s] (inertial, Sec. 2).");
  env.def(py::init([](double rho, double g, const OptArray& current_W) {
            Environment e;
            e.rho = rho;
            e.g = g;
            if (current_W) e.current_W = to_vector<3>(*current_W, "current_W", Finite::Allow);
            return e;
          }),
          py::kw_only(), py::arg("rho") = 1000.0, py::arg("g") = 9.81,
          py::arg("current_W") = py::none(), "Environment (current_W None: no current).");
  uvms::bind::bind_fields(env);
  uvms::bind::def_copy(env);

  py::class_<Damping> damp(m, "Damping",
                           "Damping of one body at the point r_D: D_lin (6, 6), diagonal "
                           "quadratic D_quad (6,), isotropic drag_norm [N s^2/m^2] (Eq. (3)).");
  damp.def(py::init([](const OptArray& D_lin, const OptArray& D_quad, double drag_norm,
                       const OptArray& r_D) {
             Damping d;
             if (D_lin) d.D_lin = to_matrix<6, 6>(*D_lin, "D_lin", Finite::Allow);
             if (D_quad) d.D_quad = to_vector<6>(*D_quad, "D_quad", Finite::Allow);
             d.drag_norm = drag_norm;
             if (r_D) d.r_D = to_vector<3>(*r_D, "r_D", Finite::Allow);
             return d;
           }),
           py::kw_only(), py::arg("D_lin") = py::none(), py::arg("D_quad") = py::none(),
           py::arg("drag_norm") = 0.0, py::arg("r_D") = py::none(),
           "Damping (None entries: zero).");
  uvms::bind::bind_fields(damp);
  uvms::bind::def_copy(damp);

  m.def(
      "relative_twist",
      [](const ArrayD& nu, const ArrayD& R_W, const ArrayD& current_W) {
        return relative_twist(to_vector<6>(nu, "nu"), to_matrix<3, 3>(R_W, "R_W"),
                              to_vector<3>(current_W, "current_W"));
      },
      py::arg("nu"), py::arg("R_W"), py::arg("current_W"),
      "Relative twist nu_r = nu - [R^T v_c; 0] (Sec. 2); nu (6,), R_W (3, 3), current_W (3,) "
      "[m/s] -> (6,).");
  m.def(
      "damping_wrench",
      [](const Damping& d, const ArrayD& nu_rel) {
        return damping_wrench(d, to_vector<6>(nu_rel, "nu_rel"));
      },
      py::arg("d"), py::arg("nu_rel"),
      "Damping wrench -D(nu_r) nu_r of Eq. (3) about the body origin; nu_rel (6,) -> (6,) "
      "[N, N m].");
  m.def(
      "restoring_wrench",
      [](const ArrayD& R_W, double weight, double buoyancy, const ArrayD& r_G, const ArrayD& r_B) {
        return restoring_wrench(to_matrix<3, 3>(R_W, "R_W"),
                                uvms::bind::to_finite(weight, "weight"),
                                uvms::bind::to_finite(buoyancy, "buoyancy"),
                                to_vector<3>(r_G, "r_G"), to_vector<3>(r_B, "r_B"));
      },
      py::arg("R_W"), py::arg("weight"), py::arg("buoyancy"), py::arg("r_G"), py::arg("r_B"),
      "Restoring wrench -g(R) of Eq. (3): [(W - B) R^T z; (W r_G - B r_B) x R^T z] (6,) "
      "[N, N m].");

  // --- rigid_body.hpp --------------------------------------------------------------------------
  m.def(
      "rigid_body_mass_matrix",
      [](double mass, const ArrayD& r_G, const ArrayD& I_G) {
        return rigid_body_mass_matrix(uvms::bind::to_finite(mass, "mass"), to_vector<3>(r_G, "r_G"),
                                      to_matrix<3, 3>(I_G, "I_G"));
      },
      py::arg("mass"), py::arg("r_G"), py::arg("I_G"),
      "Rigid-body inertia M_RB (6, 6) about the body origin (Eq. (3)) from mass [kg], r_G (3,) "
      "[m], I_G (3, 3) [kg m^2] about the CoG.");

  // --- body.hpp --------------------------------------------------------------------------------
  py::class_<BodyParameters> body(
      m, "BodyParameters",
      "Parameters of one body of Eq. (3) in its frame: mass [kg], r_G (3,) [m], I_G (3, 3) about "
      "the CoG [kg m^2], volume [m^3], r_B (3,) [m], added mass M_A (6, 6), damping.");
  body.def(py::init([](const std::string& name, double mass, const OptArray& r_G,
                       const OptArray& I_G, double volume, const OptArray& r_B, const OptArray& M_A,
                       const std::optional<Damping>& damping) {
             BodyParameters b;
             b.name = name;
             b.mass = mass;
             if (r_G) b.r_G = to_vector<3>(*r_G, "r_G", Finite::Allow);
             if (I_G) b.I_G = to_matrix<3, 3>(*I_G, "I_G", Finite::Allow);
             b.volume = volume;
             if (r_B) b.r_B = to_vector<3>(*r_B, "r_B", Finite::Allow);
             if (M_A) b.M_A = to_matrix<6, 6>(*M_A, "M_A", Finite::Allow);
             if (damping) b.damping = *damping;
             return b;
           }),
           py::kw_only(), py::arg("name") = "body", py::arg("mass") = 1.0,
           py::arg("r_G") = py::none(), py::arg("I_G") = py::none(), py::arg("volume") = 1e-3,
           py::arg("r_B") = py::none(), py::arg("M_A") = py::none(),
           py::arg("damping") = py::none(),
           "Body parameters (None entries: the C++ defaults, zero vectors, I_G = I, M_A = 0).")
      .def("validate", &BodyParameters::validate, py::arg("prefix"),
           "Raise ValueError naming prefix.field for any bad entry (called by ChainModel).");
  uvms::bind::bind_fields(body);
  uvms::bind::def_copy(body);

  py::class_<BodyModel>(m, "BodyModel",
                        "A validated body of a ChainModel (read-only view: arrays are copies).")
      .def_property_readonly(
          "params", [](const BodyModel& b) { return b.params; }, "Its parameters. A copy.")
      .def_property_readonly(
          "M_RB", [](const BodyModel& b) -> Matrix6 { return b.M_RB; },
          "Rigid-body inertia about the origin (6, 6). A copy.")
      .def_property_readonly(
          "M", [](const BodyModel& b) -> Matrix6 { return b.M; },
          "M_RB + M_A (6, 6): the inertia M_i of Eq. (3). A copy.")
      .def_property_readonly(
          "weight", [](const BodyModel& b) { return b.weight; }, "Weight W = m g [N].")
      .def_property_readonly(
          "buoyancy", [](const BodyModel& b) { return b.buoyancy; }, "Buoyancy B = rho V g [N].")
      .def("restoring_parameters", &BodyModel::restoring_parameters,
           "True 9 parameters of the regressor of Eq. (14) with no current: "
           "[W r_G - B r_B; (B - W) z; 0] (9,).")
      .def(
          "bias",
          [](const BodyModel& b, const ArrayD& nu, const ArrayD& R_W, const ArrayD& current_W) {
            return b.bias(to_vector<6>(nu, "nu"), to_matrix<3, 3>(R_W, "R_W"),
                          to_vector<3>(current_W, "current_W"));
          },
          py::arg("nu"), py::arg("R_W"), py::arg("current_W"),
          "Bias wrench b(nu, R) of Eq. (3) (everything but M nu_dot) (6,) [N, N m]; nu (6,), "
          "R_W (3, 3), current_W (3,) [m/s].")
      .def(
          "kinetic_energy",
          [](const BodyModel& b, const ArrayD& nu, const ArrayD& R_W, const ArrayD& current_W) {
            return b.kinetic_energy(to_vector<6>(nu, "nu"), to_matrix<3, 3>(R_W, "R_W"),
                                    to_vector<3>(current_W, "current_W"));
          },
          py::arg("nu"), py::arg("R_W"), py::arg("current_W"),
          "Kinetic energy 1/2 nu^T M_RB nu + 1/2 nu_r^T M_A nu_r [J].");

  // --- chain.hpp -------------------------------------------------------------------------------
  py::enum_<JointType>(m, "JointType",
                       "Joint kind: Revolute adds q to the DH angle theta, Prismatic to d.")
      .value("Revolute", JointType::Revolute)
      .value("Prismatic", JointType::Prismatic);

  py::class_<JointParameters>(
      m, "JointParameters",
      "One standard-DH joint, A_i = Rz(theta + q) Tz(d) Tx(a) Rx(alpha) (revolute; prismatic "
      "adds q to d): a [m], alpha [rad], d [m], theta [rad], viscous friction >= 0.")
      .def(py::init([](const JointTypeLike& type, double a, double alpha, double d, double theta,
                       double friction) {
             JointParameters j;
             j.type = joint_type_from(type, "type");
             j.a = a;
             j.alpha = alpha;
             j.d = d;
             j.theta = theta;
             j.friction = friction;
             return j;
           }),
           py::kw_only(), py::arg_v("type", JointType::Revolute, "JointType.Revolute"),
           py::arg("a") = 0.0, py::arg("alpha") = 0.0, py::arg("d") = 0.0, py::arg("theta") = 0.0,
           py::arg("friction") = 0.0,
           "Joint parameters; type a JointType or 'revolute' / 'prismatic'.")
      .def_property(
          "type", [](const JointParameters& j) { return j.type; },
          [](JointParameters& j, const JointTypeLike& t) {
            j.type = joint_type_from(t, "JointParameters.type");
          },
          "JointType (assign a JointType or 'revolute' / 'prismatic').");
  auto joint = py::reinterpret_borrow<py::class_<JointParameters>>(m.attr("JointParameters"));
  uvms::bind::bind_fields(joint, {"type"});  // type: above, a JointType or its name
  uvms::bind::def_copy(joint);

  uvms::bind::bind_list_view<JointParameters>(m, "JointParametersList", "JointParameters");
  uvms::bind::bind_list_view<BodyParameters>(m, "BodyParametersList", "BodyParameters");

  py::class_<ChainParameters> chain(
      m, "ChainParameters",
      "Everything that defines a UVMS (Sec. 2), as plain data: vehicle (body 0), mount (DH frame "
      "0 in the vehicle frame), joints and links (1..n), tool (frame n+1 in frame n), "
      "environment, name.");
  chain.def(py::init([](const std::string& name, const std::optional<Environment>& environment,
                        const std::optional<BodyParameters>& vehicle,
                        const std::optional<Transform>& mount,
                        const std::optional<std::vector<JointParameters>>& joints,
                        const std::optional<std::vector<BodyParameters>>& links,
                        const std::optional<Transform>& tool) {
              ChainParameters p;
              p.name = name;
              if (environment) p.environment = *environment;
              if (vehicle) p.vehicle = *vehicle;
              if (mount) p.mount = *mount;
              if (joints) p.joints = *joints;
              if (links) p.links = *links;
              if (tool) p.tool = *tool;
              return p;
            }),
            py::kw_only(), py::arg("name") = "uvms", py::arg("environment") = py::none(),
            py::arg("vehicle") = py::none(), py::arg("mount") = py::none(),
            py::arg("joints") = py::none(), py::arg("links") = py::none(),
            py::arg("tool") = py::none(), "Chain parameters (None entries: the C++ defaults).");
  uvms::bind::bind_fields(chain);
  uvms::bind::def_copy(chain);

  m.def(
      "dh_transform",
      [](const JointParameters& j, double q) {
        for (const auto& [name, v] : {std::pair<const char*, double>{"j.a", j.a},
                                      {"j.alpha", j.alpha},
                                      {"j.d", j.d},
                                      {"j.theta", j.theta}})
          detail::require_finite(name, v);
        return dh_transform(j, uvms::bind::to_finite(q, "q"));
      },
      py::arg("j"), py::arg("q"),
      "Standard-DH transform A_i of frame i in frame i-1 at joint value q [rad or m] "
      "(Sec. 2).");

  py::class_<ChainModel>(m, "ChainModel",
                         "The validated, immutable UVMS model of Sec. 2 (vehicle + n links).")
      .def(py::init<const ChainParameters&>(), py::arg("params"),
           "Validate and build; ValueError naming the offending field.")
      .def_property_readonly("n_links", &ChainModel::n_links, "Number of links (joints) n.")
      .def_property_readonly("n_bodies", &ChainModel::n_bodies, "Number of bodies n + 1.")
      .def_property_readonly("nv", &ChainModel::nv, "Dimension 6 + n of zeta, Eq. (6).")
      .def_property_readonly(
          "parameters", [](const ChainModel& c) { return c.parameters(); },
          "The parameters it was built from. A copy.")
      .def_property_readonly(
          "environment", [](const ChainModel& c) { return c.environment(); }, "The water. A copy.")
      .def("body", &checked_body, py::arg("i"), py::return_value_policy::reference_internal,
           "Body i = 0..n (0: vehicle), a read-only view (M, M_RB, weight, buoyancy, ...).")
      .def(
          "joint",
          [](const ChainModel& c, int i) {
            check_joint_index(c, i);
            return c.joint(i);
          },
          py::arg("i"), "Parameters of joint i = 1..n. A copy.")
      .def(
          "joint_axis",
          [](const ChainModel& c, int i) -> Vector6 {
            check_joint_index(c, i);
            return c.joint_axis(i);
          },
          py::arg("i"),
          "Motion axis z_{i-1}^i of joint i = 1..n in frame i as the 6-vector of Eq. (2): "
          "[z x p; z] revolute, [z; 0] prismatic (6,).")
      .def(
          "joint_transform",
          [](const ChainModel& c, int i, double q_i) {
            check_joint_index(c, i);
            return c.joint_transform(i, uvms::bind::to_finite(q_i, "q_i"));
          },
          py::arg("i"), py::arg("q_i"),
          "Transform of frame i in frame i-1 at joint value q_i (mount included for i = 1).");

  py::class_<State> st(m, "State",
                       "State of the floating-base chain (Sec. 2): p0_W (3,) [m], Q0 = [eta, eps] "
                       "(4,), nu0 = [v; w] (6,) body frame, q (n,), qdot (n,). Plain data: arrays "
                       "are copies, shapes checked on assignment, values by validate_state().");
  // One constructor, not two overloads: pybind11 never retries an overload whose arguments are
  // all keyword-only with conversions, so lists would be refused by an overloaded keyword form.
  st.def(py::init([](std::optional<int> n, const OptArray& p0_W, const OptArray& Q0,
                     const OptArray& nu0, const OptArray& q, const OptArray& qdot) {
           if (n) uvms::bind::check_links("n", *n);
           State x;
           if (p0_W) x.p0_W = to_vector<3>(*p0_W, "p0_W", Finite::Allow);
           if (Q0) x.Q0 = to_vector<4>(*Q0, "Q0", Finite::Allow);
           if (nu0) x.nu0 = to_vector<6>(*nu0, "nu0", Finite::Allow);
           // the joint count: n if given, else the length of q or qdot, else 0
           Eigen::Index size = n ? *n : -1;
           if (q) {
             x.q = to_vectorx(*q, "q", size, Finite::Allow);
             size = x.q.size();
           }
           if (qdot) {
             x.qdot = to_vectorx(*qdot, "qdot", size, Finite::Allow);
             size = x.qdot.size();
           }
           if (size < 0) size = 0;
           if (!q) x.q = VectorX::Zero(size);
           if (!qdot) x.qdot = VectorX::Zero(size);
           return x;
         }),
         py::arg("n") = py::none(), py::kw_only(), py::arg("p0_W") = py::none(),
         py::arg("Q0") = py::none(), py::arg("nu0") = py::none(), py::arg("q") = py::none(),
         py::arg("qdot") = py::none(),
         "State(n) is the rest state with n joints (origin, identity attitude); keywords set "
         "entries, missing ones are zero (Q0 identity) and sized like n, q or qdot.")
      .def(
          "copy", [](const State& x) { return x; }, "A copy.")
      .def("__copy__", [](const State& x) { return x; })
      .def(
          "__deepcopy__",
          [](const State& x, const py::typing::Dict<py::int_, py::object>&) { return x; },
          py::arg("memo"))
      .def("__repr__", &state_repr);
  uvms::bind::bind_fields(st);

  m.def("validate_state", &validate_state, py::arg("model"), py::arg("state"),
        "Raise ValueError naming the field if state does not fit model (sizes), is not finite or "
        "Q0 is not unit (1e-6).");

  // --- paper.hpp -------------------------------------------------------------------------------
  m.def(
      "smart3s_link_body",
      [](int k, double rho) {
        if (k < 0) throw std::invalid_argument("k: must be >= 0 (got " + std::to_string(k) + ")");
        detail::require_nonnegative("rho", rho);
        return smart3s_link_body(k, rho);
      },
      py::arg("k"), py::arg("rho"),
      "Link k >= 0 (rows cyclic, 0..5) of the Smart-3S-like arm (Simurv 4.0), simplified drag "
      "(Sec. 4), in "
      "water of density rho [kg/m^3].");
  m.def(
      "nps_auv2_body",
      [](double rho) {
        detail::require_nonnegative("rho", rho);
        return nps_auv2_body(rho);
      },
      py::arg("rho"),
      "The NPS AUV II vehicle at hover (Sec. 4) [Healey1993] in water of density rho >= 0.");
  m.def(
      "nps_auv2_chain_parameters",
      [](int n_links) {
        return nps_auv2_chain_parameters(uvms::bind::check_links("n_links", n_links));
      },
      py::arg("n_links"),
      "NPS AUV II with n_links in [0, 9999] Smart-3S-like links (cyclic); n = 6 is the paper's "
      "arm.");
  m.def("paper_parameters", &paper_parameters,
        "The paper's case study (Sec. 4): NPS AUV II + six-joint arm, current of Eq. (19).");
  m.def("make_dry", &make_dry, py::arg("p"),
        "The dry variant of p: rho = 0, no added mass, damping, current or friction.");
  m.def("parameters_by_name", &parameters_by_name, py::arg("name"),
        "Parameters by name: 'paper', 'paper_dry', 'paper_chain_N', 'paper_chain_N_dry', "
        "'bluerov2_alpha5' (BlueROV2 Heavy + Reach Alpha 5), 'bluerov2_alpha5_dry'.");
}
