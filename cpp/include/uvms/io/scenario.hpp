#pragma once
/// @file
/// Scenario files: a whole closed-loop study (vehicle, arm, hydrodynamics, mount, current,
/// controller gains and options, inverse kinematics, task, initial state and estimates, rate,
/// duration) as one YAML file. This is the ONE loader: the `uvms-rt` executable and Python (through
/// the bindings) both call load_scenario_file(), so they cannot disagree.
///
/// Every bad value throws std::invalid_argument whose message names the file, the key path and
/// the value: `paper.yaml: controller.bodies[2].K_v: must be symmetric positive definite (...)
/// (got [...])`. Rejected: unknown keys, missing keys, wrong sizes, non-finite numbers (only the
/// limits theta_min/theta_max/h0_max/tau_max may be .inf), non-positive masses, inertias that are
/// not SPD, a quaternion far from unit, a rate or step out of range; the model's own checks
/// (ChainModel, ControllerConfig::validate, IkConfig::validate, validate_state) run on the
/// loaded values and their messages are prefixed with the file and the section.
///
/// Format (version 1; scenarios/paper.yaml is the reference, written by scenario_to_yaml()):
///   uvms_scenario: 1          # format version (required)
///   name: STRING
///   plant:    CHAIN           # the simulated system
///   nominal:  CHAIN | {from_plant: true, environment: ENV}   # the controller's model
///   controller: {lambda_p0, lambda_o0, lambda[n], feedforward, freeze_adaptation_when_saturated,
///                adaptation_scale_when_saturated?, h0_max[6], tau_max[n], bodies: [n+1 × {K_v 6×6,
///                K_theta 9×9, adapt, theta_hat0[9], theta_min[9]?, theta_max[9]?}]}
///   ik:   {mode: arm_only|whole_system, K_p, K_o, damping_max, sigma_threshold, K_vehicle_p,
///          K_vehicle_o, max_error_p?, max_error_o?, qdot_max?, qddot_max?, exact_sigma_min?}
///          (limits > 0, .inf = none; defaults those of IkConfig)
///   task: {type: line, displacement[3], n_travels, travel_time}
///   initial: {p0_W[3], Q0[4] (η, ε), nu0[6], q[n], qdot[n]}
///   run:  {dt, plant_substeps, duration, mode: realtime|lockstep}
///   faults?: {seed?, noise_p0_W[3]?, noise_attitude[3]?, noise_nu0[6]?, noise_q[n]?,
///             noise_qdot[n]?, delay_periods?, h0_max[6]?, tau_max[n]?, lost_vehicle_direction?,
///             lost_vehicle_direction_time?, lost_joint?, lost_joint_time?, payload_mass?,
///             payload_volume?, payload_time?, current_step_W[3]?, current_step_time?,
///             buoyancy_error?, buoyancy_error_time?}   (FaultConfig of sim/faults.hpp: every
///             key optional, times .inf = never; written only when a fault is set)
///   thrusters?: {layout, allocator?, adaptation_follows_allocation?, faults?}
///             (io/scenario_thrusters.hpp; absent = the ideal 6-DOF actuator)
///   CHAIN = {name, environment: {rho, g, current_W[3]}, vehicle: BODY, mount: {R 3×3, r[3]},
///            tool: {R, r}?, joints: [n × {type: revolute|prismatic, a, alpha, d, theta,
///            friction}], links: [n × BODY]}
///   BODY  = {name, mass, r_G[3], I_G 3×3, volume, r_B[3], M_A 6×6,
///            damping: {D_lin 6×6, D_quad[6], drag_norm, r_D[3]}}
/// A matrix is a list of rows or {diagonal: [...]}. Keys marked ? are optional (defaults: no
/// projection bounds, identity tool). Numbers are written in the shortest form that reads back
/// to the same double, so dump → load is exact. Everything here runs before the loop (allocates).

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "uvms/control/adaptive_controller.hpp"
#include "uvms/control/inverse_kinematics.hpp"
#include "uvms/io/scenario_thrusters.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/sim/case_study.hpp"
#include "uvms/sim/faults.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// A loaded scenario: the case study and the run options that are not part of it.
struct Scenario {
  CaseStudy cs;
  std::string name = "scenario";
  std::string mode = "realtime";  ///< default mode of uvms-rt: "realtime" or "lockstep"
};

/// Accepted ranges of the run options [s].
inline constexpr double kScenarioDtMin = 1e-5;       ///< control period: at most 100 kHz
inline constexpr double kScenarioDtMax = 1.0;        ///< at least 1 Hz
inline constexpr double kScenarioPlantDtMin = 1e-6;  ///< plant step dt / plant_substeps
inline constexpr int kScenarioSubstepsMax = 1000;
inline constexpr double kScenarioDurationMax = 1e6;

