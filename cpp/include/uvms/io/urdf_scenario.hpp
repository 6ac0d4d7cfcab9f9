#pragma once
/// @file
/// The arm of a scenario chain given as a URDF file, and the hydrodynamics files beside it.
///
///   CHAIN = {name, environment, vehicle: BODY, arm: ARM}       (instead of
///   mount/joints/links/tool) ARM   = {urdf: FILE, base_link: NAME, tip_link: NAME,
///            hydrodynamics?: FILE, beyond_tip?: ignore|fold, base_links?: fold|ignore,
///            mount?: {xyz[3], rpy[3]}}
///
/// Files are relative to the directory of the scenario file that names them (a base's too). `mount`
/// is base_link's pose in the vehicle's FLU frame, as a URDF joint from the vehicle's base_link
/// writes it (R = Rz Ry Rx of rpy; default: coincident); the engine's mount is Rx(π) times it
/// (io/urdf.hpp, mount_from_flu). `beyond_tip: fold` folds the links below tip_link into the last
/// body (default: ignored); `base_links: fold` (default) adds the links rigid with base_link to the
/// vehicle. The scenario writer writes the resolved DH model, so a written scenario is
/// self-contained and reads back exactly; the URDF is read once, here, at load time.
///
/// Hydrodynamics file (YAML), per URDF link, in the link's own frame, about its origin, in the
/// engine's signs (magnitudes: M_A and D_lin PSD, D_quad ≥ 0):
///   uvms_hydrodynamics: 1
///   links:
///     NAME: {volume, r_B[3], M_A 6×6?, D_lin 6×6?, D_quad[6]?, drag_norm?, r_D[3]?,
///            frame?: {xyz[3], rpy[3]}}
/// (`frame`: the numbers are given in this frame, placed in the link's frame as a URDF origin;
/// default the link's frame)
/// (a matrix is a list of rows or {diagonal: [...]}). Gazebo Sim's hydrodynamics tag names are
/// accepted for the diagonal terms, with Gazebo's sign (SNAME derivatives, ≤ 0) and converted by
/// negation: xDotU yDotV zDotW kDotP mDotQ nDotR → M_A diagonal, xU yV zW kP mQ nR → D_lin
/// diagonal, xUabsU yVabsV zWabsW kPabsP mQabsQ nRabsR → D_quad. A positive Gazebo value, or a
/// term given both ways, is an error. A link not listed is dry.

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "uvms/io/urdf.hpp"
#include "uvms/model/chain.hpp"

namespace uvms::detail {

/// `file` as given if absolute, else relative to the directory of the file `source`.
inline std::string path_beside(const std::string& source, const std::string& file) {
  const std::filesystem::path f(file);
  if (f.is_absolute()) return file;
  return (std::filesystem::path(source).parent_path() / f).string();
}

inline const char* const kGazeboAddedMass[6] = {"xDotU", "yDotV", "zDotW",
                                                "kDotP", "mDotQ", "nDotR"};
inline const char* const kGazeboLinear[6] = {"xU", "yV", "zW", "kP", "mQ", "nR"};
inline const char* const kGazeboQuadratic[6] = {"xUabsU", "yVabsV", "zWabsW",
                                                "kPabsP", "mQabsQ", "nRabsR"};

/// The `links:` of a hydrodynamics document (see @file), read with the scenario reader `rd`.
template <class Reader>
std::map<std::string, LinkHydrodynamics> read_hydrodynamics(const Reader& rd,
                                                            const YAML::Node& root) {
  rd.check_map(root, "", {"uvms_hydrodynamics", "links"});
  rd.integer(root["uvms_hydrodynamics"], "uvms_hydrodynamics", 1, 1);
  const YAML::Node ls = root["links"];
  if (!ls.IsMap()) rd.fail_node("links", "must be a mapping from link names", ls);
  std::map<std::string, LinkHydrodynamics> out;
  for (const auto& kv : ls) {
    const std::string name = rd.string(kv.first, "links (a key)");
    const std::string p = Reader::join("links", name);
    const YAML::Node n = kv.second;
    rd.check_map(n, p, {"volume", "r_B"},
                 {"frame", "M_A",   "D_lin",  "D_quad", "drag_norm", "r_D",    "xDotU",  "yDotV",
                  "zDotW", "kDotP", "mDotQ",  "nDotR",  "xU",        "yV",     "zW",     "kP",
                  "mQ",    "nR",    "xUabsU", "yVabsV", "zWabsW",    "kPabsP", "mQabsQ", "nRabsR"});
    LinkHydrodynamics h;
    h.volume = rd.number(n["volume"], Reader::join(p, "volume"));
    if (!(h.volume >= 0.0))
      rd.fail(Reader::join(p, "volume"), "must be >= 0", n["volume"].Scalar());
    h.r_B = rd.template fixed<3>(n["r_B"], Reader::join(p, "r_B"));
    if (n["frame"]) {
      const std::string fp = Reader::join(p, "frame");
      rd.check_map(n["frame"], fp, {}, {"xyz", "rpy"});
      if (n["frame"]["xyz"])
        h.frame.r = rd.template fixed<3>(n["frame"]["xyz"], Reader::join(fp, "xyz"));
      if (n["frame"]["rpy"])
        h.frame.R = rpy_matrix(rd.template fixed<3>(n["frame"]["rpy"], Reader::join(fp, "rpy")));
    }
    if (n["M_A"]) h.M_A = rd.template matrix<6, 6>(n["M_A"], Reader::join(p, "M_A"));
    if (n["D_lin"])
      h.damping.D_lin = rd.template matrix<6, 6>(n["D_lin"], Reader::join(p, "D_lin"));
    if (n["D_quad"])
      h.damping.D_quad = rd.template fixed<6>(n["D_quad"], Reader::join(p, "D_quad"));
    if (n["drag_norm"])
      h.damping.drag_norm = rd.number(n["drag_norm"], Reader::join(p, "drag_norm"));
    if (n["r_D"]) h.damping.r_D = rd.template fixed<3>(n["r_D"], Reader::join(p, "r_D"));
    // Gazebo's names: SNAME derivatives (≤ 0), negated into magnitudes
    auto gazebo = [&](const char* const(&tags)[6], const char* ours, auto&& set) {
      for (int k = 0; k < 6; ++k) {
        if (!n[tags[k]]) continue;
        const std::string tp = Reader::join(p, tags[k]);
        if (n[ours])
          rd.fail(tp, std::string("is given twice (also as ") + ours + ")", n[tags[k]].Scalar());
        const double v = rd.number(n[tags[k]], tp);
        if (v > 0.0)
          rd.fail(tp, "is a Gazebo hydrodynamic derivative and must be <= 0 (it is negated)",
                  n[tags[k]].Scalar());
        set(k, -v);
      }
    };
    gazebo(kGazeboAddedMass, "M_A", [&](int k, double v) { h.M_A(k, k) = v; });
    gazebo(kGazeboLinear, "D_lin", [&](int k, double v) { h.damping.D_lin(k, k) = v; });
    gazebo(kGazeboQuadratic, "D_quad", [&](int k, double v) { h.damping.D_quad[k] = v; });
    try {
      require_symmetric_psd(p + ".M_A", h.M_A, false);
      const Matrix6 D_sym = 0.5 * (h.damping.D_lin + h.damping.D_lin.transpose());
      require_symmetric_psd(p + ".D_lin (symmetric part)", D_sym, false);
      require_nonnegative(p + ".D_quad", h.damping.D_quad);
      require_nonnegative(p + ".drag_norm", h.damping.drag_norm);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(rd.source() + ": " + e.what());
    }
    out.emplace(name, h);
  }
  return out;
}

/// A hydrodynamics file (see @file); errors name the file.
template <class Reader>
std::map<std::string, LinkHydrodynamics> load_hydrodynamics_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the hydrodynamics file");
  std::ostringstream os;
  os << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(os.str());
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(path + ": not valid YAML: " + e.what());
  }
  return read_hydrodynamics(Reader(path), root);
}

