#pragma once
/// @file
/// URDF files: the serial chain between two links read once, at load time (never in a loop),
/// and converted exactly to the engine's standard-DH model (model/dh_from_axes.hpp).
///
/// Read with tinyxml2: <link> (<inertial>: <origin xyz rpy>, <mass value>, <inertia ixx ixy ixz
/// iyy iyz izz>) and <joint> (type, <parent link>, <child link>, <origin xyz rpy> with
/// R = Rz(yaw) Ry(pitch) Rx(roll), <axis xyz> (default 1 0 0), <dynamics damping> as the viscous
/// joint friction, <mimic>). Other elements are ignored.
///
/// The chain is the path from base_link down to tip_link:
///  - revolute and continuous joints are revolute, prismatic joints prismatic; fixed joints are
///    folded: the links they join become one rigid body (masses, centres of gravity, inertias
///    combined by the parallel-axis theorem, volumes and added masses added);
///  - links rigid with base_link (before the first moving joint) are the arm's base, fixed to
///    the vehicle: returned as base_load, in base_link's frame;
///  - other children of links on the path (branches) are ignored and listed; a floating or planar
///    joint, or a mimic joint, on the path is an error naming it;
///  - what lies below tip_link (a gripper) is ignored or, with BeyondTip::Fold, folded into the
///    last link as a rigid load, its joints held at 0.
/// Hydrodynamic parameters are given per URDF link (LinkHydrodynamics, in the link's own frame,
/// the engine's signs: magnitudes); a link without them is dry: volume 0, no added mass, no
/// damping (listed in the report).
///
/// Frames: URDF frames are FLU (x forward, y left, z up); nothing inside the arm is converted
/// (each DH frame is a frame of the arm, gravity enters through R_i). The one conversion to the
/// engine's NED-style vehicle frame is at the mount: mount_from_flu().
///
/// Errors throw std::invalid_argument naming the file, the element and the value:
/// `arm.urdf: link 'l2' <inertial><mass value>: must be >= 0 (got -1)`.

#include <tinyxml2.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "uvms/detail/validate.hpp"
#include "uvms/model/body.hpp"
#include "uvms/model/chain.hpp"
#include "uvms/model/dh_from_axes.hpp"
#include "uvms/spatial/transform.hpp"
#include "uvms/types.hpp"

namespace uvms {

/// Hydrodynamic parameters of one URDF link, magnitudes, in the frame `frame` (the link's own
/// frame by default): r_B, r_D are points of it, M_A is about its origin, D_lin and D_quad act
/// along its axes (D_quad is kept exactly only if those axes are, up to sign and order, the
/// engine's body axes of the link: see express_body).
struct LinkHydrodynamics {
  Transform frame;                ///< the frame of these numbers in the URDF link's frame
  double volume = 0.0;            ///< displaced volume [m³], ≥ 0
  Vector3 r_B = Vector3::Zero();  ///< centre of buoyancy [m]
  Matrix6 M_A = Matrix6::Zero();  ///< added mass about the link origin, symmetric PSD
  Damping damping;                ///< linear and quadratic damping (r_D in the link frame)
};

/// What to do with the links below tip_link.
enum class BeyondTip { Ignore, Fold };

struct UrdfOptions {
  std::string base_link;
  std::string tip_link;
  BeyondTip beyond_tip = BeyondTip::Ignore;
  std::map<std::string, LinkHydrodynamics> hydrodynamics;  ///< by URDF link name
};

/// The imported arm: the ChainParameters pieces and what the import found.
struct UrdfArm {
  std::string source;                    ///< the file
  std::vector<std::string> joint_names;  ///< URDF names of joints 1..n
  std::vector<JointParameters> joints;   ///< standard DH, friction from <dynamics damping>
  std::vector<BodyParameters> links;     ///< bodies 1..n in their DH frames
  Transform base_dh0;                    ///< DH frame 0 in base_link's frame (FLU)
  Transform tool;                        ///< tip_link's frame in DH frame n
  BodyParameters base_load;  ///< links rigid with base_link, in its frame (mass 0: none)
  std::vector<std::vector<std::string>> link_groups;  ///< [0] the base, [i] body i's URDF links
  std::vector<std::string> dry_links;                 ///< links on the chain without hydrodynamics
  std::vector<std::string> ignored_links;      ///< branches off the chain (and below the tip)
  std::vector<std::string> folded_beyond_tip;  ///< links below the tip folded into body n