namespace detail {

/// Shortest text that reads back to the same double; .inf/-.inf/.nan as in YAML.
inline std::string yaml_number(double x) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

/// A string as a YAML scalar that reads back to the same bytes: plain when it is a simple word,
/// else double-quoted with \\, \" and control characters escaped (bytes >= 0x80 kept as they are).
inline std::string yaml_string(const std::string& v) {
  auto word_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  };
  bool plain = !v.empty() && (std::isalpha(static_cast<unsigned char>(v[0])) || v[0] == '_') &&
               v != "null" && v != "Null" && v != "NULL";
  for (const char c : v) plain = plain && word_char(c);
  if (plain) return v;
  std::string s = "\"";
  for (const char c : v) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      s += '\\';
      s += c;
    } else if (u < 0x20 || u == 0x7f) {
      const char* hex = "0123456789abcdef";
      s += "\\x";
      s += hex[u >> 4];
      s += hex[u & 15];
    } else {
      s += c;
    }
  }
  return s + "\"";
}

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
                 std::initializer_list<const char*> required,
                 std::initializer_list<const char*> optional = {}) const {
    if (!n.IsMap()) fail_node(path.empty() ? "(top level)" : path, "must be a mapping", n);
    std::string known;
    for (const char* k : required) known += std::string(known.empty() ? "" : ", ") + k;
    for (const char* k : optional) known += std::string(known.empty() ? "" : ", ") + k;
    for (const auto& kv : n) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : show(kv.first);
      bool ok = false;
      for (const char* k : required) ok = ok || key == k;
      for (const char* k : optional) ok = ok || key == k;
      if (!ok) fail(join(path, key), "unknown key (known: " + known + ")", key);
    }
    for (const char* k : required)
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

  BodyParameters body(const YAML::Node& n, const std::string& p) const {
    check_map(n, p, {"name", "mass", "r_G", "I_G", "volume", "r_B", "M_A", "damping"});
    BodyParameters b;
    b.name = string(n["name"], join(p, "name"));
    b.mass = number(n["mass"], join(p, "mass"));
    b.r_G = fixed<3>(n["r_G"], join(p, "r_G"));
    b.I_G = matrix<3, 3>(n["I_G"], join(p, "I_G"));
    b.volume = number(n["volume"], join(p, "volume"));
    b.r_B = fixed<3>(n["r_B"], join(p, "r_B"));
    b.M_A = matrix<6, 6>(n["M_A"], join(p, "M_A"));
    const YAML::Node d = n["damping"];
    const std::string dp = join(p, "damping");
    check_map(d, dp, {"D_lin", "D_quad", "drag_norm", "r_D"});
    b.damping.D_lin = matrix<6, 6>(d["D_lin"], join(dp, "D_lin"));
    b.damping.D_quad = fixed<6>(d["D_quad"], join(dp, "D_quad"));
    b.damping.drag_norm = number(d["drag_norm"], join(dp, "drag_norm"));
    b.damping.r_D = fixed<3>(d["r_D"], join(dp, "r_D"));
    return b;
  }

  Environment environment(const YAML::Node& n, const std::string& p) const {
    check_map(n, p, {"rho", "g", "current_W"});
    Environment e;
    e.rho = number(n["rho"], join(p, "rho"));
    e.g = number(n["g"], join(p, "g"));
    e.current_W = fixed<3>(n["current_W"], join(p, "current_W"));
    return e;
  }

  Transform transform(const YAML::Node& n, const std::string& p) const {
    check_map(n, p, {"R", "r"});
    Transform X;
    X.R = matrix<3, 3>(n["R"], join(p, "R"));
    X.r = fixed<3>(n["r"], join(p, "r"));
    return X;
  }

  ChainParameters chain(const YAML::Node& n, const std::string& p) const {
    check_map(n, p, {"name", "environment", "vehicle", "mount", "joints", "links"}, {"tool"});
    ChainParameters c;
    c.name = string(n["name"], join(p, "name"));
    c.environment = environment(n["environment"], join(p, "environment"));
    c.vehicle = body(n["vehicle"], join(p, "vehicle"));
    c.mount = transform(n["mount"], join(p, "mount"));
    if (n["tool"]) c.tool = transform(n["tool"], join(p, "tool"));
    const YAML::Node js = n["joints"];
    const YAML::Node ls = n["links"];
    if (!js.IsSequence()) fail_node(join(p, "joints"), "must be a list", js);
    if (!ls.IsSequence()) fail_node(join(p, "links"), "must be a list", ls);
    if (ls.size() != js.size())
      fail(join(p, "links"), "must have one entry per joint (" + std::to_string(js.size()) + ")",
           std::to_string(ls.size()) + " entries");
    for (std::size_t k = 0; k < js.size(); ++k) {
      const std::string jp = index(join(p, "joints"), k);
      const YAML::Node j = js[k];
      check_map(j, jp, {"a", "alpha", "d", "friction"}, {"type", "theta"});
      JointParameters jt;
      if (j["type"]) {
        const std::string t = string(j["type"], join(jp, "type"));
        if (t == "revolute") {
          jt.type = JointType::Revolute;
        } else if (t == "prismatic") {
          jt.type = JointType::Prismatic;
        } else {
          fail(join(jp, "type"), "must be 'revolute' or 'prismatic'", "'" + t + "'");
        }
      }
      jt.a = number(j["a"], join(jp, "a"));
      jt.alpha = number(j["alpha"], join(jp, "alpha"));
      jt.d = number(j["d"], join(jp, "d"));
      if (j["theta"]) jt.theta = number(j["theta"], join(jp, "theta"));
      jt.friction = number(j["friction"], join(jp, "friction"));
      c.joints.push_back(jt);
      c.links.push_back(body(ls[k], index(join(p, "links"), k)));
    }
    return c;
  }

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
};

