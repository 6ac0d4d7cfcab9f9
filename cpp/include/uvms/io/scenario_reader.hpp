#pragma once
/// @file
/// Reading scenario files: a whole closed-loop study (sim/scenario.hpp) as one YAML file. This
/// is the ONE loader: the `uvms-rt` executable and Python (through the bindings) both call
/// load_scenario_file(), so they cannot disagree.
///
/// The keys are the field tables declared beside each struct (uvms/fields.hpp): a section of
/// the file is a struct (plant: ChainParameters, controller: ControllerConfig, ik: IkConfig,
/// initial: State, faults: FaultConfig), a key is a field, and the reader below walks the
/// tables. Besides them the file has: `uvms_scenario: 1` (the format version, required),
/// `base: FILE` (optional, below), `task: {type: line, ...}` and the shortcut
/// `nominal: {from_plant: true, environment: ENV}` (the plant's parameters in another water)
/// and the optional `thrusters:` section (ThrusterConfig; io/scenario_thrusters.hpp: a layout
/// by name, fault entries that hold their health's fields).
/// scenarios/paper.yaml, written by scenario_to_yaml() (io/scenario_writer.hpp), shows every key
/// with its unit. A matrix is a list of rows or {diagonal: [...]}.
///
/// `base: other.yaml` (relative to the file) starts from another scenario file and applies this
/// file's keys over it: mappings merge key by key, at every depth; anything else — a number, a
/// string, a list (joints, links, controller.bodies, a vector) — replaces the base's value
/// whole. A key cannot be removed, with one exception: a chain's `arm` (a URDF arm,
/// io/urdf_scenario.hpp) and its `mount`, `joints`, `links`, `tool` are alternatives, so giving
/// one form over a base drops the other form of the base's chain. A file a base names (a URDF
/// arm's `urdf` and `hydrodynamics`) stays relative to the base. Bases may have bases; a cycle
/// or a base that cannot be read is an error naming the files.
///
/// Every bad value throws std::invalid_argument whose message names the file, the key path and
/// the value: `paper.yaml: controller.bodies[2].K_v: must be symmetric positive definite (...)
/// (got [...])`. Rejected: unknown keys, missing keys, wrong sizes, non-finite numbers (only the
/// fields marked inf() in the tables — limits, projection bounds, fault times — may be .inf),
/// non-positive masses, inertias that are not SPD, a quaternion far from unit, a rate or step out
/// of range; the model's own checks (ChainModel, ControllerConfig::validate, IkConfig::validate,
/// FaultConfig::validate, validate_state) run on the loaded values and their messages are
/// prefixed with the file and the section. Everything here runs before the loop (allocates).

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

#include "uvms/fields.hpp"
#include "uvms/io/scenario_thrusters.hpp"
#ifdef UVMS_HAVE_URDF
#include "uvms/io/urdf_scenario.hpp"  // a chain's `arm: {urdf: ...}`
#endif
#include "uvms/io/yaml_number.hpp"
#include "uvms/sim/scenario.hpp"
#include "uvms/types.hpp"

namespace uvms {

namespace detail {

/// Reads YAML nodes into model types; every error names source: path and the value.
/// Reads YAML nodes into model types; every error names source: path and the value.
class ScenarioReader {
 public:
  explicit ScenarioReader(std::string source) : src_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what,
                         const std::string& value) const {
    throw std::invalid_argument(src_ + ": " + path + ": " + what + " (got " + value + ")");
  }
  [[noreturn]] void fail_node(const std::string& path, const std::string& what,
                              const YAML::Node& n) const {
    fail(path, what, show(n));
  }

  /// Compact one-line rendering of a node for messages, cut to about kShowMax characters and
  /// kShowDepth levels ("..." marks the cut). Bounded because YAML aliases can make a node graph
  /// cyclic (`&a [*a]`) or exponentially large when unfolded.
  static std::string show(const YAML::Node& n) {
    std::string s;
    show_into(n, 0, s);
    return s;
  }
  static constexpr std::size_t kShowMax = 200;
  static constexpr int kShowDepth = 6;