  /// A readable summary: the DH table, base and tool transforms, dry and ignored links.
  [[nodiscard]] std::string report() const;
};

namespace detail {

inline Matrix3 rpy_matrix(const Vector3& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Vector3::UnitZ()) *
          Eigen::AngleAxisd(rpy[1], Vector3::UnitY()) * Eigen::AngleAxisd(rpy[0], Vector3::UnitX()))
      .toRotationMatrix();
}

/// Rx(π): the FLU axes in the NED-style axes (x forward, y starboard, z down).
inline Matrix3 flu_to_ned() { return Vector3(1.0, -1.0, -1.0).asDiagonal(); }

class UrdfReader {
 public:
  explicit UrdfReader(std::string source) : src_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& element, const std::string& what,
                         const std::string& value) const {
    throw std::invalid_argument(src_ + ": " + element + ": " + what + " (got " + value + ")");
  }

  /// The attribute as text; missing: `fallback` if given, else an error.
  std::string attribute(const tinyxml2::XMLElement* e, const char* name, const std::string& where,
                        const char* fallback = nullptr) const {
    const char* v = e ? e->Attribute(name) : nullptr;
    if (v) return v;
    if (fallback) return fallback;
    fail(where + " " + name, "missing attribute", "nothing");
  }

  /// A list of `count` numbers separated by white space.
  VectorX numbers(const std::string& text, int count, const std::string& where) const {
    VectorX v(count);
    const char* s = text.c_str();
    for (int k = 0; k < count; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(s, &end);
      if (end == s) fail(where, "must be " + std::to_string(count) + " numbers", "'" + text + "'");
      s = end;
    }
    while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') ++s;
    if (*s != '\0') fail(where, "must be " + std::to_string(count) + " numbers", "'" + text + "'");
    if (!v.allFinite()) fail(where, "must be finite", "'" + text + "'");
    return v;
  }

  double number(const tinyxml2::XMLElement* e, const char* name, const std::string& where,
                const char* fallback = nullptr) const {
    return numbers(attribute(e, name, where, fallback), 1, where + " " + name)[0];
  }

  /// <origin xyz rpy> (absent: identity).
  Transform origin(const tinyxml2::XMLElement* parent, const std::string& where) const {
    Transform X;
    const tinyxml2::XMLElement* o = parent->FirstChildElement("origin");
    if (!o) return X;
    const std::string w = where + " <origin>";
    X.r = numbers(attribute(o, "xyz", w, "0 0 0"), 3, w + " xyz");
    X.R = rpy_matrix(numbers(attribute(o, "rpy", w, "0 0 0"), 3, w + " rpy"));
    return X;
  }

  const std::string& source() const noexcept { return src_; }

 private:
  std::string src_;
};

struct UrdfLink {
  std::string name;
  BodyParameters body;  ///< inertial in the link frame (mass 0 without <inertial>)
};

struct UrdfJoint {
  std::string name, type, parent, child;
  Transform origin;
  Vector3 axis = Vector3::UnitX();
  double damping = 0.0;
  bool mimic = false;
};

}  // namespace detail