/// The optional `faults:` section (see @file); FaultConfig::validate runs on it afterwards.
inline FaultConfig read_faults(const ScenarioReader& rd, const YAML::Node& f, int n) {
  const std::string p = "faults";
  rd.check_map(f, p, {},
               {"seed",
                "noise_p0_W",
                "noise_attitude",
                "noise_nu0",
                "noise_q",
                "noise_qdot",
                "delay_periods",
                "h0_max",
                "tau_max",
                "lost_vehicle_direction",
                "lost_vehicle_direction_time",
                "lost_joint",
                "lost_joint_time",
                "payload_mass",
                "payload_volume",
                "payload_time",
                "current_step_W",
                "current_step_time",
                "buoyancy_error",
                "buoyancy_error_time"});
  FaultConfig c;
  const auto path = [&](const char* k) { return ScenarioReader::join(p, k); };
  if (f["seed"]) {
    const YAML::Node& sn = f["seed"];
    if (!sn.IsScalar()) rd.fail_node(path("seed"), "must be an integer in [0, 2^64)", sn);
    const std::string& t = sn.Scalar();
    const auto res = std::from_chars(t.data(), t.data() + t.size(), c.seed);
    if (res.ec != std::errc() || res.ptr != t.data() + t.size())
      rd.fail(path("seed"), "must be an integer in [0, 2^64)", "'" + t + "'");
  }
  if (f["noise_p0_W"]) c.noise_p0_W = rd.fixed<3>(f["noise_p0_W"], path("noise_p0_W"));
  if (f["noise_attitude"])
    c.noise_attitude = rd.fixed<3>(f["noise_attitude"], path("noise_attitude"));
  if (f["noise_nu0"]) c.noise_nu0 = rd.fixed<6>(f["noise_nu0"], path("noise_nu0"));
  if (f["noise_q"]) c.noise_q = rd.vector(f["noise_q"], path("noise_q"), n);
  if (f["noise_qdot"]) c.noise_qdot = rd.vector(f["noise_qdot"], path("noise_qdot"), n);
  if (f["delay_periods"])
    c.delay_periods =
        rd.integer(f["delay_periods"], path("delay_periods"), 0, FaultConfig::kMaxDelayPeriods);
  if (f["h0_max"]) c.h0_max = rd.fixed<6>(f["h0_max"], path("h0_max"), true);
  if (f["tau_max"]) c.tau_max = rd.vector(f["tau_max"], path("tau_max"), n, true);
  const auto time = [&](const char* k, double& t) {
    if (f[k]) t = rd.number(f[k], path(k), true);
  };
  if (f["lost_vehicle_direction"])
    c.lost_vehicle_direction =
        rd.integer(f["lost_vehicle_direction"], path("lost_vehicle_direction"), 0, 5);
  time("lost_vehicle_direction_time", c.lost_vehicle_direction_time);
  if (f["lost_joint"]) c.lost_joint = rd.integer(f["lost_joint"], path("lost_joint"), 1, n);
  time("lost_joint_time", c.lost_joint_time);
  if (f["payload_mass"]) c.payload_mass = rd.number(f["payload_mass"], path("payload_mass"));
  if (f["payload_volume"])
    c.payload_volume = rd.number(f["payload_volume"], path("payload_volume"));
  time("payload_time", c.payload_time);
  if (f["current_step_W"])
    c.current_step_W = rd.fixed<3>(f["current_step_W"], path("current_step_W"));
  time("current_step_time", c.current_step_time);
  if (f["buoyancy_error"])
    c.buoyancy_error = rd.number(f["buoyancy_error"], path("buoyancy_error"));
  time("buoyancy_error_time", c.buoyancy_error_time);
  rd.prefixed("", [&] { c.validate(n); });
  return c;
}

// --- equality (exact, used by tests and by the writer's nominal shortcut) ----------------------

template <typename A, typename B>
bool same(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

inline bool same_faults(const FaultConfig& a, const FaultConfig& b) {
  return a.seed == b.seed && same(a.noise_p0_W, b.noise_p0_W) &&
         same(a.noise_attitude, b.noise_attitude) && same(a.noise_nu0, b.noise_nu0) &&
         same(a.noise_q, b.noise_q) && same(a.noise_qdot, b.noise_qdot) &&
         a.delay_periods == b.delay_periods && same(a.h0_max, b.h0_max) &&
         same(a.tau_max, b.tau_max) && a.lost_vehicle_direction == b.lost_vehicle_direction &&
         a.lost_vehicle_direction_time == b.lost_vehicle_direction_time &&
         a.lost_joint == b.lost_joint && a.lost_joint_time == b.lost_joint_time &&
         a.payload_mass == b.payload_mass && a.payload_volume == b.payload_volume &&
         a.payload_time == b.payload_time && same(a.current_step_W, b.current_step_W) &&
         a.current_step_time == b.current_step_time && a.buoyancy_error == b.buoyancy_error &&
         a.buoyancy_error_time == b.buoyancy_error_time;
}

inline bool same_body(const BodyParameters& a, const BodyParameters& b) {
  return a.name == b.name && a.mass == b.mass && same(a.r_G, b.r_G) && same(a.I_G, b.I_G) &&
         a.volume == b.volume && same(a.r_B, b.r_B) && same(a.M_A, b.M_A) &&
         same(a.damping.D_lin, b.damping.D_lin) && same(a.damping.D_quad, b.damping.D_quad) &&
         a.damping.drag_norm == b.damping.drag_norm && same(a.damping.r_D, b.damping.r_D);
}

inline bool same_environment(const Environment& a, const Environment& b) {
  return a.rho == b.rho && a.g == b.g && same(a.current_W, b.current_W);
}

inline bool same_transform(const Transform& a, const Transform& b) {
  return same(a.R, b.R) && same(a.r, b.r);
}

/// Everything but the environment.
inline bool same_chain_structure(const ChainParameters& a, const ChainParameters& b) {
  if (a.name != b.name || !same_body(a.vehicle, b.vehicle) || !same_transform(a.mount, b.mount) ||
      !same_transform(a.tool, b.tool) || a.joints.size() != b.joints.size() ||
      a.links.size() != b.links.size())
    return false;
  for (std::size_t k = 0; k < a.joints.size(); ++k) {
    const JointParameters &x = a.joints[k], &y = b.joints[k];
    if (x.type != y.type || x.a != y.a || x.alpha != y.alpha || x.d != y.d || x.theta != y.theta ||
        x.friction != y.friction || !same_body(a.links[k], b.links[k]))
      return false;
  }
  return true;
}

}  // namespace detail

/// Exact equality of two chains (every number compared with ==).
[[nodiscard]] inline bool same_chain(const ChainParameters& a, const ChainParameters& b) {
  return detail::same_chain_structure(a, b) &&
         detail::same_environment(a.environment, b.environment);
}