  /// Check that n is a mapping whose keys are all in required ∪ optional and that every
  /// required key is there.
  void check_map(const YAML::Node& n, const std::string& path,
                 const std::vector<std::string>& required,
                 const std::vector<std::string>& optional = {}) const {
    if (!n.IsMap()) fail_node(path.empty() ? "(top level)" : path, "must be a mapping", n);
    std::string known;
    for (const std::string& k : required) known += (known.empty() ? "" : ", ") + k;
    for (const std::string& k : optional) known += (known.empty() ? "" : ", ") + k;
    for (const auto& kv : n) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : show(kv.first);
      bool ok = false;
      for (const std::string& k : required) ok = ok || key == k;
      for (const std::string& k : optional) ok = ok || key == k;
      if (!ok) fail(join(path, key), "unknown key (known: " + known + ")", key);
    }
    for (const std::string& k : required)
      if (!n[k]) fail(join(path, k), "missing key", "nothing");
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string index(const std::string& path, std::size_t k) {
    return path + "[" + std::to_string(k) + "]";
  }

  double number(const YAML::Node& n, const std::string& path, bool allow_inf = false) const {
    if (!n.IsScalar()) fail_node(path, "must be a number", n);
    const std::string& s = n.Scalar();
    double x = 0.0;
    if (!parse_double(s, x)) fail(path, "must be a number", "'" + s + "'");
    if (std::isnan(x) || (!allow_inf && std::isinf(x))) fail(path, "must be finite", s);
    return x;
  }

  int integer(const YAML::Node& n, const std::string& path, int lo, int hi) const {
    if (!n.IsScalar()) fail_node(path, "must be an integer", n);
    const std::string& s = n.Scalar();
    int v = 0;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size())
      fail(path, "must be an integer", "'" + s + "'");
    if (v < lo || v > hi)
      fail(path, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", s);
    return v;
  }

  bool boolean(const YAML::Node& n, const std::string& path) const {
    if (n.IsScalar()) {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
    }
    fail_node(path, "must be true or false", n);
  }

  std::string string(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail_node(path, "must be a string", n);
    return n.Scalar();
  }

  /// A list of numbers of length `size` (size < 0: any length).
  VectorX vector(const YAML::Node& n, const std::string& path, Eigen::Index size,
                 bool allow_inf = false) const {
    if (!n.IsSequence()) fail_node(path, "must be a list of numbers", n);
    if (size >= 0 && static_cast<Eigen::Index>(n.size()) != size)
      fail(path,
           "must have " + std::to_string(size) + " entries (has " + std::to_string(n.size()) + ")",
           show(n));
    VectorX v(static_cast<Eigen::Index>(n.size()));
    for (std::size_t k = 0; k < n.size(); ++k)
      v[static_cast<Eigen::Index>(k)] = number(n[k], index(path, k), allow_inf);
    return v;
  }

  template <int N>
  Eigen::Matrix<double, N, 1> fixed(const YAML::Node& n, const std::string& path,
                                    bool allow_inf = false) const {
    return vector(n, path, N, allow_inf);
  }

  /// A matrix of R × C numbers: a list of R rows, or {diagonal: [R numbers]} when square.
  template <int R, int C>
  Eigen::Matrix<double, R, C> matrix(const YAML::Node& n, const std::string& path) const {
    Eigen::Matrix<double, R, C> M = Eigen::Matrix<double, R, C>::Zero();
    if (n.IsMap()) {
      if (R != C) fail_node(path, "must be a list of " + std::to_string(R) + " rows", n);
      check_map(n, path, {"diagonal"});
      M.diagonal() = vector(n["diagonal"], path + ".diagonal", R);
      return M;
    }
    const std::string shape = std::to_string(R) + " x " + std::to_string(C);
    if (!n.IsSequence())
      fail_node(path, "must be a " + shape + " matrix (list of rows or {diagonal: [...]})", n);
    if (n.size() != static_cast<std::size_t>(R))
      fail(path, "must be a " + shape + " matrix (has " + std::to_string(n.size()) + " rows)",
           show(n));
    for (int i = 0; i < R; ++i) M.row(i) = vector(n[i], index(path, i), C).transpose();
    return M;
  }

