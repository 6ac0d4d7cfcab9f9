// Scenario files (io/scenario_reader.hpp, io/scenario_writer.hpp): the paper's scenario
// round-trips exactly, the committed scenarios/paper.yaml reproduces paper_scenario(), every
// validation rule gives an error naming the file, the key path and the value, and `base:` files
// merge as documented.

#ifdef UVMS_HAVE_YAML

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "support/source_tree.hpp"
#include "uvms/io/scenario.hpp"
#include "uvms/sim/faults.hpp"
#include "uvms/sim/paper.hpp"

namespace scenario_test {
namespace {

using uvms::load_scenario_string;

std::string paper_yaml() { return uvms::scenario_to_yaml(uvms::paper_scenario(), "paper"); }

std::string replace_first(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << "test bug: '" << from << "' not in the scenario";
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

/// Loading `text` as paper.yaml throws std::invalid_argument containing every fragment.
void expect_error(const std::string& text, const std::vector<std::string>& fragments) {
  try {
    (void)load_scenario_string(text, "paper.yaml");
    ADD_FAILURE() << "no error; expected: " << fragments.front();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const std::string& f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind("paper.yaml: ", 0), 0u) << msg;
  }
}

TEST(Scenario, PaperCaseStudyRoundTripsExactly) {
  const uvms::Scenario cs = uvms::paper_scenario();
  const uvms::Scenario sc = load_scenario_string(paper_yaml(), "paper.yaml");
  EXPECT_TRUE(uvms::same_scenario(sc, cs));
  EXPECT_EQ(sc.name, "paper");
  EXPECT_EQ(sc.mode, "realtime");
  EXPECT_EQ(uvms::scenario_to_yaml(sc, "paper"), paper_yaml());  // a fixed point
}

TEST(Scenario, LiteralKThetaReadingRoundTripsExactly) {
  const uvms::Scenario cs = uvms::paper_scenario(uvms::KThetaReading::Literal);
  const uvms::Scenario sc = load_scenario_string(uvms::scenario_to_yaml(cs), "x.yaml");
  EXPECT_TRUE(uvms::same_scenario(sc, cs));
}

TEST(Scenario, CommittedPaperFileReproducesTheCaseStudy) {
  const std::string path = (uvms::test::scenario_dir() / "paper.yaml").string();
  const uvms::Scenario sc = uvms::load_scenario_file(path);
  EXPECT_TRUE(uvms::same_scenario(sc, uvms::paper_scenario()));
  // the committed file is the writer's output under a comment header
  std::ifstream in(path);
  std::ostringstream os;
  os << in.rdbuf();
  const std::string text = os.str(), body = paper_yaml();
  ASSERT_GE(text.size(), body.size());
  EXPECT_EQ(text.substr(text.size() - body.size()), body);
}

TEST(Scenario, ChangedValueIsLoaded) {
  const auto sc = load_scenario_string(
      replace_first(paper_yaml(), "lambda_p0: 0.4", "lambda_p0: 0.5"), "paper.yaml");
  EXPECT_EQ(sc.controller.lambda_p0, 0.5);
}

TEST(Scenario, IkLimitsAreOptionalAcceptInfinityAndRoundTrip) {
  // absent: IkConfig's defaults
  std::string text = paper_yaml();
  for (const char* line :
       {"  max_error_p: 0.1", "  max_error_o: 0.2", "  qdot_max: 2", "  qddot_max: 20"}) {
    const auto start = text.find(line);
    ASSERT_NE(start, std::string::npos) << line;
    text.erase(start, text.find('\n', start) + 1 - start);
  }
  const uvms::IkConfig defaults;
  const uvms::Scenario bare = load_scenario_string(text, "paper.yaml");
  EXPECT_EQ(bare.ik.max_error_p, defaults.max_error_p);
  EXPECT_EQ(bare.ik.qddot_max, defaults.qddot_max);
  EXPECT_FALSE(bare.ik.exact_sigma_min);
  // changed, .inf for "no limit", and the exact σ_min path: loaded, and written back exactly
  uvms::Scenario cs = uvms::paper_scenario();
  cs.ik.max_error_p = 0.25;
  cs.ik.max_error_o = std::numeric_limits<double>::infinity();
  cs.ik.qdot_max = 1.5;
  cs.ik.qddot_max = std::numeric_limits<double>::infinity();
  cs.ik.exact_sigma_min = true;
  const std::string yaml = uvms::scenario_to_yaml(cs, "limits");
  EXPECT_NE(yaml.find("  max_error_o: .inf"), std::string::npos) << yaml;
  const uvms::Scenario sc = load_scenario_string(yaml, "limits.yaml");
  EXPECT_TRUE(uvms::same_scenario(sc, cs));
  EXPECT_EQ(sc.ik.qdot_max, 1.5);
  EXPECT_TRUE(sc.ik.exact_sigma_min);
  EXPECT_FALSE(uvms::same_scenario(sc, uvms::paper_scenario()));
  // bad values name the key and the value
  expect_error(replace_first(paper_yaml(), "  qdot_max: 2", "  qdot_max: 0"),
               {"ik.qdot_max", "must be > 0", "0"});
  expect_error(replace_first(paper_yaml(), "  max_error_p: 0.1", "  max_error_p: .nan"),
               {"ik.max_error_p", "finite"});
  expect_error(replace_first(paper_yaml(), "  qddot_max: 20", "  qddot_max: -1"),
               {"ik.qddot_max", "-1"});
  expect_error(replace_first(paper_yaml(), "  qdot_max: 2", "  qdot_max: 2\n  exact_sigma_min: 3"),
               {"ik.exact_sigma_min"});
}

TEST(Scenario, UnknownKeyIsNamed) {
  expect_error(replace_first(paper_yaml(), "  lambda_p0: 0.4", "  lamda_p0: 0.4"),
               {"controller.lamda_p0: unknown key", "(got lamda_p0)"});
  expect_error(replace_first(paper_yaml(), "      adapt: true", "      adapt: true\n      Kv: 1"),
               {"controller.bodies[0].Kv: unknown key"});
}

TEST(Scenario, MissingKeyIsNamed) {
  expect_error(replace_first(paper_yaml(), "  lambda_o0: 0.6  # Eq. (10) [1/s]\n", ""),
               {"controller.lambda_o0: missing key"});
  expect_error(replace_first(paper_yaml(), "    volume: 5.45454", "    volumen: 5.45454"),
               {"plant.vehicle.volumen: unknown key"});
}

TEST(Scenario, WrongSizeIsNamed) {
  expect_error(replace_first(paper_yaml(), "lambda: [0.9, 0.9, 0.9, 0.9, 0.9, 0.9]",
                             "lambda: [0.9, 0.9, 0.9, 0.9, 0.9]"),
               {"controller.lambda: must have 6 entries", "[0.9, 0.9, 0.9, 0.9, 0.9]"});
  expect_error(replace_first(paper_yaml(), "r_G: [0, 0, 0.061]", "r_G: [0, 0, 0.061, 1]"),
               {"plant.vehicle.r_G: must have 3 entries", "[0, 0, 0.061, 1]"});
}

TEST(Scenario, NonFiniteNumberIsNamed) {
  expect_error(replace_first(paper_yaml(), "mass: 5454.54", "mass: .nan"),
               {"plant.vehicle.mass: must be finite", "(got .nan)"});
  expect_error(replace_first(paper_yaml(), "K_p: 20", "K_p: .inf"),
               {"ik.K_p: must be finite", "(got .inf)"});
  expect_error(replace_first(paper_yaml(), "g: 9.81", "g: nine"),
               {"plant.environment.g: must be a number", "'nine'"});
}

TEST(Scenario, NonPositiveMassIsNamed) {
  expect_error(replace_first(paper_yaml(), "mass: 80", "mass: -80"),
               {"paper.yaml: plant.links[0].mass: must be > 0", "(got -80)"});
}

TEST(Scenario, InertiaNotSpdIsNamed) {
  expect_error(replace_first(paper_yaml(), "I_G: {diagonal: [100, 30, 100]}",
                             "I_G: {diagonal: [100, -30, 100]}"),
               {"plant.links[0].I_G: must be symmetric positive definite", "-30"});
  expect_error(replace_first(paper_yaml(),
                             "K_v: {diagonal: [600, 600, 600, 800, 800, 800]}  # Eq. (13), SPD\n"
                             "      K_theta: {diagonal: [0.025",
                             "K_v: {diagonal: [600, 600, 600, 800, 800, 0]}\n"
                             "      K_theta: {diagonal: [0.025"),
               {"paper.yaml: controller.bodies[1].K_v: must be symmetric positive definite"});
}

TEST(Scenario, QuaternionFarFromUnitIsNamed) {
  expect_error(replace_first(paper_yaml(), "Q0: [1, 0, 0, 0]", "Q0: [1, 0.1, 0, 0]"),
               {"initial.Q0: must be a unit quaternion", "(got [1, 0.1, 0, 0])"});
}

TEST(Scenario, RateAndStepOutOfRangeAreNamed) {
  expect_error(replace_first(paper_yaml(), "dt: 0.001", "dt: 1e-7"),
               {"run.dt: must be in", "(got 1e-7)"});
  expect_error(replace_first(paper_yaml(), "dt: 0.001", "dt: 0"), {"run.dt", "(got 0)"});
  expect_error(replace_first(paper_yaml(), "plant_substeps: 1", "plant_substeps: 0"),
               {"run.plant_substeps: must be in [1, 1000]", "(got 0)"});
  expect_error(replace_first(paper_yaml(), "duration: 60", "duration: -1"),
               {"run.duration", "(got -1)"});
  expect_error(replace_first(paper_yaml(), "mode: realtime", "mode: fast"),
               {"run.mode: must be 'realtime' or 'lockstep'", "'fast'"});
}

TEST(Scenario, ModelChecksArePrefixedWithFileAndSection) {
  expect_error(replace_first(paper_yaml(), "friction: 30", "friction: -30"),
               {"paper.yaml: plant.joints[0].friction: must be >= 0", "(got -30)"});
  expect_error(replace_first(paper_yaml(), "rho: 1000", "rho: -1000"),
               {"paper.yaml: plant.environment.rho: must be >= 0", "(got -1000)"});
}

/// The paper's case study with every field of FaultConfig set (sim/faults.hpp).
uvms::Scenario faulted_case_study() {
  uvms::Scenario cs = uvms::paper_scenario();
  uvms::FaultConfig& f = cs.faults;
  f.seed = 18446744073709551615ULL;  // 2^64 − 1: the whole range of the seed
  f.noise_p0_W << 0.02, 0.02, 0.03;
  f.noise_attitude.setConstant(0.0017453292519943296);
  f.noise_nu0 << 0.01, 0.01, 0.01, 1e-3, 1e-3, 1e-3;
  f.noise_q = uvms::VectorX::Constant(6, 1e-4);
  f.noise_qdot = uvms::VectorX::Constant(6, 1e-3);
  f.delay_periods = 5;
  f.h0_max << 2000, 2000, 3000, 2000, 3000, std::numeric_limits<double>::infinity();
  f.tau_max = uvms::VectorX::Constant(6, 300.0);
  f.lost_vehicle_direction = 2;
  f.lost_vehicle_direction_time = 20.0;
  f.lost_joint = 6;
  f.lost_joint_time = 25.5;
  f.payload_mass = 20.0;
  f.payload_volume = 0.01;
  f.payload_time = 20.0;
  f.current_step_W << 0.3, 0.3, 0.0;
  f.current_step_time = 30.0;
  f.buoyancy_error = 0.02;
  f.buoyancy_error_time = 0.0;
  cs.controller.adaptation_scale_when_saturated = 0.1;
  return cs;
}

TEST(Scenario, FaultsRoundTripExactly) {
  const uvms::Scenario cs = faulted_case_study();
  const std::string text = uvms::scenario_to_yaml(cs, "faulted");
  EXPECT_NE(text.find("\nfaults:\n"), std::string::npos);
  const uvms::Scenario sc = load_scenario_string(text, "faulted.yaml");
  EXPECT_TRUE(uvms::same_scenario(sc, cs));
  EXPECT_EQ(uvms::scenario_to_yaml(sc, "faulted"), text);
  // no fault: no faults section (paper.yaml is unchanged)
  EXPECT_EQ(paper_yaml().find("faults:"), std::string::npos);
  uvms::Scenario other = cs;
  other.faults.payload_time = 21.0;
  EXPECT_FALSE(uvms::same_scenario(other, cs));
}

TEST(Scenario, FaultErrorsNameKeyAndValue) {
  const std::string base = paper_yaml() + "\nfaults:\n";
  expect_error(base + "  payload_mas: 20\n", {"faults.payload_mas: unknown key", "payload_mass"});
  expect_error(base + "  noise_q: [1, 2]\n", {"faults.noise_q: must have 6 entries", "[1, 2]"});
  expect_error(base + "  noise_p0_W: [0, .nan, 0]\n", {"faults.noise_p0_W[1]: must be finite"});
  expect_error(base + "  noise_nu0: [0, 0, 0, 0, 0, -1]\n",
               {"paper.yaml: faults.noise_nu0: entries must be >= 0"});
  expect_error(base + "  delay_periods: -2\n", {"faults.delay_periods: must be in [0, 10000]"});
  expect_error(base + "  seed: -1\n", {"faults.seed: must be an integer", "'-1'"});
  expect_error(base + "  lost_joint: 7\n", {"faults.lost_joint: must be in [1, 6]", "(got 7)"});
  expect_error(base + "  lost_vehicle_direction: 6\n", {"faults.lost_vehicle_direction"});
  expect_error(base + "  payload_time: -1\n",
               {"paper.yaml: faults.payload_time: must be >= 0", "(got -1)"});
  expect_error(base + "  payload_mass: .inf\n", {"faults.payload_mass: must be finite"});
  expect_error(base + "  buoyancy_error: -1\n", {"faults.buoyancy_error: must be in (-1, 1]"});
  expect_error(base + "  tau_max: [1, 1, 1, 1, 1, 0]\n", {"faults.tau_max: entries must be > 0"});
  expect_error(base + "  current_step_W: [0, 0]\n", {"faults.current_step_W: must have 3"});
  expect_error(base + "  - 1\n", {"faults: must be a mapping"});
  expect_error(replace_first(paper_yaml(), "  freeze_adaptation_when_saturated: false\n",
                             "  freeze_adaptation_when_saturated: false\n"
                             "  adaptation_scale_when_saturated: 2\n"),
               {"controller.adaptation_scale_when_saturated: must be in [0, 1]", "(got 2)"});
  // an empty section and never-times load as no fault
  const uvms::Scenario sc =
      load_scenario_string(base + "  payload_time: .inf\n  payload_mass: 3\n", "paper.yaml");
  EXPECT_FALSE(sc.faults.any());
}

/// A fresh directory for the files of one test.
std::filesystem::path test_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("uvms_scenario_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "sub");
  return dir;
}

void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

/// The error message of loading `path` (empty when it loads).
std::string load_error(const std::filesystem::path& path) {
  try {
    (void)uvms::load_scenario_file(path.string());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, BaseMergesMappingsAndReplacesLists) {
  const auto dir = test_dir("merge");
  write_file(dir / "paper.yaml", paper_yaml());
  // relative to the file: sub/child.yaml names ../paper.yaml
  write_file(dir / "sub" / "child.yaml",
             "base: ../paper.yaml\nname: child\ncontroller:\n  lambda_p0: 0.5\n"
             "initial:\n  q: [0.1, 0, 0, 0, 0, 0]\n");
  const uvms::Scenario child = uvms::load_scenario_file((dir / "sub" / "child.yaml").string());
  uvms::Scenario want = uvms::paper_scenario();
  want.controller.lambda_p0 = 0.5;       // a key of a mapping: the others stay
  want.initial.q << 0.1, 0, 0, 0, 0, 0;  // a list: replaced whole
  EXPECT_TRUE(uvms::same_scenario(child, want));
  EXPECT_EQ(child.name, "child");
  EXPECT_EQ(child.controller.lambda_o0, 0.6);
  // a base of a base, and a list of mappings replaced whole (not merged entry by entry)
  write_file(dir / "sub" / "grandchild.yaml",
             "base: child.yaml\nplant:\n  joints: []\n  links: []\n");
  const std::string err = load_error(dir / "sub" / "grandchild.yaml");
  EXPECT_NE(err.find("grandchild.yaml: "), std::string::npos) << err;
  EXPECT_NE(err.find("controller.lambda: must have 0 entries"), std::string::npos) << err;
  // errors in the merged result name the file loaded
  write_file(dir / "sub" / "bad.yaml", "base: ../paper.yaml\ncontroller:\n  lamda_p0: 1\n");
  EXPECT_NE(load_error(dir / "sub" / "bad.yaml").find("bad.yaml: controller.lamda_p0: unknown key"),
            std::string::npos);
}

TEST(Scenario, BaseArmFormsReplaceEachOther) {
  // a chain's arm is given either as mount/joints/links/tool or as arm: over a base, one form
  // drops the other (a key cannot be removed otherwise); other keys merge as before
  const YAML::Node dh = YAML::Load(
      "plant: {name: p, vehicle: {mass: 1}, mount: {r: [0, 0, 1]}, joints: [1], links: [2], "
      "tool: {r: [0, 0, 0]}}");
  const YAML::Node arm = YAML::Load("plant: {vehicle: {volume: 2}, arm: {urdf: a.urdf}}");
  const YAML::Node m = uvms::detail::merge_scenario(dh, arm)["plant"];
  for (const char* k : {"mount", "joints", "links", "tool"}) EXPECT_FALSE(m[k]) << k;
  EXPECT_EQ(m["arm"]["urdf"].as<std::string>(), "a.urdf");
  EXPECT_EQ(m["name"].as<std::string>(), "p");
  EXPECT_EQ(m["vehicle"]["mass"].as<double>(), 1.0);
  EXPECT_EQ(m["vehicle"]["volume"].as<double>(), 2.0);
  // and back: a DH arm over a URDF arm
  const YAML::Node back = uvms::detail::merge_scenario(arm, YAML::Load("plant: {joints: [3]}"));
  EXPECT_FALSE(back["plant"]["arm"]);
  EXPECT_EQ(back["plant"]["joints"][0].as<int>(), 3);
  // a file that gives both forms keeps both (the reader then names the unknown keys)
  const YAML::Node both =
      uvms::detail::merge_scenario(dh, YAML::Load("plant: {arm: {urdf: a.urdf}, joints: [3]}"));
  EXPECT_TRUE(both["plant"]["arm"]);
  EXPECT_TRUE(both["plant"]["mount"]);
}

TEST(Scenario, BaseCyclesAndMissingBasesNameTheFiles) {
  const auto dir = test_dir("cycle");
  write_file(dir / "a.yaml", "base: b.yaml\nname: a\n");
  write_file(dir / "b.yaml", "base: a.yaml\nname: b\n");
  const std::string cycle = load_error(dir / "a.yaml");
  EXPECT_NE(cycle.find("base: a cycle of bases"), std::string::npos) << cycle;
  EXPECT_NE(cycle.find((dir / "a.yaml").string() + " -> " + (dir / "b.yaml").string() + " -> " +
                       (dir / "a.yaml").string()),
            std::string::npos)
      << cycle;
  write_file(dir / "self.yaml", "base: self.yaml\n");
  EXPECT_NE(load_error(dir / "self.yaml").find("a cycle of bases"), std::string::npos);
  write_file(dir / "orphan.yaml", "base: nope.yaml\nname: x\n");
  const std::string missing = load_error(dir / "orphan.yaml");
  EXPECT_EQ(missing.rfind((dir / "orphan.yaml").string() + ": base: ", 0), 0u) << missing;
  EXPECT_NE(missing.find((dir / "nope.yaml").string() + ": cannot open"), std::string::npos)
      << missing;
  write_file(dir / "listbase.yaml", "base: [a.yaml]\n");
  EXPECT_NE(load_error(dir / "listbase.yaml").find("base: must be a file name"), std::string::npos);
}

TEST(Scenario, DeltaAgainstABaseLoadsBackExactly) {
  const auto dir = test_dir("delta");
  write_file(dir / "paper.yaml", paper_yaml());
  const uvms::Scenario paper = uvms::paper_scenario();
  uvms::Scenario sc = faulted_case_study();
  sc.name = "faulted";
  sc.ik.exact_sigma_min = true;
  const std::string text = uvms::scenario_to_yaml(sc, paper, "paper.yaml");
  EXPECT_EQ(text.rfind("base: paper.yaml\n", 0), 0u) << text;
  EXPECT_EQ(text.find("plant:"), std::string::npos) << text;  // unchanged: not written
  EXPECT_LT(std::count(text.begin(), text.end(), '\n'), 40) << text;
  write_file(dir / "faulted.yaml", text);
  const uvms::Scenario back = uvms::load_scenario_file((dir / "faulted.yaml").string());
  EXPECT_TRUE(uvms::same_scenario(back, sc));
  EXPECT_EQ(back.name, "faulted");
  // a key of the base cannot be removed by a change: refused by name
  uvms::Scenario no_tool = paper;
  uvms::Scenario with_tool = paper;
  with_tool.plant.tool.r << 0, 0, 0.1;
  try {
    (void)uvms::scenario_to_yaml(no_tool, with_tool, "x.yaml");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plant.tool: set in the base"), std::string::npos)
        << e.what();
  }
}

TEST(Scenario, FieldTablesDriveEquality) {
  // every field of the table takes part: change each scalar field of IkConfig in turn
  const uvms::Scenario a = uvms::paper_scenario();
  int fields = 0;
  uvms::for_each_field<uvms::IkConfig>([&](const auto& f) {
    using M = typename std::decay_t<decltype(f)>::Member;
    uvms::Scenario b = a;
    if constexpr (std::is_same_v<M, double>) {
      b.ik.*(f.member) += 1.0;
    } else if constexpr (std::is_same_v<M, bool>) {
      b.ik.*(f.member) = !(b.ik.*(f.member));
    } else {
      b.ik.*(f.member) = uvms::IkMode::WholeSystem;
    }
    EXPECT_FALSE(uvms::same_scenario(a, b)) << f.name;
    ++fields;
  });
  EXPECT_EQ(fields, 12);
  // labels are not compared
  uvms::Scenario c = a;
  c.name = "other";
  c.mode = "lockstep";
  EXPECT_TRUE(uvms::same_scenario(a, c));
}

TEST(Scenario, FileErrors) {
  try {
    (void)uvms::load_scenario_file("/nonexistent/nope.yaml");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/nope.yaml: cannot open"), std::string::npos);
  }
  expect_error("plant: [1, 2\n", {"not valid YAML"});
  expect_error("", {"empty scenario"});
}

}  // namespace
}  // namespace scenario_test

#endif  // UVMS_HAVE_YAML