/// Exact equality of two case studies (every number compared with ==).
[[nodiscard]] inline bool same_case_study(const CaseStudy& a, const CaseStudy& b) {
  using detail::same;
  if (!same_chain(a.plant, b.plant) || !same_chain(a.nominal, b.nominal)) return false;
  const ControllerConfig &c = a.controller, &d = b.controller;
  if (c.lambda_p0 != d.lambda_p0 || c.lambda_o0 != d.lambda_o0 || !same(c.lambda, d.lambda) ||
      c.feedforward != d.feedforward || !same(c.h0_max, d.h0_max) || !same(c.tau_max, d.tau_max) ||
      c.freeze_adaptation_when_saturated != d.freeze_adaptation_when_saturated ||
      c.adaptation_scale_when_saturated != d.adaptation_scale_when_saturated ||
      c.bodies.size() != d.bodies.size() || c.theta_hat0.size() != d.theta_hat0.size())
    return false;
  for (std::size_t i = 0; i < c.bodies.size(); ++i) {
    const BodyGains &x = c.bodies[i], &y = d.bodies[i];
    if (!same(x.K_v, y.K_v) || !same(x.K_theta, y.K_theta) || x.adapt != y.adapt ||
        !same(x.theta_min, y.theta_min) || !same(x.theta_max, y.theta_max))
      return false;
  }
  for (std::size_t i = 0; i < c.theta_hat0.size(); ++i)
    if (!same(c.theta_hat0[i], d.theta_hat0[i])) return false;
  const IkConfig &p = a.ik, &q = b.ik;
  if (p.mode != q.mode || p.K_p != q.K_p || p.K_o != q.K_o || p.damping_max != q.damping_max ||
      p.sigma_threshold != q.sigma_threshold || p.K_vehicle_p != q.K_vehicle_p ||
      p.K_vehicle_o != q.K_vehicle_o || p.max_error_p != q.max_error_p ||
      p.max_error_o != q.max_error_o || p.qdot_max != q.qdot_max || p.qddot_max != q.qddot_max ||
      p.exact_sigma_min != q.exact_sigma_min)
    return false;
  const State &x = a.initial, &y = b.initial;
  return same(x.p0_W, y.p0_W) && same(x.Q0, y.Q0) && same(x.nu0, y.nu0) && same(x.q, y.q) &&
         same(x.qdot, y.qdot) && same(a.line_displacement, b.line_displacement) &&
         a.n_travels == b.n_travels && a.travel_time == b.travel_time && a.dt == b.dt &&
         a.plant_substeps == b.plant_substeps && a.duration == b.duration &&
         detail::same_faults(a.faults, b.faults) &&
         detail::same_thrusters(a.thrusters, b.thrusters);
}