  /// An unsigned 64-bit integer (a seed).
  std::uint64_t uint64(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail_node(path, "must be an integer in [0, 2^64)", n);
    const std::string& t = n.Scalar();
    std::uint64_t v = 0;
    const auto res = std::from_chars(t.data(), t.data() + t.size(), v);
    if (res.ec != std::errc() || res.ptr != t.data() + t.size())
      fail(path, "must be an integer in [0, 2^64)", "'" + t + "'");
    return v;
  }

  /// An enum value by its name (enum_names beside the enum).
  template <class E>
  E enumeration(const YAML::Node& n, const std::string& path) const {
    const std::string s = string(n, path);
    std::string names;
    const auto table = enum_names(Tag<E>{});
    for (std::size_t k = 0; k < table.size(); ++k) {
      if (s == table[k].first) return table[k].second;
      names += std::string(k == 0 ? "" : (k + 1 == table.size() ? " or " : ", ")) + "'" +
               table[k].first + "'";
    }
    fail(path, "must be " + names, "'" + s + "'");
  }

  /// The number of joints of the plant: the length of per_joint() fields (n) and of
  /// per_body() ones (n + 1). Set when the chain at key `plant` has been read.
  int n() const noexcept { return n_; }

  // --- reading by the field tables (uvms/fields.hpp) ----------------------------------------

  /// Reads `node` into `out` by the type of `out` and the rule of its field.
  template <class M>
  void read_value(const YAML::Node& node, const std::string& path, const FieldRule& r,
                  M& out) const {
    if constexpr (std::is_same_v<M, double>) {
      out = number(node, path, r.allow_inf);
    } else if constexpr (std::is_same_v<M, bool>) {
      out = boolean(node, path);
    } else if constexpr (std::is_same_v<M, std::string>) {
      out = string(node, path);
    } else if constexpr (std::is_same_v<M, int>) {
      const bool any = r.hi < r.lo && !r.hi_is_n;
      const int lo = any ? std::numeric_limits<int>::min() : static_cast<int>(r.lo);
      const int hi =
          r.hi_is_n ? n_ : (any ? std::numeric_limits<int>::max() : static_cast<int>(r.hi));
      out = integer(node, path, lo, hi);
    } else if constexpr (std::is_same_v<M, std::uint64_t>) {
      out = uint64(node, path);
    } else if constexpr (std::is_enum_v<M>) {
      out = enumeration<M>(node, path);
    } else if constexpr (is_eigen_v<M>) {
      constexpr int R = M::RowsAtCompileTime, C = M::ColsAtCompileTime;
      if constexpr (C == 1 && R == Eigen::Dynamic) {
        out = vector(node, path, length(r.count), r.allow_inf);
      } else if constexpr (C == 1) {
        out = fixed<R>(node, path, r.allow_inf);
      } else {
        out = matrix<R, C>(node, path);
      }
    } else if constexpr (is_vector_of<M>::value) {
      using E = typename M::value_type;
      check_list(node, path, r.count);
      out.assign(node.size(), blank<E>());
      FieldRule each = r;
      each.count = Count::Any;
      for (std::size_t k = 0; k < node.size(); ++k)
        read_value(node[k], index(path, k), each, out[k]);
    } else {
      static_assert(has_fields_v<M>, "read_value: a type with a field table");
      read_struct(node, path, out);
    }
  }

