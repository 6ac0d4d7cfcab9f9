#pragma once
/// @file
/// Writing scenario files (the format of io/scenario_reader.hpp) on yaml-cpp's emitter, driven by
/// the field tables (uvms/fields.hpp): every field with its description as a comment, optional
/// fields only when they differ from the struct's default. Numbers are written in the shortest
/// form that reads back to the same double (io/yaml_number.hpp), so dump → load is exact.
/// scenario_to_yaml(sc, base, base_path) writes only what differs from another scenario, as a
/// file that starts with `base:`.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "uvms/fields.hpp"
#include "uvms/io/scenario_reader.hpp"
#include "uvms/io/yaml_number.hpp"
#include "uvms/sim/scenario.hpp"

namespace uvms {

namespace detail {
/// Two optional section names are the same.
inline bool same_section(const char* a, const char* b) {
  return a == b || (a && b && std::string(a) == b);
}

/// Emits values by the field tables.
class ScenarioWriter {
 public:
  explicit ScenarioWriter(YAML::Emitter& e) : e_(e) {}

  /// `v` as a YAML value (after a Key/Value pair or as a list entry).
  template <class M>
  void value(const M& v, const FieldRule& r = {}) {
    if constexpr (std::is_same_v<M, double>) {
      e_ << yaml_number(v);
    } else if constexpr (std::is_same_v<M, bool>) {
      e_ << (v ? "true" : "false");
    } else if constexpr (std::is_same_v<M, std::string>) {
      e_ << v;
    } else if constexpr (std::is_same_v<M, int> || std::is_same_v<M, std::uint64_t>) {
      e_ << std::to_string(v);
    } else if constexpr (std::is_enum_v<M>) {
      e_ << enum_name(v);
    } else if constexpr (is_eigen_v<M>) {
      if constexpr (M::ColsAtCompileTime == 1) {
        flow_list(v);
      } else if (diagonal(v)) {
        e_ << YAML::Flow << YAML::BeginMap << YAML::Key << "diagonal" << YAML::Value;
        flow_list(v.diagonal());
        e_ << YAML::EndMap;
      } else {
        e_ << YAML::BeginSeq;
        for (Eigen::Index i = 0; i < v.rows(); ++i) flow_list(v.row(i).transpose());
        e_ << YAML::EndSeq;
      }
    } else if constexpr (is_vector_of<M>::value) {
      if (v.empty()) {
        e_ << YAML::Flow << YAML::BeginSeq << YAML::EndSeq;  // an empty block reads as null
        return;
      }
      e_ << YAML::BeginSeq;
      for (const auto& x : v) value(x, r);
      e_ << YAML::EndSeq;
    } else {
      static_assert(has_fields_v<M>, "value: a type with a field table");
      structure(v, r.flow);
    }
  }

  /// A struct as a mapping (on one line when `flow`).
  template <class T>
  void structure(const T& v, bool flow = false) {
    const T dflt{};
    if (flow) e_ << YAML::Flow;
    e_ << YAML::BeginMap;
    const char* section = nullptr;
    for_each_field<T>([&](const auto& f) {
      if (f.rule.custom || f.rule.in_list) return;
      if (f.rule.presence == Presence::Optional && same_fields(v.*(f.member), dflt.*(f.member)))
        return;
      if (!same_section(f.rule.section, section)) {
        if (section) e_ << YAML::EndMap;
        section = f.rule.section;
        if (section) e_ << YAML::Key << section << YAML::Value << YAML::BeginMap;
      }
      member(v, f, flow);
    });
    if (section) e_ << YAML::EndMap;
    e_ << YAML::EndMap;
  }

  /// Key, value and comment of field f of v.
  template <class T, class F>
  void member(const T& v, const F& f, bool no_comments = false) {
    using M = typename F::Member;
    const bool comment = !no_comments && f.doc[0] != '\0' && !std::is_same_v<M, bool>;
    e_ << YAML::Key << f.name;
    if (block(v.*(f.member))) {
      if (comment) e_ << YAML::Comment(f.doc);
      e_ << YAML::Value;
      if constexpr (is_struct_list_v<M>) {
        list_field(v, f);
      } else {
        value(v.*(f.member), f.rule);
      }
    } else {
      e_ << YAML::Value;
      value(v.*(f.member), f.rule);
      if (comment) e_ << YAML::Comment(f.doc);
    }
  }

  /// Whether value(x) spans several lines (a comment then goes on the key's line).
  template <class M>
  static bool block(const M& x) {
    if constexpr (is_eigen_v<M>) {
      return M::ColsAtCompileTime != 1 && !diagonal(x);
    } else if constexpr (is_vector_of<M>::value) {
      return !x.empty();
    } else {
      return has_fields_v<M>;
    }
  }