/// Import the chain base_link → tip_link of a URDF document given as text; `source` names it in
/// messages (see @file).
[[nodiscard]] inline UrdfArm import_urdf_string(const std::string& text, const UrdfOptions& opt,
                                                const std::string& source = "<string>") {
  using detail::UrdfJoint;
  using detail::UrdfLink;
  const detail::UrdfReader rd(source);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS)
    rd.fail("line " + std::to_string(doc.ErrorLineNum()), "not valid XML",
            std::string(doc.ErrorStr() ? doc.ErrorStr() : "?"));
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) rd.fail("(document)", "must have a <robot> element", "none");

  // --- links ---------------------------------------------------------------------------------
  std::map<std::string, UrdfLink> links;
  std::vector<std::string> link_order;
  for (auto* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
    UrdfLink l;
    l.name = rd.attribute(e, "name", "<link> (line " + std::to_string(e->GetLineNum()) + ")");
    const std::string where = "link '" + l.name + "'";
    if (links.count(l.name)) rd.fail(where, "is defined twice", l.name);
    l.body.mass = 0.0;
    l.body.volume = 0.0;
    l.body.I_G.setZero();
    l.body.name = l.name;
    if (const auto* in = e->FirstChildElement("inertial")) {
      const std::string wi = where + " <inertial>";
      const Transform X = rd.origin(in, wi);
      const auto* m = in->FirstChildElement("mass");
      if (!m) rd.fail(wi + " <mass>", "missing element", "nothing");
      l.body.mass = rd.number(m, "value", wi + " <mass>");
      if (!(l.body.mass >= 0.0))
        rd.fail(wi + " <mass value>", "must be >= 0", detail::format_value(l.body.mass));
      const auto* I = in->FirstChildElement("inertia");
      if (!I) rd.fail(wi + " <inertia>", "missing element", "nothing");
      const std::string wI = wi + " <inertia>";
      const double ixx = rd.number(I, "ixx", wI), ixy = rd.number(I, "ixy", wI, "0"),
                   ixz = rd.number(I, "ixz", wI, "0"), iyy = rd.number(I, "iyy", wI),
                   iyz = rd.number(I, "iyz", wI, "0"), izz = rd.number(I, "izz", wI);
      Matrix3 Ic;
      Ic << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
      try {
        detail::require_symmetric_psd("I", Ic, false);
      } catch (const std::invalid_argument&) {
        rd.fail(wI, "must be positive semidefinite", detail::format_value(Ic));
      }
      l.body.r_G = X.r;
      l.body.I_G = X.R * Ic * X.R.transpose();
    }
    link_order.push_back(l.name);
    links.emplace(l.name, l);
  }

  // --- joints --------------------------------------------------------------------------------
  std::map<std::string, UrdfJoint> parent_joint;             // by child link
  std::map<std::string, std::vector<std::string>> children;  // link → child links
  for (auto* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    UrdfJoint j;
    j.name = rd.attribute(e, "name", "<joint> (line " + std::to_string(e->GetLineNum()) + ")");
    const std::string where = "joint '" + j.name + "'";
    j.type = rd.attribute(e, "type", where);
    const auto* pe = e->FirstChildElement("parent");
    const auto* ce = e->FirstChildElement("child");
    if (!pe) rd.fail(where + " <parent>", "missing element", "nothing");
    if (!ce) rd.fail(where + " <child>", "missing element", "nothing");
    j.parent = rd.attribute(pe, "link", where + " <parent>");
    j.child = rd.attribute(ce, "link", where + " <child>");
    if (!links.count(j.parent)) rd.fail(where + " <parent link>", "no such link", j.parent);
    if (!links.count(j.child)) rd.fail(where + " <child link>", "no such link", j.child);
    if (parent_joint.count(j.child))
      rd.fail(where + " <child link>",
              "already has a parent joint '" + parent_joint[j.child].name + "'", j.child);
    j.origin = rd.origin(e, where);
    static const std::set<std::string> kTypes = {"revolute", "continuous", "prismatic",
                                                 "fixed",    "floating",   "planar"};
    if (!kTypes.count(j.type)) rd.fail(where + " type", "unknown joint type", "'" + j.type + "'");
    if (j.type == "revolute" || j.type == "continuous" || j.type == "prismatic") {
      const std::string wa = where + " <axis xyz>";
      const auto* a = e->FirstChildElement("axis");
      if (a) j.axis = rd.numbers(rd.attribute(a, "xyz", where + " <axis>"), 3, wa);
      const double norm = j.axis.norm();
      if (!(norm > 1e-12)) rd.fail(wa, "must not be zero", detail::format_value(j.axis));
      j.axis /= norm;
    }
    if (const auto* dy = e->FirstChildElement("dynamics")) {
      j.damping = rd.number(dy, "damping", where + " <dynamics>", "0");
      if (!(j.damping >= 0.0))
        rd.fail(where + " <dynamics damping>", "must be >= 0", detail::format_value(j.damping));
    }
    j.mimic = e->FirstChildElement("mimic") != nullptr;
    children[j.parent].push_back(j.child);
    parent_joint.emplace(j.child, j);
  }

  // --- the path base → tip -------------------------------------------------------------------
  if (opt.base_link.empty() || !links.count(opt.base_link))
    rd.fail("base_link", "no such link in the file", "'" + opt.base_link + "'");
  if (opt.tip_link.empty() || !links.count(opt.tip_link))
    rd.fail("tip_link", "no such link in the file", "'" + opt.tip_link + "'");
  std::vector<const UrdfJoint*> path;  // base → tip
  for (std::string l = opt.tip_link; l != opt.base_link;) {
    const auto it = parent_joint.find(l);
    if (it == parent_joint.end())
      rd.fail("tip_link", "is not below base_link '" + opt.base_link + "'",
              "'" + opt.tip_link + "'");
    path.insert(path.begin(), &it->second);
    l = it->second.parent;
    if (path.size() > links.size()) rd.fail("joints", "form a loop through", "'" + l + "'");
  }
  std::set<std::string> on_path = {opt.base_link};
  for (const UrdfJoint* j : path) on_path.insert(j->child);

  // hydrodynamics for links that do not exist: a typo, say so
  for (const auto& [name, h] : opt.hydrodynamics) {
    (void)h;
    if (!links.count(name)) rd.fail("hydrodynamics", "names a link that is not in the file", name);
  }

  UrdfArm arm;
  arm.source = source;
  // a link's inertial (in its frame) and its hydrodynamics (in their frame) as two parts
  auto link_parts = [&](const std::string& name, const Transform& X_head_link,
                        const std::string& field) {
    std::vector<BodyParameters> out;
    BodyParameters b = links.at(name).body;
    out.push_back(express_body(X_head_link, b, field));
    const auto h = opt.hydrodynamics.find(name);
    if (h == opt.hydrodynamics.end()) {
      arm.dry_links.push_back(name);
      return out;
    }
    BodyParameters w;
    w.name = name;
    w.mass = 0.0;
    w.I_G.setZero();
    w.volume = h->second.volume;
    w.r_B = h->second.r_B;
    w.M_A = h->second.M_A;
    w.damping = h->second.damping;
    out.push_back(express_body(X_head_link * h->second.frame, w, field));
    return out;
  };

  // split the path at the moving joints: groups of rigidly joined links, each with its links'
  // frames relative to the group's first link
  AxisChain chain;
  std::vector<std::vector<std::pair<std::string, Transform>>> groups(1);
  groups[0].push_back({opt.base_link, Transform{}});
  Transform since_moving;  // last group's head → current link
  for (const UrdfJoint* j : path) {
    const std::string where = "joint '" + j->name + "'";
    if (j->type == "floating" || j->type == "planar")
      rd.fail(where,
              "is on the chain: only revolute, continuous, prismatic and fixed joints can be",
              "type '" + j->type + "'");
    if (j->type == "fixed") {
      since_moving = since_moving * j->origin;
      groups.back().push_back({j->child, since_moving});
      continue;
    }
    if (j->mimic)
      rd.fail(where, "is a mimic joint on the chain (the engine's joints are independent)",
              "<mimic>");
    AxisJoint a;
    a.name = j->name;
    a.type = j->type == "prismatic" ? JointType::Prismatic : JointType::Revolute;
    a.origin = since_moving * j->origin;
    a.axis = j->axis;
    chain.joints.push_back(a);
    arm.joint_names.push_back(j->name);
    since_moving = Transform{};
    groups.push_back({{j->child, Transform{}}});
  }
  // the tip frame in the last group's head
  chain.tip = groups.back().back().second;

  DhConversion dh;
  try {
    dh = dh_from_axes(chain);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  arm.base_dh0 = dh.base_dh0;
  arm.tool = dh.tool;
  arm.joints = dh.joints;
  {
    std::size_t k = 0;
    for (const UrdfJoint* j : path)
      if (j->type != "fixed") arm.joints[k++].friction = j->damping;
  }

  // links below the tip, and branches off the path
  std::vector<std::pair<std::string, Transform>> below_tip;  // in tip_link's frame
  {
    std::vector<std::pair<std::string, Transform>> stack = {{opt.tip_link, Transform{}}};
    while (!stack.empty()) {
      const auto [l, X] = stack.back();
      stack.pop_back();
      for (const std::string& c : children[l]) {
        const Transform Xc = X * parent_joint.at(c).origin;  // its joint held at 0
        below_tip.push_back({c, Xc});
        stack.push_back({c, Xc});
      }
    }
  }
  std::set<std::string> below_set;
  for (const auto& [l, X] : below_tip) {
    (void)X;
    below_set.insert(l);
  }
  for (const std::string& l : link_order) {
    if (on_path.count(l)) continue;
    if (below_set.count(l) && opt.beyond_tip == BeyondTip::Fold) {
      arm.folded_beyond_tip.push_back(l);
    } else {
      arm.ignored_links.push_back(l);
    }
  }

  // bodies: every link of a group expressed in the group's frame, then combined
  const std::size_t n = chain.joints.size();
  for (std::size_t g = 0; g <= n; ++g) {
    std::vector<BodyParameters> parts;
    std::vector<std::string> names;
    // frame of the group's head link in the frame the body is expressed in
    const Transform head = g == 0 ? Transform{} : dh.link_in_dh[g - 1];
    auto add = [&](const std::string& name, const Transform& X_head_link) {
      for (const BodyParameters& b :
           link_parts(name, head * X_head_link, source + ": link '" + name + "'"))
        parts.push_back(b);
      names.push_back(name);
    };
    for (const auto& [name, X] : groups[g]) add(name, X);
    if (g == n && opt.beyond_tip == BeyondTip::Fold) {
      const Transform tip_in_head = groups[g].back().second;
      for (const auto& [name, X] : below_tip) add(name, tip_in_head * X);
    }
    std::string joined;
    for (const std::string& s : names) joined += (joined.empty() ? "" : ", ") + ("'" + s + "'");
    BodyParameters b = combine_bodies(parts, names.front(), source + ": links " + joined);
    arm.link_groups.push_back(names);
    if (g == 0) {
      arm.base_load = b;
      continue;
    }
    const std::string where =
        "link '" + names.front() + "'" + (names.size() > 1 ? " (with " + joined + ")" : "");
    if (!(b.mass > 0.0))
      rd.fail(where, "is moved by joint '" + arm.joint_names[g - 1] + "' and must have a mass > 0",
              detail::format_value(b.mass));
    if (!(detail::symmetric_min_eigenvalue(b.I_G) > 1e-12 * std::max(1.0, b.I_G.norm())))
      rd.fail(where, "is moved by a joint and needs a positive definite inertia",
              detail::format_value(b.I_G));
    arm.links.push_back(b);
  }
  return arm;
}

