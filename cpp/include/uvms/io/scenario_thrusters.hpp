#pragma once
/// @file
/// The optional `thrusters:` section of a scenario file (io/scenario.hpp calls these):
///
///   thrusters:
///     layout: bluerov2_heavy            # a named layout ('ideal', 'bluerov2_heavy'), or
///     layout: {name, thrusters: [{name, position[3], axis[3], max_forward, max_reverse,
///              dead_band?, time_constant?}, ...]}   # body frame, x forward, z down [m, N, s]
///     allocator?: {dof_weights[6]?, regularization?, thrust_weights[N]?, preferred_thrust[N]?,
///                  max_iterations?, warm_start?, limit_tolerance?}
///     adaptation_follows_allocation?: true
///     faults?: [{thruster, time, state: failed|stuck|degraded|healthy, stuck_thrust?,
///               efficiency?, allocator_informed?: true}, ...]
///
/// The reader and writer are templates on io/scenario.hpp's ScenarioReader / ScenarioWriter,
/// so that this header needs nothing from it. ThrusterConfig::validate runs on the result.

#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>

#include "uvms/model/thrusters.hpp"
#include "uvms/sim/thruster_loop.hpp"

namespace uvms::detail {

template <typename Reader>
Thruster read_thruster(const Reader& rd, const YAML::Node& n, const std::string& p) {
  rd.check_map(n, p, {"name", "position", "axis", "max_forward", "max_reverse"},
               {"dead_band", "time_constant"});
  Thruster t;
  t.name = rd.string(n["name"], p + ".name");
  t.position = rd.template fixed<3>(n["position"], p + ".position");
  t.axis = rd.template fixed<3>(n["axis"], p + ".axis");
  t.max_forward = rd.number(n["max_forward"], p + ".max_forward");
  t.max_reverse = rd.number(n["max_reverse"], p + ".max_reverse");
  if (n["dead_band"]) t.dead_band = rd.number(n["dead_band"], p + ".dead_band");
  if (n["time_constant"]) t.time_constant = rd.number(n["time_constant"], p + ".time_constant");
  return t;
}

template <typename Reader>
ThrusterConfig read_thrusters(const Reader& rd, const YAML::Node& s) {
  const std::string p = "thrusters";
  rd.check_map(s, p, {"layout"}, {"allocator", "adaptation_follows_allocation", "faults"});
  ThrusterConfig c;
  const YAML::Node& L = s["layout"];
  if (L.IsScalar()) {
    rd.prefixed(p + ".", [&] { c.layout = thruster_layout(rd.string(L, p + ".layout")); });
  } else {
    rd.check_map(L, p + ".layout", {"name", "thrusters"});
    c.layout.name = rd.string(L["name"], p + ".layout.name");
    const YAML::Node& ts = L["thrusters"];
    if (!ts.IsSequence()) rd.fail_node(p + ".layout.thrusters", "must be a list", ts);
    for (std::size_t k = 0; k < ts.size(); ++k)
      c.layout.thrusters.push_back(
          read_thruster(rd, ts[k], p + ".layout.thrusters[" + std::to_string(k) + "]"));
  }
  const int n = c.layout.size();
  if (const YAML::Node& a = s["allocator"]) {
    const std::string q = p + ".allocator";
    rd.check_map(a, q, {},
                 {"dof_weights", "regularization", "thrust_weights", "preferred_thrust",
                  "max_iterations", "warm_start", "limit_tolerance"});
    AllocatorConfig& ac = c.allocator;
    if (a["dof_weights"])
      ac.dof_weights = rd.template fixed<6>(a["dof_weights"], q + ".dof_weights");
    if (a["regularization"])
      ac.regularization = rd.number(a["regularization"], q + ".regularization");
    if (a["thrust_weights"])
      ac.thrust_weights = rd.vector(a["thrust_weights"], q + ".thrust_weights", n);
    if (a["preferred_thrust"])
      ac.preferred_thrust = rd.vector(a["preferred_thrust"], q + ".preferred_thrust", n);
    if (a["max_iterations"])
      ac.max_iterations = rd.integer(a["max_iterations"], q + ".max_iterations", 0, 100000);
    if (a["warm_start"]) ac.warm_start = rd.boolean(a["warm_start"], q + ".warm_start");
    if (a["limit_tolerance"])
      ac.limit_tolerance = rd.number(a["limit_tolerance"], q + ".limit_tolerance");
  }
  if (s["adaptation_follows_allocation"])
    c.adaptation_follows_allocation =
        rd.boolean(s["adaptation_follows_allocation"], p + ".adaptation_follows_allocation");
  if (const YAML::Node& fs = s["faults"]) {
    if (!fs.IsSequence()) rd.fail_node(p + ".faults", "must be a list", fs);
    for (std::size_t k = 0; k < fs.size(); ++k) {
      const std::string q = p + ".faults[" + std::to_string(k) + "]";
      const YAML::Node& f = fs[k];
      rd.check_map(f, q, {"thruster", "time", "state"},
                   {"stuck_thrust", "efficiency", "allocator_informed"});
      ThrusterFault tf;
      tf.thruster = rd.integer(f["thruster"], q + ".thruster", 0, kMaxThrusters - 1);
      tf.time = rd.number(f["time"], q + ".time");
      rd.prefixed("", [&] {
        tf.health.state =
            health_state_from_string(rd.string(f["state"], q + ".state"), q + ".state");
      });
      if (f["stuck_thrust"])
        tf.health.stuck_thrust = rd.number(f["stuck_thrust"], q + ".stuck_thrust");
      if (f["efficiency"]) tf.health.efficiency = rd.number(f["efficiency"], q + ".efficiency");
      if (f["allocator_informed"])
        tf.allocator_informed = rd.boolean(f["allocator_informed"], q + ".allocator_informed");
      c.faults.push_back(tf);
    }
  }
  rd.prefixed("", [&] { c.validate(); });
  return c;
}

inline bool same_layout(const ThrusterLayout& a, const ThrusterLayout& b) {
  if (a.name != b.name || a.size() != b.size()) return false;
  for (int i = 0; i < a.size(); ++i) {
    const Thruster &s = a.thrusters[i], &t = b.thrusters[i];
    if (s.name != t.name || s.position != t.position || s.axis != t.axis ||
        s.max_forward != t.max_forward || s.max_reverse != t.max_reverse ||
        s.dead_band != t.dead_band || s.time_constant != t.time_constant)
      return false;
  }
  return true;
}

inline bool same_vectorx(const VectorX& a, const VectorX& b) {
  return a.size() == b.size() && (a.array() == b.array()).all();
}

/// Exact equality of two thruster configurations.
inline bool same_thrusters(const ThrusterConfig& a, const ThrusterConfig& b) {
  const AllocatorConfig &x = a.allocator, &y = b.allocator;
  if (!same_layout(a.layout, b.layout) || x.dof_weights != y.dof_weights ||
      x.regularization != y.regularization || !same_vectorx(x.thrust_weights, y.thrust_weights) ||
      !same_vectorx(x.preferred_thrust, y.preferred_thrust) ||
      x.max_iterations != y.max_iterations || x.warm_start != y.warm_start ||
      x.limit_tolerance != y.limit_tolerance ||
      a.adaptation_follows_allocation != b.adaptation_follows_allocation ||
      a.faults.size() != b.faults.size())
    return false;
  for (std::size_t k = 0; k < a.faults.size(); ++k) {
    const ThrusterFault &f = a.faults[k], &g = b.faults[k];
    if (f.thruster != g.thruster || f.time != g.time || f.health != g.health ||
        f.allocator_informed != g.allocator_informed)
      return false;
  }
  return true;
}

/// Writes the `thrusters:` section (nothing for the default, ideal configuration).
template <typename Writer>
void write_thrusters(Writer& w, const ThrusterConfig& c) {
  const ThrusterConfig none;
  if (same_thrusters(c, none)) return;
  w.blank();
  w.comment(0, "--- thrusters (sim/thruster_loop.hpp): body frame x forward, z down [m, N, s] --");
  w.key(0, "thrusters");
  const bool named = c.layout.ideal() || same_layout(c.layout, bluerov2_heavy_thrusters());
  if (named) {
    w.scalar(2, "layout", c.layout.name, "a named layout");
  } else {
    w.key(2, "layout");
    w.scalar(4, "name", c.layout.name);
    w.key(4, "thrusters");
    for (const Thruster& t : c.layout.thrusters) {
      w.item(6);
      w.scalar(8, "name", t.name);
      w.vec(8, "position", t.position, "[m]");
      w.vec(8, "axis", t.axis, "direction of a positive thrust");
      w.num(8, "max_forward", t.max_forward, "[N]");
      w.num(8, "max_reverse", t.max_reverse, "[N], magnitude");
      w.num(8, "dead_band", t.dead_band, "[N]");
      w.num(8, "time_constant", t.time_constant, "rotor lag [s]");
    }
  }
  const AllocatorConfig& a = c.allocator;
  w.key(2, "allocator");
  w.vec(4, "dof_weights", a.dof_weights, "W_v [force; moment]");
  w.num(4, "regularization", a.regularization, "eps");
  if (a.thrust_weights.size() > 0) w.vec(4, "thrust_weights", a.thrust_weights, "W_u");
  if (a.preferred_thrust.size() > 0) w.vec(4, "preferred_thrust", a.preferred_thrust, "u_p [N]");
  w.scalar(4, "max_iterations", std::to_string(a.max_iterations), "<= 0: 3 N + 6");
  w.scalar(4, "warm_start", a.warm_start ? "true" : "false");
  w.num(4, "limit_tolerance", a.limit_tolerance, "relative");
  w.scalar(2, "adaptation_follows_allocation", c.adaptation_follows_allocation ? "true" : "false",
           "limited DOFs count as saturation for Eq. (16)");
  if (!c.faults.empty()) {
    w.key(2, "faults");
    for (const ThrusterFault& f : c.faults) {
      w.item(4);
      w.scalar(6, "thruster", std::to_string(f.thruster), "index 0..N-1");
      w.num(6, "time", f.time, "[s]");
      w.scalar(6, "state", to_string(f.health.state));
      if (f.health.state == ThrusterHealth::State::stuck)
        w.num(6, "stuck_thrust", f.health.stuck_thrust, "[N]");
      if (f.health.state == ThrusterHealth::State::degraded)
        w.num(6, "efficiency", f.health.efficiency);
      w.scalar(6, "allocator_informed", f.allocator_informed ? "true" : "false");
    }
  }
}

}  // namespace uvms::detail