/// Parse a scenario from YAML text; `source` names it in error messages (a file name).
[[nodiscard]] inline Scenario load_scenario_string(const std::string& text,
                                                   const std::string& source = "<string>") {
  detail::ScenarioReader rd(source);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ": not valid YAML: " + e.what());
  }
  if (!root.IsDefined() || root.IsNull())
    throw std::invalid_argument(source + ": empty scenario (expected a mapping)");
  rd.check_map(
      root, "",
      {"uvms_scenario", "name", "plant", "nominal", "controller", "ik", "task", "initial", "run"},
      {"faults", "thrusters"});
  rd.integer(root["uvms_scenario"], "uvms_scenario", 1, 1);
  Scenario sc;
  sc.name = rd.string(root["name"], "name");
  CaseStudy& cs = sc.cs;

  cs.plant = rd.chain(root["plant"], "plant");
  const YAML::Node nom = root["nominal"];
  if (nom.IsMap() && nom["from_plant"]) {
    rd.check_map(nom, "nominal", {"from_plant"}, {"environment"});
    if (!rd.boolean(nom["from_plant"], "nominal.from_plant"))
      rd.fail("nominal.from_plant", "must be true (or give the nominal chain in full)", "false");
    cs.nominal = cs.plant;
    if (nom["environment"])
      cs.nominal.environment = rd.environment(nom["environment"], "nominal.environment");
  } else {
    cs.nominal = rd.chain(nom, "nominal");
  }
  const int n = static_cast<int>(cs.plant.joints.size());
  if (static_cast<int>(cs.nominal.joints.size()) != n)
    rd.fail("nominal.joints", "must have as many joints as the plant (" + std::to_string(n) + ")",
            std::to_string(cs.nominal.joints.size()) + " entries");

  // controller
  {
    const YAML::Node c = root["controller"];
    const std::string p = "controller";
    rd.check_map(c, p,
                 {"lambda_p0", "lambda_o0", "lambda", "feedforward",
                  "freeze_adaptation_when_saturated", "h0_max", "tau_max", "bodies"},
                 {"adaptation_scale_when_saturated"});
    ControllerConfig& cc = cs.controller;
    cc.lambda_p0 = rd.number(c["lambda_p0"], p + ".lambda_p0");
    cc.lambda_o0 = rd.number(c["lambda_o0"], p + ".lambda_o0");
    cc.lambda = rd.vector(c["lambda"], p + ".lambda", n);
    cc.feedforward = rd.boolean(c["feedforward"], p + ".feedforward");
    cc.freeze_adaptation_when_saturated =
        rd.boolean(c["freeze_adaptation_when_saturated"], p + ".freeze_adaptation_when_saturated");
    if (c["adaptation_scale_when_saturated"])
      cc.adaptation_scale_when_saturated =
          rd.number(c["adaptation_scale_when_saturated"], p + ".adaptation_scale_when_saturated");
    cc.h0_max = rd.fixed<6>(c["h0_max"], p + ".h0_max", true);
    cc.tau_max = rd.vector(c["tau_max"], p + ".tau_max", n, true);
    const YAML::Node bs = c["bodies"];
    if (!bs.IsSequence()) rd.fail_node(p + ".bodies", "must be a list", bs);
    if (static_cast<int>(bs.size()) != n + 1)
      rd.fail(p + ".bodies",
              "must have n + 1 = " + std::to_string(n + 1) + " entries (vehicle, then links)",
              std::to_string(bs.size()) + " entries");
    cc.bodies.clear();
    cc.theta_hat0.clear();
    for (std::size_t i = 0; i < bs.size(); ++i) {
      const std::string bp = rd.index(p + ".bodies", i);
      const YAML::Node b = bs[i];
      rd.check_map(b, bp, {"K_v", "K_theta", "adapt", "theta_hat0"}, {"theta_min", "theta_max"});
      BodyGains g;
      g.K_v = rd.matrix<6, 6>(b["K_v"], bp + ".K_v");
      g.K_theta = rd.matrix<9, 9>(b["K_theta"], bp + ".K_theta");
      g.adapt = rd.boolean(b["adapt"], bp + ".adapt");
      if (b["theta_min"]) g.theta_min = rd.fixed<9>(b["theta_min"], bp + ".theta_min", true);
      if (b["theta_max"]) g.theta_max = rd.fixed<9>(b["theta_max"], bp + ".theta_max", true);
      // the model's checks, with the scenario's key path
      rd.prefixed("", [&] {
        detail::require_symmetric_psd(bp + ".K_v", g.K_v, true);
        detail::require_symmetric_psd(bp + ".K_theta", g.K_theta, true);
        if ((g.theta_min.array() > g.theta_max.array()).any())
          detail::fail(bp + ".theta_min", "must be <= theta_max",
                       detail::format_value(g.theta_min));
      });
      cc.bodies.push_back(g);
      cc.theta_hat0.push_back(rd.fixed<9>(b["theta_hat0"], bp + ".theta_hat0"));
    }
    rd.prefixed(p + ".", [&] { cc.validate(n); });
  }

  // inverse kinematics
  {
    const YAML::Node k = root["ik"];
    rd.check_map(
        k, "ik",
        {"mode", "K_p", "K_o", "damping_max", "sigma_threshold", "K_vehicle_p", "K_vehicle_o"},
        {"max_error_p", "max_error_o", "qdot_max", "qddot_max", "exact_sigma_min"});
    const std::string mode = rd.string(k["mode"], "ik.mode");
    if (mode == "arm_only") {
      cs.ik.mode = IkMode::ArmOnly;
    } else if (mode == "whole_system") {
      cs.ik.mode = IkMode::WholeSystem;
    } else {
      rd.fail("ik.mode", "must be 'arm_only' or 'whole_system'", "'" + mode + "'");
    }
    cs.ik.K_p = rd.number(k["K_p"], "ik.K_p");
    cs.ik.K_o = rd.number(k["K_o"], "ik.K_o");
    cs.ik.damping_max = rd.number(k["damping_max"], "ik.damping_max");
    cs.ik.sigma_threshold = rd.number(k["sigma_threshold"], "ik.sigma_threshold");
    cs.ik.K_vehicle_p = rd.number(k["K_vehicle_p"], "ik.K_vehicle_p");
    cs.ik.K_vehicle_o = rd.number(k["K_vehicle_o"], "ik.K_vehicle_o");
    for (const auto& [key, field] :
         {std::pair<const char*, double*>{"max_error_p", &cs.ik.max_error_p},
          {"max_error_o", &cs.ik.max_error_o},
          {"qdot_max", &cs.ik.qdot_max},
          {"qddot_max", &cs.ik.qddot_max}})
      if (k[key]) *field = rd.number(k[key], std::string("ik.") + key, /*allow_inf=*/true);
    if (k["exact_sigma_min"])
      cs.ik.exact_sigma_min = rd.boolean(k["exact_sigma_min"], "ik.exact_sigma_min");
    rd.prefixed("", [&] { cs.ik.validate(); });
  }

  // task
  {
    const YAML::Node t = root["task"];
    rd.check_map(t, "task", {"type", "displacement", "n_travels", "travel_time"});
    const std::string type = rd.string(t["type"], "task.type");
    if (type != "line") rd.fail("task.type", "must be 'line'", "'" + type + "'");
    cs.line_displacement = rd.fixed<3>(t["displacement"], "task.displacement");
    cs.n_travels = rd.integer(t["n_travels"], "task.n_travels", 1, 1000000);
    cs.travel_time = rd.number(t["travel_time"], "task.travel_time");
    if (!(cs.travel_time > 0.0))
      rd.fail("task.travel_time", "must be > 0", detail::yaml_number(cs.travel_time));
  }

  // initial state
  {
    const YAML::Node s = root["initial"];
    rd.check_map(s, "initial", {"p0_W", "Q0", "nu0", "q", "qdot"});
    cs.initial = State(n);
    cs.initial.p0_W = rd.fixed<3>(s["p0_W"], "initial.p0_W");
    cs.initial.Q0 = rd.fixed<4>(s["Q0"], "initial.Q0");
    if (std::abs(cs.initial.Q0.norm() - 1.0) > 1e-6)
      rd.fail("initial.Q0", "must be a unit quaternion [eta, eps] (norm within 1e-6 of 1)",
              rd.show(s["Q0"]));
    cs.initial.nu0 = rd.fixed<6>(s["nu0"], "initial.nu0");
    cs.initial.q = rd.vector(s["q"], "initial.q", n);
    cs.initial.qdot = rd.vector(s["qdot"], "initial.qdot", n);
  }

  // run options
  {
    const YAML::Node r = root["run"];
    rd.check_map(r, "run", {"dt", "plant_substeps", "duration", "mode"});
    cs.dt = rd.number(r["dt"], "run.dt");
    if (!(cs.dt >= kScenarioDtMin && cs.dt <= kScenarioDtMax))
      rd.fail("run.dt",
              "must be in [" + detail::yaml_number(kScenarioDtMin) + ", " +
                  detail::yaml_number(kScenarioDtMax) + "] s (rate 1 Hz to 100 kHz)",
              r["dt"].Scalar());
    cs.plant_substeps =
        rd.integer(r["plant_substeps"], "run.plant_substeps", 1, kScenarioSubstepsMax);
    if (cs.dt / cs.plant_substeps < kScenarioPlantDtMin)
      rd.fail("run.plant_substeps",
              "gives a plant step dt / plant_substeps below " +
                  detail::yaml_number(kScenarioPlantDtMin) + " s",
              r["plant_substeps"].Scalar());
    cs.duration = rd.number(r["duration"], "run.duration");
    if (!(cs.duration > 0.0 && cs.duration <= kScenarioDurationMax))
      rd.fail("run.duration", "must be in (0, 1e6] s", r["duration"].Scalar());
    sc.mode = rd.string(r["mode"], "run.mode");
    if (sc.mode != "realtime" && sc.mode != "lockstep")
      rd.fail("run.mode", "must be 'realtime' or 'lockstep'", "'" + sc.mode + "'");
  }

  if (root["faults"]) cs.faults = detail::read_faults(rd, root["faults"], n);
  if (root["thrusters"]) cs.thrusters = detail::read_thrusters(rd, root["thrusters"]);

  // the models' own checks on the whole thing (messages prefixed with file and section)
  rd.prefixed("plant.", [&] { const ChainModel m(cs.plant); });
  rd.prefixed("nominal.", [&] { const ChainModel m(cs.nominal); });
  try {
    validate_state(ChainModel(cs.plant), cs.initial);
  } catch (const std::invalid_argument& e) {
    std::string msg = e.what();
    if (msg.rfind("state.", 0) == 0) msg = "initial." + msg.substr(6);
    throw std::invalid_argument(source + ": " + msg);
  }
  rd.prefixed("", [&] { const ClosedLoop loop = make_closed_loop(cs); });
  return sc;
}