 private:
  /// A list of structs (field f of owner v), each entry with the owner's in_list() fields.
  template <class T, class F>
  void list_field(const T& v, const F& f) {
    using E = typename F::Member::value_type;
    const auto& list = v.*(f.member);
    const E dflt{};
    e_ << YAML::BeginSeq;
    for (std::size_t k = 0; k < list.size(); ++k) {
      if (f.rule.flow) {
        value(list[k], f.rule);
        continue;
      }
      e_ << YAML::BeginMap;
      for_each_field<E>([&](const auto& g) {
        if (g.rule.custom || g.rule.in_list) return;
        if (g.rule.presence == Presence::Optional &&
            same_fields(list[k].*(g.member), dflt.*(g.member)))
          return;
        member(list[k], g);
      });
      for_each_field<T>([&](const auto& z) {
        using Z = typename std::decay_t<decltype(z)>::Member;
        if constexpr (is_vector_of<Z>::value) {
          if (!z.rule.in_list || std::string(z.rule.in_list) != f.name) return;
          const auto& zs = v.*(z.member);
          e_ << YAML::Key << z.name << YAML::Value;
          if (k < zs.size()) {
            value(zs[k], z.rule);
          } else {
            value(blank<typename Z::value_type>(), z.rule);
          }
          if (z.doc[0] != '\0') e_ << YAML::Comment(z.doc);
        }
      });
      e_ << YAML::EndMap;
    }
    e_ << YAML::EndSeq;
  }

  template <class D>
  void flow_list(const Eigen::MatrixBase<D>& v) {
    e_ << YAML::Flow << YAML::BeginSeq;
    for (Eigen::Index k = 0; k < v.size(); ++k) e_ << yaml_number(v(k));
    e_ << YAML::EndSeq;
  }

  template <class D>
  static bool diagonal(const Eigen::MatrixBase<D>& M) {
    if (M.rows() != M.cols()) return false;
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      for (Eigen::Index j = 0; j < M.cols(); ++j)
        if (i != j && M(i, j) != 0.0) return false;
    return true;
  }

  YAML::Emitter& e_;
};

/// One top-level key of a scenario file: `key: value` as its own text, for the layout of
/// scenarios/paper.yaml (a rule and a blank line before each section).
template <class F>
std::string emit_top(const char* key, F&& emit_value) {
  YAML::Emitter e;
  e.SetIndent(2);
  e << YAML::BeginMap << YAML::Key << key << YAML::Value;
  ScenarioWriter w(e);
  emit_value(w, e);
  e << YAML::EndMap;
  if (!e.good()) throw std::invalid_argument(std::string("scenario writer: ") + e.GetLastError());
  return std::string(e.c_str()) + "\n";
}

/// "# --- text ----...", 88 columns.
inline std::string rule_comment(const std::string& text) {
  std::string s = "# --- " + text + " ";
  if (s.size() < 88) s += std::string(88 - s.size(), '-');
  return s + "\n";
}

inline std::string section_doc(const std::string& s) {
  if (s == "task") return "the task: a line from the initial end-effector pose, out and back";
  return s;
}

/// The keys of `a` that differ from `b` (mappings compared key by key; anything else whole).
/// Throws when `b` has a key that `a` lacks: a change of base cannot remove a key.
inline YAML::Node scenario_delta(const YAML::Node& a, const YAML::Node& b,
                                 const std::string& path) {
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& kv : b)
    if (!a[kv.first.Scalar()])
      throw std::invalid_argument(path + kv.first.Scalar() +
                                  ": set in the base but not in the scenario (a file with a base "
                                  "can change keys, not remove them)");
  for (const auto& kv : a) {
    const std::string& key = kv.first.Scalar();
    const YAML::Node bv = b[key];
    if (bv && kv.second.IsMap() && bv.IsMap()) {
      YAML::Node d = scenario_delta(kv.second, bv, path + key + ".");
      if (d.size() > 0) out[key] = d;
    } else if (!bv || YAML::Dump(kv.second) != YAML::Dump(bv)) {
      out[key] = kv.second;
    }
  }
  return out;
}

}  // namespace detail