  /// Reads the mapping `node` into `out` by T's field table: unknown and missing keys are
  /// errors; fields marked custom() are left to the caller. `extra_*` are keys of entries of
  /// the owner's in_list() fields, read by the owner.
  template <class T>
  void read_struct(const YAML::Node& node, const std::string& path, T& out,
                   const std::vector<std::string>& extra_required = {},
                   const std::vector<std::string>& extra_optional = {}) const {
    if constexpr (std::is_same_v<T, ChainParameters>) {
      if (node.IsMap() && node["arm"]) {  // the arm from a URDF file: io/urdf_scenario.hpp
#ifdef UVMS_HAVE_URDF
        out = urdf_chain(*this, node, path);
        after_read(out, path);
        return;
#else
        fail(join(path, "arm"), "needs URDF support (uvms was built without tinyxml2)", "arm");
#endif
      }
    }
    std::vector<std::string> req = extra_required, opt = extra_optional, sections;
    for_each_field<T>([&](const auto& f) {
      if (f.rule.in_list) return;
      if (f.rule.section) {
        if (std::find(sections.begin(), sections.end(), f.rule.section) == sections.end())
          sections.push_back(f.rule.section);
        return;
      }
      (f.rule.presence == Presence::Required ? req : opt).push_back(f.name);
    });
    for (const std::string& s : sections) req.push_back(s);
    check_map(node, path, req, opt);
    for (const std::string& s : sections) {
      std::vector<std::string> sreq, sopt;
      for_each_field<T>([&](const auto& f) {
        if (f.rule.section && s == f.rule.section)
          (f.rule.presence == Presence::Required ? sreq : sopt).push_back(f.name);
      });
      check_map(node[s], join(path, s), sreq, sopt);
    }
    for_each_field<T>([&](const auto& f) {
      if (f.rule.custom || f.rule.in_list) return;
      const YAML::Node parent = f.rule.section ? node[f.rule.section] : node;
      const std::string ppath = f.rule.section ? join(path, f.rule.section) : path;
      const YAML::Node v = parent[f.name];
      if (!v) return;  // optional and absent: the default (required keys were checked)
      read_field(f, v, join(ppath, f.name), out);
    });
    after_read(out, path);
  }

 private:
  /// The entries a Count asks for (-1: any).
  Eigen::Index length(Count c) const {
    return c == Count::N || c == Count::NOrAbsent ? n_ : (c == Count::N1 ? n_ + 1 : -1);
  }

  void check_list(const YAML::Node& node, const std::string& path, Count c) const {
    if (!node.IsSequence()) fail_node(path, "must be a list", node);
    const Eigen::Index want = length(c);
    if (want >= 0 && static_cast<Eigen::Index>(node.size()) != want)
      fail(path,
           std::string("must have ") + (c == Count::N1 ? "n + 1 = " : "n = ") +
               std::to_string(want) + " entries" + (c == Count::N1 ? " (one per body)" : ""),
           std::to_string(node.size()) + " entries");
  }

  /// One field of T; a list of structs also reads the owner's in_list() fields of its entries.
  template <class T, class F>
  void read_field(const F& f, const YAML::Node& v, const std::string& path, T& out) const {
    using M = typename F::Member;
    if constexpr (is_struct_list_v<M>) {
      using E = typename M::value_type;
      check_list(v, path, f.rule.count);
      std::vector<std::string> zreq, zopt;
      for_each_field<T>([&](const auto& z) {
        if (z.rule.in_list && std::string(z.rule.in_list) == f.name)
          (z.rule.presence == Presence::Required ? zreq : zopt).push_back(z.name);
      });
      M& list = out.*(f.member);
      list.assign(v.size(), E{});
      for_each_field<T>([&](const auto& z) {
        using Z = typename std::decay_t<decltype(z)>::Member;
        if constexpr (is_vector_of<Z>::value)
          if (z.rule.in_list && std::string(z.rule.in_list) == f.name)
            (out.*(z.member)).assign(v.size(), blank<typename Z::value_type>());
      });
      for (std::size_t k = 0; k < v.size(); ++k) {
        const std::string ep = index(path, k);
        read_struct(v[k], ep, list[k], zreq, zopt);
        for_each_field<T>([&](const auto& z) {
          using Z = typename std::decay_t<decltype(z)>::Member;
          if constexpr (is_vector_of<Z>::value) {
            if (!z.rule.in_list || std::string(z.rule.in_list) != f.name) return;
            const YAML::Node zv = v[k][z.name];
            FieldRule each = z.rule;
            each.count = Count::Any;
            if (zv) read_value(zv, join(ep, z.name), each, (out.*(z.member))[k]);
          }
        });
      }
    } else {
      read_value(v, path, f.rule, out.*(f.member));
    }
  }

