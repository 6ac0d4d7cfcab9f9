/// @file
/// Bindings of cpp/include/uvms/model/thrusters.hpp and control/allocation.hpp: thruster layouts
/// (B built from the geometry), thruster health, the plant's thruster model and the
/// box-constrained allocator with its per-call report and the layout analysis (rank, capacity).
/// Attributes follow bind_fields.hpp (live struct and list views, read-only array copies). A bad
/// argument raises ValueError naming the field and the value.

#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "bind_fields.hpp"
#include "bind_util.hpp"
#include "uvms/control/allocation.hpp"
#include "uvms/model/thrusters.hpp"
#include "uvms/sim/thruster_loop.hpp"

using uvms::bind::ArrayD;
using uvms::bind::to_numpy;
using uvms::bind::to_vector;
using uvms::bind::to_vectorx;

namespace uvms::bind {

void retire_members(ThrusterLayout& l) { retire_views(l.thrusters); }
void retire_members(ThrusterConfig& c) {
  retire_members(c.layout);
  retire_views(c.faults);
}

}  // namespace uvms::bind

namespace thrusters_binding {

using namespace uvms;

py::array_t<double> matrix_to_numpy(const Eigen::Ref<const MatrixX>& M) {
  py::array_t<double> a({M.rows(), M.cols()});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) r(i, j) = M(i, j);
  return a;
}

std::vector<bool> bits(std::uint32_t mask, int n) {
  std::vector<bool> v(n);
  for (int i = 0; i < n; ++i) v[i] = ((mask >> i) & 1u) != 0;
  return v;
}

ThrusterHealthMask health_or_default(const py::object& h, int n) {
  if (h.is_none()) return ThrusterHealthMask(n);
  try {
    return h.cast<ThrusterHealthMask>();
  } catch (const py::cast_error&) {
    throw py::type_error("health: must be a list of ThrusterHealth or None (got " +
                         std::string(py::repr(h)) + ")");
  }
}

}  // namespace thrusters_binding

using namespace thrusters_binding;