/// Import from a file (see import_urdf_string); errors name the path as given.
[[nodiscard]] inline UrdfArm import_urdf_file(const std::string& path, const UrdfOptions& opt) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open the URDF file");
  std::ostringstream os;
  os << in.rdbuf();
  return import_urdf_string(os.str(), opt, path);
}

/// The engine's mount (DH frame 0 in the NED-style vehicle frame) of an arm whose base_link sits
/// at `base_in_vehicle_flu` in the vehicle's FLU frame (the pose a URDF joint from the vehicle's
/// base_link gives it): T = [Rx(π), 0] · base_in_vehicle_flu · arm.base_dh0. This is the one
/// FLU → NED conversion of the import.
[[nodiscard]] inline Transform mount_from_flu(const UrdfArm& arm,
                                              const Transform& base_in_vehicle_flu) {
  Transform F;
  F.R = detail::flu_to_ned();
  return F * base_in_vehicle_flu * arm.base_dh0;
}

/// Put the arm into `c`: mount (see mount_from_flu), joints, links, tool; with fold_base, the
/// base load (links rigid with base_link) is folded into the vehicle.
inline void attach_urdf_arm(ChainParameters& c, const UrdfArm& arm,
                            const Transform& base_in_vehicle_flu, bool fold_base) {
  c.mount = mount_from_flu(arm, base_in_vehicle_flu);
  c.joints = arm.joints;
  c.links = arm.links;
  c.tool = arm.tool;
  if (fold_base && arm.base_load.mass > 0.0) {
    Transform F;
    F.R = detail::flu_to_ned();
    const Transform X = F * base_in_vehicle_flu;  // base_link in the vehicle frame
    const BodyParameters base = express_body(X, arm.base_load, arm.source + ": base links");
    c.vehicle =
        combine_bodies({c.vehicle, base}, c.vehicle.name, arm.source + ": vehicle and base");
  }
}