  /// Checks across the fields of one struct, after it is read.
  template <class T>
  void after_read(T&, const std::string&) const {}
  void after_read(ChainParameters& c, const std::string& p) const {
    if (c.links.size() != c.joints.size())
      fail(join(p, "links"),
           "must have one entry per joint (" + std::to_string(c.joints.size()) + ")",
           std::to_string(c.links.size()) + " entries");
    if (p == "plant") n_ = static_cast<int>(c.joints.size());
  }
  void after_read(State& s, const std::string& p) const {
    if (std::abs(s.Q0.norm() - 1.0) > 1e-6) {
      std::string v = "[";
      for (Eigen::Index k = 0; k < 4; ++k) v += (k ? ", " : "") + yaml_number(s.Q0[k]);
      fail(join(p, "Q0"), "must be a unit quaternion [eta, eps] (norm within 1e-6 of 1)", v + "]");
    }
  }

 public:
  /// Runs `f` and prefixes the std::invalid_argument it throws with the source and `prefix`.
  template <typename F>
  void prefixed(const std::string& prefix, F&& f) const {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(src_ + ": " + prefix + e.what());
    }
  }

  const std::string& source() const noexcept { return src_; }

 private:
  static void show_into(const YAML::Node& n, int depth, std::string& s) {
    if (s.size() > kShowMax) return;
    if (!n.IsDefined() || n.IsNull()) {
      s += "null";
    } else if (n.IsScalar()) {
      // control characters (NUL would cut the message short in C and Python) as \xNN
      for (const char c : n.Scalar().substr(0, kShowMax)) {
        const auto u = static_cast<unsigned char>(c);
        if (u >= 0x20 && u != 0x7f) {
          s += c;
        } else {
          const char* hex = "0123456789abcdef";
          s += "\\x";
          s += hex[u >> 4];
          s += hex[u & 15];
        }
      }
    } else if (depth >= kShowDepth) {
      s += "...";
    } else if (n.IsSequence()) {
      s += "[";
      for (std::size_t k = 0; k < n.size(); ++k) {
        if (k) s += ", ";
        if (s.size() > kShowMax) {
          s += "...";
          break;
        }
        show_into(n[k], depth + 1, s);
      }
      s += "]";
    } else {
      s += "{";
      bool first = true;
      for (const auto& kv : n) {
        if (!first) s += ", ";
        first = false;
        if (s.size() > kShowMax) {
          s += "...";
          break;
        }
        show_into(kv.first, depth + 1, s);
        s += ": ";
        show_into(kv.second, depth + 1, s);
      }
      s += "}";
    }
  }

  static bool parse_double(const std::string& text, double& x) {
    std::string s = text;
    bool neg = false;
    if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
      neg = s[0] == '-';
      s.erase(0, 1);
    }
    if (s == ".inf" || s == ".Inf" || s == ".INF" || s == "inf" || s == "Inf" || s == "infinity") {
      x = neg ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
      return true;
    }
    if (s == ".nan" || s == ".NaN" || s == ".NAN" || s == "nan" || s == "NaN") {
      x = std::numeric_limits<double>::quiet_NaN();
      return true;
    }
    if (s.empty() || !(std::isdigit(static_cast<unsigned char>(s[0])) || s[0] == '.')) return false;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), x);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size()) return false;
    if (neg) x = -x;
    return true;
  }

  std::string src_;
  mutable int n_ = 0;
};

/// The directory part of a path, with its trailing '/' ("" for a bare file name).
inline std::string scenario_dir(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "" : path.substr(0, slash + 1);
}

inline std::string read_scenario_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the scenario file");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

inline YAML::Node parse_scenario(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ": not valid YAML: " + e.what());
  }
  if (!root.IsDefined() || root.IsNull())
    throw std::invalid_argument(source + ": empty scenario (expected a mapping)");
  return root;
}

/// `over` applied on `base`: mappings merge key by key at every depth, anything else (scalars,
/// lists) replaces the base's value; a chain's arm given in one form in `over` drops the base's
/// other form (`arm` against `mount`, `joints`, `links`, `tool`).
inline YAML::Node merge_scenario(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  static const char* const dh_keys[] = {"mount", "joints", "links", "tool"};
  bool over_dh = false;
  for (const char* k : dh_keys) over_dh = over_dh || bool(over[k]);
  if (over["arm"] && !over_dh) {
    for (const char* k : dh_keys) out.remove(k);
  } else if (over_dh && !over["arm"]) {
    out.remove("arm");
  }
  for (const auto& kv : over) {
    if (!kv.first.IsScalar()) {
      out[YAML::Clone(kv.first)] = YAML::Clone(kv.second);  // an odd key: the reader names it
      continue;
    }
    const std::string& key = kv.first.Scalar();
    const YAML::Node b = base[key];
    out[key] = b ? merge_scenario(b, kv.second) : YAML::Clone(kv.second);
  }
  return out;
}