/// Load a scenario file (see @file); errors name the path as given.
[[nodiscard]] inline Scenario load_scenario_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the scenario file");
  std::ostringstream os;
  os << in.rdbuf();
  return load_scenario_string(os.str(), path);
}

namespace detail {

/// Text YAML writer with comments, in the layout of scenarios/paper.yaml.
class ScenarioWriter {
 public:
  std::string str() const { return os_.str(); }

  void comment(int ind, const std::string& text) { os_ << pad(ind) << "# " << text << "\n"; }
  void blank() { os_ << "\n"; }
  void item(int ind) { os_ << pad(ind) << "-\n"; }
  void key(int ind, const std::string& k, const std::string& note = "") {
    os_ << pad(ind) << k << ":" << tail(note) << "\n";
  }
  void scalar(int ind, const std::string& k, const std::string& v, const std::string& note = "") {
    os_ << pad(ind) << k << ": " << v << tail(note) << "\n";
  }
  void num(int ind, const std::string& k, double v, const std::string& note = "") {
    scalar(ind, k, yaml_number(v), note);
  }
  template <typename D>
  static std::string flow(const Eigen::MatrixBase<D>& v) {
    std::string s = "[";
    for (Eigen::Index k = 0; k < v.size(); ++k) s += (k ? ", " : "") + yaml_number(v(k));
    return s + "]";
  }
  template <typename D>
  void vec(int ind, const std::string& k, const Eigen::MatrixBase<D>& v,
           const std::string& note = "") {
    scalar(ind, k, flow(v), note);
  }
  template <typename D>
  void mat(int ind, const std::string& k, const Eigen::MatrixBase<D>& M,
           const std::string& note = "") {
    bool diagonal = M.rows() == M.cols();
    for (Eigen::Index i = 0; diagonal && i < M.rows(); ++i)
      for (Eigen::Index j = 0; j < M.cols(); ++j)
        if (i != j && M(i, j) != 0.0) diagonal = false;
    if (diagonal) {
      scalar(ind, k, "{diagonal: " + flow(M.diagonal()) + "}", note);
      return;
    }
    key(ind, k, note);
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      os_ << pad(ind + 2) << "- " << flow(M.row(i).transpose()) << "\n";
  }

  void body(int ind, const BodyParameters& b) {
    scalar(ind, "name", yaml_string(b.name));
    num(ind, "mass", b.mass, "[kg], > 0");
    vec(ind, "r_G", b.r_G, "centre of gravity, body frame [m]");
    mat(ind, "I_G", b.I_G, "inertia about the CoG [kg m^2], SPD");
    num(ind, "volume", b.volume, "displaced volume [m^3], > 0");
    vec(ind, "r_B", b.r_B, "centre of buoyancy [m]");
    mat(ind, "M_A", b.M_A, "added mass about the origin, symmetric PSD");
    key(ind, "damping");
    mat(ind + 2, "D_lin", b.damping.D_lin, "linear damping [N s/m, N m s]");
    vec(ind + 2, "D_quad", b.damping.D_quad, "diagonal quadratic damping");
    num(ind + 2, "drag_norm", b.damping.drag_norm, "isotropic drag 1/2 rho C_D A [N s^2/m^2]");
    vec(ind + 2, "r_D", b.damping.r_D, "damping reference point [m]");
  }

  void environment(int ind, const Environment& e) {
    num(ind, "rho", e.rho, "water density [kg/m^3]");
    num(ind, "g", e.g, "[m/s^2]");
    vec(ind, "current_W", e.current_W, "ocean current, inertial NED [m/s]");
  }

  void chain(int ind, const ChainParameters& c) {
    scalar(ind, "name", yaml_string(c.name));
    key(ind, "environment");
    environment(ind + 2, c.environment);
    key(ind, "vehicle", "body 0");
    body(ind + 2, c.vehicle);
    key(ind, "mount", "arm base (DH frame 0) in the vehicle frame");
    mat(ind + 2, "R", c.mount.R);
    vec(ind + 2, "r", c.mount.r, "[m]");
    const Transform identity;
    if (!same_transform(c.tool, identity)) {
      key(ind, "tool", "end-effector frame in frame n");
      mat(ind + 2, "R", c.tool.R);
      vec(ind + 2, "r", c.tool.r, "[m]");
    }
    // an empty block would read back as null: write an empty list
    if (c.joints.empty()) scalar(ind, "joints", "[]", "no joints: the vehicle alone");
    if (!c.joints.empty())
      key(ind, "joints", "standard DH: A_i = Rz(theta + q) Tz(d) Tx(a) Rx(alpha) [m, rad]");
    for (const JointParameters& j : c.joints) {
      os_ << pad(ind + 2)
          << "- {type: " << (j.type == JointType::Revolute ? "revolute" : "prismatic")
          << ", a: " << yaml_number(j.a) << ", alpha: " << yaml_number(j.alpha)
          << ", d: " << yaml_number(j.d) << ", theta: " << yaml_number(j.theta)
          << ", friction: " << yaml_number(j.friction) << "}\n";
    }
    if (c.links.empty()) scalar(ind, "links", "[]");
    if (!c.links.empty()) key(ind, "links", "bodies 1..n, each in its DH frame");
    for (const BodyParameters& b : c.links) {
      os_ << pad(ind + 2) << "-\n";
      body(ind + 4, b);
    }
  }