inline std::string UrdfArm::report() const {
  std::ostringstream os;
  os.precision(10);
  auto line = [&](const Transform& X) {
    const Eigen::IOFormat f(Eigen::FullPrecision, Eigen::DontAlignCols, ", ", "; ", "", "", "[",
                            "]");
    std::ostringstream s;
    s.precision(10);
    s << "R = " << X.R.format(f) << ", r = " << X.r.transpose().format(f);
    return s.str();
  };
  os << source << ": " << joints.size() << " joints, standard DH (A_i = Rz(theta + q) Tz(d) "
     << "Tx(a) Rx(alpha)) [m, rad]\n";
  os << "  i  joint                type       a             alpha         d             theta\n";
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const JointParameters& j = joints[i];
    char buf[256];
    std::snprintf(buf, sizeof buf, "  %-2zu %-20s %-10s % .9f  % .9f  % .9f  % .9f\n", i + 1,
                  joint_names[i].c_str(), j.type == JointType::Revolute ? "revolute" : "prismatic",
                  j.a, j.alpha, j.d, j.theta);
    os << buf;
  }
  os << "  base: DH frame 0 in base_link: " << line(base_dh0) << "\n";
  os << "  tool: tip_link in DH frame n: " << line(tool) << "\n";
  for (std::size_t g = 0; g < link_groups.size(); ++g) {
    os << (g == 0 ? "  base (fixed to the vehicle):" : "  body " + std::to_string(g) + ":");
    for (const std::string& l : link_groups[g]) os << " " << l;
    os << "\n";
  }
  if (base_load.mass > 0.0) os << "  base load: " << base_load.mass << " kg\n";
  os << "  dry links (no hydrodynamics):";
  if (dry_links.empty()) os << " none";
  for (const std::string& l : dry_links) os << " " << l;
  os << "\n";
  if (!folded_beyond_tip.empty()) {
    os << "  folded into body " << joints.size() << " (below the tip, joints at 0):";
    for (const std::string& l : folded_beyond_tip) os << " " << l;
    os << "\n";
  }
  if (!ignored_links.empty()) {
    os << "  ignored (off the chain):";
    for (const std::string& l : ignored_links) os << " " << l;
    os << "\n";
  }
  return os.str();
}

}  // namespace uvms