void bind_thrusters(py::module_& m) {
  py::class_<Thruster> th(m, "Thruster",
                          "One thruster: position and axis in the body frame (x forward, z "
                          "down), asymmetric limits [N], dead band [N], rotor time constant [s].");
  th.def(
      py::init([](const std::string& name, const ArrayD& position, const ArrayD& axis,
                  double max_forward, double max_reverse, double dead_band, double time_constant) {
        Thruster t;
        t.name = name;
        t.position = to_vector<3>(position, "position");
        t.axis = to_vector<3>(axis, "axis");
        t.max_forward = max_forward;
        t.max_reverse = max_reverse;
        t.dead_band = dead_band;
        t.time_constant = time_constant;
        ThrusterLayout one;
        one.thrusters.push_back(t);
        try {
          one.validate();
        } catch (const std::invalid_argument& e) {
          // "thrusters[0].axis: ..." → "axis: ..."
          std::string msg = e.what();
          const std::string pre = "thrusters[0].";
          if (msg.rfind(pre, 0) == 0) msg = msg.substr(pre.size());
          throw std::invalid_argument(msg);
        }
        return t;
      }),
      py::arg("name"), py::arg("position"), py::arg("axis"), py::arg("max_forward") = 50.0,
      py::arg("max_reverse") = 40.0, py::arg("dead_band") = 0.0, py::arg("time_constant") = 0.0);
  uvms::bind::bind_fields(th);
  uvms::bind::bind_list_view<Thruster>(m, "ThrusterList", "Thruster");
  uvms::bind::def_copy(th);
  th.def("__repr__", [](const Thruster& t) { return "Thruster('" + t.name + "')"; });

  py::class_<ThrusterLayout> tl(m, "ThrusterLayout",
                                "A vehicle's thrusters; none = the ideal 6-DOF actuator "
                                "('ideal', the paper's case study).");
  tl.def(py::init([](const std::string& name, const std::vector<Thruster>& thrusters) {
           ThrusterLayout L;
           L.name = name;
           L.thrusters = thrusters;
           L.validate();
           return L;
         }),
         py::arg("name") = "ideal", py::arg("thrusters") = std::vector<Thruster>{});
  uvms::bind::bind_fields(tl);
  uvms::bind::def_copy(tl);
  tl.def_property_readonly("ideal", &ThrusterLayout::ideal);
  tl.def("__len__", &ThrusterLayout::size);
  tl.def("validate", &ThrusterLayout::validate, "ValueError naming thrusters[i].<field>.");
  m.def(
      "allocation_matrix",
      [](const ThrusterLayout& L) { return matrix_to_numpy(allocation_matrix(L)); },
      py::arg("layout"), "B = [d; r x d] (6, N) of a layout, built from its geometry.");
  m.def("bluerov2_heavy_thrusters", &bluerov2_heavy_thrusters,
        "The BlueROV2 Heavy's 8 T200 (ArduSub numbering and signs; sources in the C++ header).");
  m.def(
      "thruster_layout", [](const std::string& name) { return thruster_layout(name); },
      py::arg("name"), "'ideal' or 'bluerov2_heavy'.");

  py::enum_<ThrusterHealth::State>(m, "ThrusterState", "Health state of a thruster.")
      .value("healthy", ThrusterHealth::State::healthy)
      .value("failed", ThrusterHealth::State::failed)
      .value("stuck", ThrusterHealth::State::stuck)
      .value("degraded", ThrusterHealth::State::degraded);
  py::class_<ThrusterHealth> hl(m, "ThrusterHealth",
                                "Health of one thruster: healthy, failed (bounds [0, 0]), stuck "
                                "(at stuck_thrust) or degraded (efficiency scales its column).");
  hl.def(py::init([](const std::string& state, double stuck_thrust, double efficiency) {
           ThrusterHealth h;
           h.state = health_state_from_string(state);
           h.stuck_thrust = stuck_thrust;
           h.efficiency = efficiency;
           return h;
         }),
         py::arg("state") = "healthy", py::arg("stuck_thrust") = 0.0, py::arg("efficiency") = 1.0);
  hl.def_static("failed", &ThrusterHealth::failed);
  hl.def_static("stuck", &ThrusterHealth::stuck, py::arg("thrust"));
  hl.def_static("degraded", &ThrusterHealth::degraded, py::arg("efficiency"));
  uvms::bind::bind_fields(hl);
  uvms::bind::def_copy(hl);
  hl.def("__eq__", [](const ThrusterHealth& a, const ThrusterHealth& b) { return a == b; });
  hl.def("__repr__", [](const ThrusterHealth& h) {
    return std::string("ThrusterHealth('") + to_string(h.state) + "')";
  });

  py::class_<AllocatorConfig> ac(m, "AllocatorConfig",
                                 "Options of the allocator: min ||W_v (B u - h0)||^2 + eps "
                                 "||W_u (u - u_p)||^2 s.t. u_min <= u <= u_max.");
  ac.def(py::init<>());
  uvms::bind::bind_fields(ac);
  uvms::bind::def_copy(ac);
  ac.def(
      "validate", [](const AllocatorConfig& c, int n) { c.validate(n); }, py::arg("n"),
      "ValueError naming the field for options that do not fit n thrusters.");

  py::class_<ThrusterFault> tf(m, "ThrusterFault",
                               "One thruster fault of a run: from `time` on thruster `thruster` "
                               "has `health`; allocator_informed: the allocator is told.");
  tf.def(py::init<>());
  uvms::bind::bind_fields(tf);
  uvms::bind::bind_list_view<ThrusterFault>(m, "ThrusterFaultList", "ThrusterFault");
  uvms::bind::def_copy(tf);

  py::class_<ThrusterConfig> tc(m, "ThrusterConfig",
                                "The thrusters of a run (Scenario.thrusters; the scenario file's "
                                "thrusters: section): layout, allocator options, faults.");
  tc.def(py::init<>());
  uvms::bind::bind_fields(tc);
  uvms::bind::def_copy(tc);
  tc.def_property_readonly("active", &ThrusterConfig::active,
                           "True when the layout has thrusters (not the ideal actuator).");
  tc.def("validate", &ThrusterConfig::validate, "ValueError naming thrusters.<field>.");

  py::class_<AllocationReport> ar(m, "AllocationReport", "What one Allocator.allocate() did.");
  ar.def_property_readonly("thrust", [](const AllocationReport& r) { return to_numpy(r.thrust); });
  ar.def_property_readonly("demand", [](const AllocationReport& r) { return to_numpy(r.demand); });
  ar.def_property_readonly("achieved",
                           [](const AllocationReport& r) { return to_numpy(r.achieved); });
  ar.def_property_readonly("unallocated",
                           [](const AllocationReport& r) { return to_numpy(r.unallocated); });
  ar.def_property_readonly("thrusters_limited", [](const AllocationReport& r) {
    return bits(r.thrusters_limited, static_cast<int>(r.thrust.size()));
  });
  ar.def_property_readonly("dofs_limited",
                           [](const AllocationReport& r) { return bits(r.dofs_limited, 6); });
  ar.def_readonly("iterations", &AllocationReport::iterations);
  ar.def_readonly("converged", &AllocationReport::converged);
  ar.def_property_readonly("limited", &AllocationReport::limited);

  py::class_<Allocator> al(m, "Allocator",
                           "Box-constrained weighted least-squares allocation by a warm-started "
                           "active-set method (control/allocation.hpp).");
  al.def(py::init<const ThrusterLayout&, const AllocatorConfig&>(), py::arg("layout"),
         py::arg("config") = AllocatorConfig());
  al.def(
      "allocate", [](Allocator& a, const ArrayD& h0) { return a.allocate(to_vector<6>(h0, "h0")); },
      py::arg("h0"), "Allocate h0 (6,) [N, N m]; returns a copy of the report.");
  al.def(
      "set_health", [](Allocator& a, const ThrusterHealthMask& h) { a.set_health(h); },
      py::arg("health"));
  al.def_property_readonly("health", &Allocator::health);
  al.def("reset", &Allocator::reset, "Forget the warm start.");
  al.def_property_readonly(
      "allocation_matrix",
      [](const Allocator& a) { return matrix_to_numpy(a.allocation_matrix()); },
      "B with the allocator's health (6, N).");
  al.def_property_readonly("lower", [](const Allocator& a) { return to_numpy(a.lower()); });
  al.def_property_readonly("upper", [](const Allocator& a) { return to_numpy(a.upper()); });
  al.def_property_readonly("max_iterations", &Allocator::max_iterations);
  al.def_property_readonly("config", &Allocator::config);
  al.def_property_readonly("layout", &Allocator::layout);

  py::class_<LayoutAnalysis> la(m, "LayoutAnalysis", "Rank and capacity of a layout.");
  la.def_readonly("rank", &LayoutAnalysis::rank);
  la.def_property_readonly("singular_values",
                           [](const LayoutAnalysis& a) { return to_numpy(a.singular_values); });
  la.def_property_readonly("lost_directions", [](const LayoutAnalysis& a) {
    return matrix_to_numpy(a.lost_directions);
  });
  la.def_property_readonly("capacity_positive",
                           [](const LayoutAnalysis& a) { return to_numpy(a.capacity_positive); });
  la.def_property_readonly("capacity_negative",
                           [](const LayoutAnalysis& a) { return to_numpy(a.capacity_negative); });
  la.def_property_readonly("dofs_unproducible",
                           [](const LayoutAnalysis& a) { return bits(a.dofs_unproducible, 6); });
  la.def_readonly("message", &LayoutAnalysis::message);
  m.def(
      "analyse_layout",
      [](const ThrusterLayout& L, const py::object& health) {
        return analyse_layout(L, health_or_default(health, L.size()));
      },
      py::arg("layout"), py::arg("health") = py::none(),
      "Rank, lost directions and capacity per DOF under a health mask (default healthy).");

  py::class_<ThrusterBank> tb(m, "ThrusterBank",
                              "The plant's thrusters: clamp, dead band, rotor-speed setpoint, "
                              "exact first-order lag, asymmetric thrust map, wrench B T.");
  tb.def(py::init<const ThrusterLayout&>(), py::arg("layout"));
  tb.def(
      "step",
      [](ThrusterBank& b, const ArrayD& u, double dt) {
        const VectorX v = to_vectorx(u, "u", b.size());
        detail::require_nonnegative("dt", dt);
        return to_numpy(b.step(v, dt));
      },
      py::arg("u"), py::arg("dt"), "One step with thrust commands u (N,); returns B T (6,).");
  tb.def(
      "set_health", [](ThrusterBank& b, const ThrusterHealthMask& h) { b.set_health(h); },
      py::arg("health"));
  tb.def("reset", &ThrusterBank::reset);
  tb.def_property_readonly("rotor_speed",
                           [](const ThrusterBank& b) { return to_numpy(b.rotor_speed()); });
  tb.def_property_readonly("thrust", [](const ThrusterBank& b) { return to_numpy(b.thrust()); });
  tb.def_property_readonly("wrench", [](const ThrusterBank& b) { return to_numpy(b.wrench()); });
}