 private:
  static std::string pad(int n) { return std::string(static_cast<std::size_t>(n), ' '); }
  static std::string tail(const std::string& note) { return note.empty() ? "" : "  # " + note; }
  std::ostringstream os_;
};

}  // namespace detail

/// The scenario as YAML text (see @file); load_scenario_string() of it gives back `cs` exactly.
[[nodiscard]] inline std::string scenario_to_yaml(const CaseStudy& cs,
                                                  const std::string& name = "scenario",
                                                  const std::string& mode = "realtime") {
  detail::ScenarioWriter w;
  w.comment(0, "uvms scenario (format 1): one closed-loop study, read by uvms-rt and by Python");
  w.comment(0,
            "(uvms.load_scenario) through the same C++ loader, cpp/include/uvms/io/scenario.hpp.");
  w.comment(0, "Conventions: NED inertial frame, twists [linear; angular], wrenches [force;");
  w.comment(0, "moment], quaternions [eta, eps] scalar first, body 0 = vehicle, 1..n = links.");
  w.comment(0, "A matrix is a list of rows or {diagonal: [...]}; .inf means no limit.");
  w.scalar(0, "uvms_scenario", "1");
  w.scalar(0, "name", detail::yaml_string(name));
  w.blank();
  w.comment(0,
            "--- the simulated system ---------------------------------------------------------");
  w.key(0, "plant");
  w.chain(2, cs.plant);
  w.blank();
  w.comment(
      0, "--- the controller's model (kinematics and feed-forward dynamics) -------------------");
  if (detail::same_chain_structure(cs.nominal, cs.plant)) {
    w.key(0, "nominal", "the plant's parameters, with this environment");
    w.scalar(2, "from_plant", "true");
    w.key(2, "environment");
    w.environment(4, cs.nominal.environment);
  } else {
    w.key(0, "nominal");
    w.chain(2, cs.nominal);
  }
  w.blank();
  w.comment(0,
            "--- the modular adaptive controller, Eqs. (10)-(18) --------------------------------");
  const ControllerConfig& c = cs.controller;
  w.key(0, "controller");
  w.num(2, "lambda_p0", c.lambda_p0, "Eq. (10) [1/s]");
  w.num(2, "lambda_o0", c.lambda_o0, "Eq. (10) [1/s]");
  w.vec(2, "lambda", c.lambda, "lambda_i, i = 1..n, Eq. (10) [1/s]");
  w.scalar(2, "feedforward", c.feedforward ? "true" : "false",
           "add the nominal model's M nu_ref_dot + C nu_ref + D terms");
  w.scalar(2, "freeze_adaptation_when_saturated",
           c.freeze_adaptation_when_saturated ? "true" : "false");
  if (c.adaptation_scale_when_saturated != 1.0)
    w.num(2, "adaptation_scale_when_saturated", c.adaptation_scale_when_saturated,
          "Eq. (16) over this fraction of dt while saturated, in [0, 1]");
  w.vec(2, "h0_max", c.h0_max, "|h0| limits [N, N m]; commands are saturated to them");
  w.vec(2, "tau_max", c.tau_max, "|tau| limits [N m]");
  w.key(2, "bodies", "n + 1 entries: the vehicle, then the links");
  for (std::size_t i = 0; i < c.bodies.size(); ++i) {
    const BodyGains& g = c.bodies[i];
    w.comment(4, i == 0 ? "body 0: vehicle"
                        : "body " + std::to_string(i) + ": link " + std::to_string(i));
    w.item(4);
    w.mat(6, "K_v", g.K_v, "Eq. (13), SPD");
    w.mat(6, "K_theta", g.K_theta, "Eq. (16) (the law uses its inverse), SPD");
    w.scalar(6, "adapt", g.adapt ? "true" : "false", "integrate Eq. (16)");
    w.vec(6, "theta_hat0", i < c.theta_hat0.size() ? Vector9(c.theta_hat0[i]) : Vector9::Zero(),
          "initial estimates, Eq. (14)");
    if (!(g.theta_min.array() == -std::numeric_limits<double>::infinity()).all())
      w.vec(6, "theta_min", g.theta_min, "projection bounds");
    if (!(g.theta_max.array() == std::numeric_limits<double>::infinity()).all())
      w.vec(6, "theta_max", g.theta_max);
  }
  w.blank();
  w.comment(
      0, "--- closed-loop inverse kinematics --------------------------------------------------");
  w.key(0, "ik");
  w.scalar(2, "mode", cs.ik.mode == IkMode::ArmOnly ? "arm_only" : "whole_system");
  w.num(2, "K_p", cs.ik.K_p, "[1/s]");
  w.num(2, "K_o", cs.ik.K_o, "[1/s]");
  w.num(2, "damping_max", cs.ik.damping_max, "largest DLS damping");
  w.num(2, "sigma_threshold", cs.ik.sigma_threshold, "DLS active below this sigma_min");
  w.num(2, "K_vehicle_p", cs.ik.K_vehicle_p, "whole_system only [1/s]");
  w.num(2, "K_vehicle_o", cs.ik.K_vehicle_o, "whole_system only [1/s]");
  w.num(2, "max_error_p", cs.ik.max_error_p, "CLIK feedback error clamp [m]; .inf = none");
  w.num(2, "max_error_o", cs.ik.max_error_o, "on |eps| of the attitude error; .inf = none");
  w.num(2, "qdot_max", cs.ik.qdot_max, "largest |qdot_d,i| [rad/s]; .inf = none");
  w.num(2, "qddot_max", cs.ik.qddot_max, "largest |qddot_d,i| [rad/s^2]; .inf = none");
  if (cs.ik.exact_sigma_min) w.scalar(2, "exact_sigma_min", "true");
  w.blank();
  w.comment(
      0, "--- the task: a line from the initial end-effector pose, out and back ---------------");
  w.key(0, "task");
  w.scalar(2, "type", "line");
  w.vec(2, "displacement", cs.line_displacement, "inertial [m]");
  w.scalar(2, "n_travels", std::to_string(cs.n_travels));
  w.num(2, "travel_time", cs.travel_time, "[s] each, quintic time law");
  w.blank();
  w.comment(0,
            "--- initial state ------------------------------------------------------------------");
  w.key(0, "initial");
  w.vec(2, "p0_W", cs.initial.p0_W, "[m]");
  w.vec(2, "Q0", cs.initial.Q0, "[eta, eps], unit");
  w.vec(2, "nu0", cs.initial.nu0, "body twist");
  w.vec(2, "q", cs.initial.q, "[rad]");
  w.vec(2, "qdot", cs.initial.qdot, "[rad/s]");
  w.blank();
  w.comment(
      0, "--- run -----------------------------------------------------------------------------");
  w.key(0, "run");
  w.num(2, "dt", cs.dt, "control period [s], in [1e-5, 1]");
  w.scalar(2, "plant_substeps", std::to_string(cs.plant_substeps), "plant RK4 steps per period");
  w.num(2, "duration", cs.duration, "[s]");
  w.scalar(2, "mode", detail::yaml_string(mode), "uvms-rt default: realtime or lockstep");
  const FaultConfig& f = cs.faults;
  const FaultConfig none;
  if (!detail::same_faults(f, none)) {
    w.blank();
    w.comment(0,
              "--- faults injected into the loop (sim/faults.hpp); times: .inf = never ----------");
    w.key(0, "faults");
    if (f.seed != none.seed) w.scalar(2, "seed", std::to_string(f.seed), "noise generator");
    if (!detail::same(f.noise_p0_W, none.noise_p0_W))
      w.vec(2, "noise_p0_W", f.noise_p0_W, "std dev of the position, inertial [m]");
    if (!detail::same(f.noise_attitude, none.noise_attitude))
      w.vec(2, "noise_attitude", f.noise_attitude, "std dev about the body axes [rad]");
    if (!detail::same(f.noise_nu0, none.noise_nu0))
      w.vec(2, "noise_nu0", f.noise_nu0, "std dev of the body twist [m/s, rad/s]");
    if (f.noise_q.size() > 0) w.vec(2, "noise_q", f.noise_q, "std dev [rad]");
    if (f.noise_qdot.size() > 0) w.vec(2, "noise_qdot", f.noise_qdot, "std dev [rad/s]");
    if (f.delay_periods != 0)
      w.scalar(2, "delay_periods", std::to_string(f.delay_periods), "measurement delay");
    if (!detail::same(f.h0_max, none.h0_max))
      w.vec(2, "h0_max", f.h0_max, "actuator limits [N, N m]");
    if (f.tau_max.size() > 0) w.vec(2, "tau_max", f.tau_max, "actuator limits [N m]");
    if (f.lost_vehicle_direction != none.lost_vehicle_direction)
      w.scalar(2, "lost_vehicle_direction", std::to_string(f.lost_vehicle_direction),
               "index of h0, [force; moment]");
    if (f.lost_vehicle_direction_time != none.lost_vehicle_direction_time)
      w.num(2, "lost_vehicle_direction_time", f.lost_vehicle_direction_time, "[s]");
    if (f.lost_joint != none.lost_joint)
      w.scalar(2, "lost_joint", std::to_string(f.lost_joint), "1..n");
    if (f.lost_joint_time != none.lost_joint_time)
      w.num(2, "lost_joint_time", f.lost_joint_time, "[s]");
    if (f.payload_mass != none.payload_mass) w.num(2, "payload_mass", f.payload_mass, "[kg]");
    if (f.payload_volume != none.payload_volume)
      w.num(2, "payload_volume", f.payload_volume, "[m^3]");
    if (f.payload_time != none.payload_time) w.num(2, "payload_time", f.payload_time, "[s]");
    if (!detail::same(f.current_step_W, none.current_step_W))
      w.vec(2, "current_step_W", f.current_step_W, "new current, inertial [m/s]");
    if (f.current_step_time != none.current_step_time)
      w.num(2, "current_step_time", f.current_step_time, "[s]");
    if (f.buoyancy_error != none.buoyancy_error)
      w.num(2, "buoyancy_error", f.buoyancy_error, "relative error of the vehicle volume");
    if (f.buoyancy_error_time != none.buoyancy_error_time)
      w.num(2, "buoyancy_error_time", f.buoyancy_error_time, "[s]");
  }
  detail::write_thrusters(w, cs.thrusters);
  return w.str();
}

/// Write scenario_to_yaml(cs, name, mode) to `path` (throws std::invalid_argument on failure).
inline void dump_scenario_file(const CaseStudy& cs, const std::string& path,
                               const std::string& name = "scenario",
                               const std::string& mode = "realtime") {
  std::ofstream out(path);
  if (!out) throw std::invalid_argument(path + ": cannot write the scenario file");
  out << scenario_to_yaml(cs, name, mode);
  if (!out) throw std::invalid_argument(path + ": error while writing the scenario file");
}

}  // namespace uvms