/// A scenario CHAIN whose arm is a URDF file (see @file), read with the scenario reader `rd`.
template <class Reader>
ChainParameters urdf_chain(const Reader& rd, const YAML::Node& n, const std::string& p) {
  rd.check_map(n, p, {"name", "environment", "vehicle", "arm"});
  ChainParameters c;
  c.name = rd.string(n["name"], Reader::join(p, "name"));
  rd.read_struct(n["environment"], Reader::join(p, "environment"), c.environment);
  rd.read_struct(n["vehicle"], Reader::join(p, "vehicle"), c.vehicle);
  const YAML::Node a = n["arm"];
  const std::string ap = Reader::join(p, "arm");
  rd.check_map(a, ap, {"urdf", "base_link", "tip_link"},
               {"hydrodynamics", "beyond_tip", "base_links", "mount"});
  UrdfOptions opt;
  opt.base_link = rd.string(a["base_link"], Reader::join(ap, "base_link"));
  opt.tip_link = rd.string(a["tip_link"], Reader::join(ap, "tip_link"));
  if (a["beyond_tip"]) {
    const std::string v = rd.string(a["beyond_tip"], Reader::join(ap, "beyond_tip"));
    if (v != "ignore" && v != "fold")
      rd.fail(Reader::join(ap, "beyond_tip"), "must be 'ignore' or 'fold'", "'" + v + "'");
    opt.beyond_tip = v == "fold" ? BeyondTip::Fold : BeyondTip::Ignore;
  }
  bool fold_base = true;
  if (a["base_links"]) {
    const std::string v = rd.string(a["base_links"], Reader::join(ap, "base_links"));
    if (v != "ignore" && v != "fold")
      rd.fail(Reader::join(ap, "base_links"), "must be 'fold' or 'ignore'", "'" + v + "'");
    fold_base = v == "fold";
  }
  Transform mount;
  if (a["mount"]) {
    const std::string mp = Reader::join(ap, "mount");
    rd.check_map(a["mount"], mp, {}, {"xyz", "rpy"});
    if (a["mount"]["xyz"])
      mount.r = rd.template fixed<3>(a["mount"]["xyz"], Reader::join(mp, "xyz"));
    if (a["mount"]["rpy"])
      mount.R = rpy_matrix(rd.template fixed<3>(a["mount"]["rpy"], Reader::join(mp, "rpy")));
  }
  const std::string urdf = path_beside(rd.source(), rd.string(a["urdf"], Reader::join(ap, "urdf")));
  if (a["hydrodynamics"]) {
    const std::string hf =
        path_beside(rd.source(), rd.string(a["hydrodynamics"], Reader::join(ap, "hydrodynamics")));
    opt.hydrodynamics = load_hydrodynamics_file<Reader>(hf);
  }
  UrdfArm arm;
  try {
    arm = import_urdf_file(urdf, opt);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(rd.source() + ": " + ap + ": " + e.what());
  }
  try {
    attach_urdf_arm(c, arm, mount, fold_base);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(rd.source() + ": " + ap + ": " + e.what());
  }
  return c;
}

}  // namespace uvms::detail