/// The most bases in a chain (a safety net behind the cycle check).
inline constexpr std::size_t kMaxBaseDepth = 64;

/// The two paths name the same file (compared after resolving "..", "." and links).
inline bool same_file(const std::string& a, const std::string& b) {
  std::error_code ea, eb;
  const auto ca = std::filesystem::weakly_canonical(a, ea);
  const auto cb = std::filesystem::weakly_canonical(b, eb);
  return (ea || eb) ? a == b : ca == cb;
}

/// The file names a scenario may hold: a chain's URDF arm and its hydrodynamics file.
inline constexpr const char* kScenarioFileKeys[] = {"urdf", "hydrodynamics"};

/// A relative file name in `root` (read from the file `file`) made absolute, so that it names the
/// same file after `root` is merged into a scenario from another directory: every file name is
/// relative to the file that writes it, whichever file loads it.
inline void anchor_file_paths(YAML::Node& root, const std::string& file) {
  if (!root.IsMap()) return;
  for (const char* chain : {"plant", "nominal"}) {
    YAML::Node c = root[chain];
    if (!c.IsMap()) continue;
    YAML::Node arm = c["arm"];
    if (!arm.IsMap()) continue;
    for (const char* key : kScenarioFileKeys) {
      YAML::Node f = arm[key];
      if (!f.IsScalar() || f.Scalar().empty()) continue;  // the reader names a bad value
      const std::filesystem::path given(f.Scalar());
      if (given.is_absolute()) continue;
      const std::filesystem::path beside = std::filesystem::path(file).parent_path() / given;
      std::error_code ec;
      const std::filesystem::path abs = std::filesystem::absolute(beside, ec);
      arm[key] = (ec ? beside : abs).lexically_normal().string();
    }
  }
}

/// The root of `text` (from `source`) with its `base:` chain merged in; `chain` is the files
/// above it, for the cycle check.
inline YAML::Node resolve_bases(const std::string& text, const std::string& source,
                                std::vector<std::string> chain) {
  YAML::Node root = parse_scenario(text, source);
  if (!root.IsMap() || !root["base"]) return root;
  const YAML::Node b = root["base"];
  if (!b.IsScalar() || b.Scalar().empty())
    throw std::invalid_argument(source + ": base: must be a file name (got " +
                                ScenarioReader::show(b) + ")");
  const std::string& name = b.Scalar();
  const std::string path = name[0] == '/' ? name : scenario_dir(source) + name;
  chain.push_back(source);
  if (chain.size() > kMaxBaseDepth)
    throw std::invalid_argument(source + ": base: more than " + std::to_string(kMaxBaseDepth) +
                                " bases in a row");
  for (const std::string& seen : chain) {
    if (same_file(seen, path)) {
      std::string cycle;
      for (const std::string& s : chain) cycle += s + " -> ";
      throw std::invalid_argument(source + ": base: a cycle of bases (" + cycle + path + ")");
    }
  }
  std::string base_text;
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw std::invalid_argument(source + ": base: " + path + ": not a regular file");
  try {
    base_text = read_scenario_text(path);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": base: " + e.what());
  }
  YAML::Node base = resolve_bases(base_text, path, chain);
  anchor_file_paths(base, path);
  YAML::Node over = YAML::Clone(root);
  over.remove("base");
  return merge_scenario(base, over);
}

/// The chains differ at most in their environment.
inline bool same_chain_structure(const ChainParameters& a, const ChainParameters& b) {
  ChainParameters c = b;
  c.environment = a.environment;
  return same_fields(a, c);
}

}  // namespace detail