/// The scenario as commented YAML text (see io/scenario_reader.hpp); load_scenario_string() of it
/// gives back `sc` exactly (same_scenario, and the same name and mode).
[[nodiscard]] inline std::string scenario_to_yaml(const Scenario& sc) {
  using detail::emit_top;
  using detail::ScenarioWriter;
  std::string s =
      "# uvms scenario (format 1): one closed-loop study, read by uvms-rt and by Python\n"
      "# (uvms.load_scenario) through the same C++ loader, cpp/include/uvms/io/.\n"
      "# Conventions: NED inertial frame, twists [linear; angular], wrenches [force;\n"
      "# moment], quaternions [eta, eps] scalar first, body 0 = vehicle, 1..n = links.\n"
      "# A matrix is a list of rows or {diagonal: [...]}; .inf means no limit.\n"
      "uvms_scenario: 1\n";
  const Scenario dflt;
  const char* section = nullptr;
  for_each_field<Scenario>([&](const auto& f) {
    using M = typename std::decay_t<decltype(f)>::Member;
    if (f.rule.presence == Presence::Optional && same_fields(sc.*(f.member), dflt.*(f.member)))
      return;
    if (f.rule.section) {
      if (!detail::same_section(section, f.rule.section)) {
        section = f.rule.section;
        s += "\n" + detail::rule_comment(detail::section_doc(section));
        s += emit_top(section, [&](ScenarioWriter& w, YAML::Emitter& e) {
          e << YAML::BeginMap;
          if (std::string(section) == "task") e << YAML::Key << "type" << YAML::Value << "line";
          for_each_field<Scenario>([&](const auto& g) {
            if (g.rule.section && std::string(g.rule.section) == section) w.member(sc, g);
          });
          e << YAML::EndMap;
        });
      }
      return;
    }
    section = nullptr;
    if (f.rule.custom && std::string(f.name) == "thrusters") {  // a named layout, flat faults
      s += "\n" + detail::rule_comment("thrusters (sim/thruster_loop.hpp): body frame, [m, N, s]");
      s += emit_top(f.name, [&](ScenarioWriter& w, YAML::Emitter& e) {
        detail::write_thrusters(w, e, sc.thrusters);
      });
      return;
    }
    if (f.rule.custom) {  // nominal: the plant's parameters in another water, or a chain
      s += "\n" + detail::rule_comment(f.doc);
      s += emit_top(f.name, [&](ScenarioWriter& w, YAML::Emitter& e) {
        if (detail::same_chain_structure(sc.nominal, sc.plant)) {
          e << YAML::Comment("the plant's parameters, with this environment");
          e << YAML::BeginMap << YAML::Key << "from_plant" << YAML::Value << "true";
          e << YAML::Key << "environment" << YAML::Value;
          w.value(sc.nominal.environment);
          e << YAML::EndMap;
        } else {
          w.value(sc.nominal);
        }
      });
      return;
    }
    if constexpr (has_fields_v<M>) {
      s += "\n" + detail::rule_comment(f.doc);
      s += emit_top(f.name, [&](ScenarioWriter& w, YAML::Emitter&) { w.value(sc.*(f.member)); });
    } else {
      s += emit_top(f.name, [&](ScenarioWriter& w, YAML::Emitter&) { w.value(sc.*(f.member)); });
    }
  });
  return s;
}

/// scenario_to_yaml() of `sc` under another name and uvms-rt mode.
[[nodiscard]] inline std::string scenario_to_yaml(Scenario sc, const std::string& name,
                                                  const std::string& mode = "realtime") {
  sc.name = name;
  sc.mode = mode;
  return scenario_to_yaml(sc);
}

/// `sc` as a file that starts from `base` (the scenario in the file `base_path`, as written in
/// `base:`, relative to the new file) and holds only the keys whose values differ. Throws
/// std::invalid_argument when sc lacks a key that base has (a base's key cannot be removed).
[[nodiscard]] inline std::string scenario_to_yaml(const Scenario& sc, const Scenario& base,
                                                  const std::string& base_path) {
  const YAML::Node a = YAML::Load(scenario_to_yaml(sc));
  const YAML::Node b = YAML::Load(scenario_to_yaml(base));
  const YAML::Node d = detail::scenario_delta(a, b, "");
  YAML::Emitter e;
  e.SetIndent(2);
  e << YAML::BeginMap << YAML::Key << "base" << YAML::Value << base_path;
  for (const auto& kv : d) e << YAML::Key << kv.first << YAML::Value << kv.second;
  e << YAML::EndMap;
  if (!e.good()) throw std::invalid_argument(std::string("scenario writer: ") + e.GetLastError());
  return std::string(e.c_str()) + "\n";
}

/// Write scenario_to_yaml(sc) to `path` (throws std::invalid_argument on failure).
inline void dump_scenario_file(const Scenario& sc, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::invalid_argument(path + ": cannot write the scenario file");
  out << scenario_to_yaml(sc);
  if (!out) throw std::invalid_argument(path + ": error while writing the scenario file");
}

/// dump_scenario_file() under another name and uvms-rt mode.
inline void dump_scenario_file(Scenario sc, const std::string& path, const std::string& name,
                               const std::string& mode = "realtime") {
  sc.name = name;
  sc.mode = mode;
  dump_scenario_file(sc, path);
}

}  // namespace uvms
