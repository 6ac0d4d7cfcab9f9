#pragma once
/// @file
/// The optional `thrusters:` section of a scenario file, driven by the field tables of
/// ThrusterConfig, ThrusterLayout, Thruster, AllocatorConfig, ThrusterFault and ThrusterHealth
/// (uvms/fields.hpp):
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
/// Only two things are not generic: the layout may be given by name, and a fault's entry holds
/// its health's fields. The reader and writer are templates on io/scenario_reader.hpp's
/// ScenarioReader and io/scenario_writer.hpp's ScenarioWriter, so that this header needs
/// nothing from them. ThrusterConfig::validate runs on the result.

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "uvms/fields.hpp"
#include "uvms/model/thrusters.hpp"
#include "uvms/sim/thruster_loop.hpp"

namespace uvms::detail {

/// Keys of T's table that are not custom() (the extra keys of an entry shared with another
/// struct).
template <class T>
std::vector<std::string> table_keys(Presence presence) {
  std::vector<std::string> k;
  for_each_field<T>([&](const auto& f) {
    const bool required = f.rule.presence == Presence::Required;
    if (!f.rule.custom && required == (presence == Presence::Required)) k.push_back(f.name);
  });
  return k;
}

template <typename Reader>
ThrusterConfig read_thrusters(const Reader& rd, const YAML::Node& s) {
  const std::string p = "thrusters";
  ThrusterConfig c;
  rd.read_struct(s, p, c);  // allocator, adaptation_follows_allocation; keys checked
  const YAML::Node L = s["layout"];
  if (L.IsScalar()) {
    rd.prefixed(p + ".", [&] { c.layout = thruster_layout(rd.string(L, p + ".layout")); });
  } else {
    rd.read_value(L, p + ".layout", FieldRule{}, c.layout);
  }
  if (const YAML::Node fs = s["faults"]) {
    if (!fs.IsSequence()) rd.fail_node(p + ".faults", "must be a list", fs);
    const auto h_req = table_keys<ThrusterHealth>(Presence::Required);
    const auto h_opt = table_keys<ThrusterHealth>(Presence::Optional);
    const auto f_req = table_keys<ThrusterFault>(Presence::Required);
    const auto f_opt = table_keys<ThrusterFault>(Presence::Optional);
    for (std::size_t k = 0; k < fs.size(); ++k) {
      const std::string q = p + ".faults[" + std::to_string(k) + "]";
      if (fs[k].IsMap() && fs[k]["health"])
        rd.fail_node(q + ".health",
                     "unknown key (give state, stuck_thrust, efficiency in the entry)",
                     fs[k]["health"]);
      ThrusterFault tf;
      rd.read_struct(fs[k], q, tf, h_req, h_opt);
      rd.read_struct(fs[k], q, tf.health, f_req, f_opt);
      c.faults.push_back(tf);
    }
  }
  rd.prefixed("", [&] { c.validate(); });
  return c;
}

/// Exact equality of two thruster configurations (by their tables).
inline bool same_thrusters(const ThrusterConfig& a, const ThrusterConfig& b) {
  return same_fields(a, b);
}

/// Writes the value of the `thrusters:` key (a mapping); the caller omits the default, ideal one.
template <typename Writer>
void write_thrusters(Writer& w, YAML::Emitter& e, const ThrusterConfig& c) {
  e << YAML::BeginMap;
  e << YAML::Key << "layout" << YAML::Value;
  if (c.layout.ideal() || same_fields(c.layout, bluerov2_heavy_thrusters())) {
    e << c.layout.name << YAML::Comment("a named layout");
  } else {
    w.value(c.layout);
  }
  const ThrusterConfig none;
  for_each_field<ThrusterConfig>([&](const auto& f) {
    if (f.rule.custom) return;
    if (f.rule.presence == Presence::Optional && same_fields(c.*(f.member), none.*(f.member)))
      return;
    w.member(c, f);
  });
  if (!c.faults.empty()) {
    e << YAML::Key << "faults" << YAML::Value << YAML::BeginSeq;
    for (const ThrusterFault& tf : c.faults) {
      e << YAML::Flow << YAML::BeginMap;
      const ThrusterFault df;
      const ThrusterHealth dh;
      for_each_field<ThrusterFault>([&](const auto& f) {
        if (f.rule.custom) {  // the health's fields, in the fault's entry
          for_each_field<ThrusterHealth>([&](const auto& g) {
            if (g.rule.presence == Presence::Optional &&
                same_fields(tf.health.*(g.member), dh.*(g.member)))
              return;
            w.member(tf.health, g, true);
          });
          return;
        }
        if (f.rule.presence == Presence::Optional && same_fields(tf.*(f.member), df.*(f.member)))
          return;
        w.member(tf, f, true);
      });
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
  }
  e << YAML::EndMap;
}

}  // namespace uvms::detail