/// Parse a scenario from YAML text; `source` names it in error messages (a file name; a
/// `base:` is resolved relative to its directory).
[[nodiscard]] inline Scenario load_scenario_string(const std::string& text,
                                                   const std::string& source = "<string>") {
  detail::ScenarioReader rd(source);
  YAML::Node root = detail::resolve_bases(text, source, {});
  if (!root.IsMap()) rd.fail_node("(top level)", "must be a mapping", root);
  rd.check_map(
      root, "",
      {"uvms_scenario", "name", "plant", "nominal", "controller", "ik", "task", "initial", "run"},
      {"faults", "thrusters"});
  rd.integer(root["uvms_scenario"], "uvms_scenario", 1, 1);
  root.remove("uvms_scenario");
  {
    const YAML::Node t = root["task"];
    if (!t.IsMap()) rd.fail_node("task", "must be a mapping", t);
    if (!t["type"]) rd.fail("task.type", "missing key", "nothing");
    const std::string type = rd.string(t["type"], "task.type");
    if (type != "line") rd.fail("task.type", "must be 'line'", "'" + type + "'");
    YAML::Node tm = root["task"];
    tm.remove("type");
  }

  Scenario sc;
  rd.read_struct(root, "", sc);
  const int n = rd.n();

  // nominal: a chain, or the plant's parameters in another water
  const YAML::Node nom = root["nominal"];
  if (nom.IsMap() && nom["from_plant"]) {
    rd.check_map(nom, "nominal", {"from_plant"}, {"environment"});
    if (!rd.boolean(nom["from_plant"], "nominal.from_plant"))
      rd.fail("nominal.from_plant", "must be true (or give the nominal chain in full)", "false");
    sc.nominal = sc.plant;
    if (nom["environment"])
      rd.read_value(nom["environment"], "nominal.environment", {}, sc.nominal.environment);
  } else {
    rd.read_value(nom, "nominal", {}, sc.nominal);
  }
  if (static_cast<int>(sc.nominal.joints.size()) != n)
    rd.fail("nominal.joints", "must have as many joints as the plant (" + std::to_string(n) + ")",
            std::to_string(sc.nominal.joints.size()) + " entries");

  // checks that need several fields or the model
  rd.prefixed("controller.", [&] { sc.controller.validate(n); });
  rd.prefixed("", [&] { sc.ik.validate(); });
  if (!(sc.travel_time > 0.0))
    rd.fail("task.travel_time", "must be > 0", detail::yaml_number(sc.travel_time));
  const YAML::Node r = root["run"];
  if (!(sc.dt >= kScenarioDtMin && sc.dt <= kScenarioDtMax))
    rd.fail("run.dt",
            "must be in [" + detail::yaml_number(kScenarioDtMin) + ", " +
                detail::yaml_number(kScenarioDtMax) + "] s (rate 1 Hz to 100 kHz)",
            r["dt"].Scalar());
  if (sc.dt / sc.plant_substeps < kScenarioPlantDtMin)
    rd.fail("run.plant_substeps",
            "gives a plant step dt / plant_substeps below " +
                detail::yaml_number(kScenarioPlantDtMin) + " s",
            r["plant_substeps"].Scalar());
  if (!(sc.duration > 0.0 && sc.duration <= kScenarioDurationMax))
    rd.fail("run.duration", "must be in (0, 1e6] s", r["duration"].Scalar());
  if (sc.mode != "realtime" && sc.mode != "lockstep")
    rd.fail("run.mode", "must be 'realtime' or 'lockstep'", "'" + sc.mode + "'");
  rd.prefixed("", [&] { sc.faults.validate(n); });
  if (const YAML::Node th = root["thrusters"]) sc.thrusters = detail::read_thrusters(rd, th);

  rd.prefixed("plant.", [&] { const ChainModel m(sc.plant); });
  rd.prefixed("nominal.", [&] { const ChainModel m(sc.nominal); });
  try {
    validate_state(ChainModel(sc.plant), sc.initial);
  } catch (const std::invalid_argument& e) {
    std::string msg = e.what();
    if (msg.rfind("state.", 0) == 0) msg = "initial." + msg.substr(6);
    throw std::invalid_argument(source + ": " + msg);
  }
  rd.prefixed("", [&] { const ClosedLoop loop = make_closed_loop(sc); });
  return sc;
}

/// Load a scenario file (see @file); errors name the path as given.
[[nodiscard]] inline Scenario load_scenario_file(const std::string& path) {
  return load_scenario_string(detail::read_scenario_text(path), path);
}

}  // namespace uvms
