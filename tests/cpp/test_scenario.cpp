// Scenario files (io/scenario.hpp): the paper's scenario round-trips exactly, the committed
// scenarios/paper.yaml reproduces paper_case_study(), and every validation rule gives an error
// naming the file, the key path and the value.

#ifdef UVMS_HAVE_YAML

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "uvms/io/scenario.hpp"
#include "uvms/sim/case_study.hpp"
#include "uvms/sim/faults.hpp"

namespace scenario_test {
namespace {

using uvms::load_scenario_string;

std::string paper_yaml() { return uvms::scenario_to_yaml(uvms::paper_case_study(), "paper"); }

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
  const uvms::CaseStudy cs = uvms::paper_case_study();
  const uvms::Scenario sc = load_scenario_string(paper_yaml(), "paper.yaml");
  EXPECT_TRUE(uvms::same_case_study(sc.cs, cs));
  EXPECT_EQ(sc.name, "paper");
  EXPECT_EQ(sc.mode, "realtime");
  EXPECT_EQ(uvms::scenario_to_yaml(sc.cs, "paper"), paper_yaml());  // a fixed point
}

TEST(Scenario, LiteralKThetaReadingRoundTripsExactly) {
  const uvms::CaseStudy cs = uvms::paper_case_study(uvms::KThetaReading::Literal);
  const uvms::Scenario sc = load_scenario_string(uvms::scenario_to_yaml(cs), "x.yaml");
  EXPECT_TRUE(uvms::same_case_study(sc.cs, cs));
}

TEST(Scenario, CommittedPaperFileReproducesTheCaseStudy) {
  const std::string path = std::string(UVMS_SCENARIO_DIR) + "/paper.yaml";
  const uvms::Scenario sc = uvms::load_scenario_file(path);
  EXPECT_TRUE(uvms::same_case_study(sc.cs, uvms::paper_case_study()));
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
  EXPECT_EQ(sc.cs.controller.lambda_p0, 0.5);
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
  EXPECT_EQ(bare.cs.ik.max_error_p, defaults.max_error_p);
  EXPECT_EQ(bare.cs.ik.qddot_max, defaults.qddot_max);
  EXPECT_FALSE(bare.cs.ik.exact_sigma_min);
  // changed, .inf for "no limit", and the exact σ_min path: loaded, and written back exactly
  uvms::CaseStudy cs = uvms::paper_case_study();
  cs.ik.max_error_p = 0.25;
  cs.ik.max_error_o = std::numeric_limits<double>::infinity();
  cs.ik.qdot_max = 1.5;
  cs.ik.qddot_max = std::numeric_limits<double>::infinity();
  cs.ik.exact_sigma_min = true;
  const std::string yaml = uvms::scenario_to_yaml(cs, "limits");
  EXPECT_NE(yaml.find("  max_error_o: .inf"), std::string::npos) << yaml;
  const uvms::Scenario sc = load_scenario_string(yaml, "limits.yaml");
  EXPECT_TRUE(uvms::same_case_study(sc.cs, cs));
  EXPECT_EQ(sc.cs.ik.qdot_max, 1.5);
  EXPECT_TRUE(sc.cs.ik.exact_sigma_min);
  EXPECT_FALSE(uvms::same_case_study(sc.cs, uvms::paper_case_study()));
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
uvms::CaseStudy faulted_case_study() {
  uvms::CaseStudy cs = uvms::paper_case_study();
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
  const uvms::CaseStudy cs = faulted_case_study();
  const std::string text = uvms::scenario_to_yaml(cs, "faulted");
  EXPECT_NE(text.find("\nfaults:\n"), std::string::npos);
  const uvms::Scenario sc = load_scenario_string(text, "faulted.yaml");
  EXPECT_TRUE(uvms::same_case_study(sc.cs, cs));
  EXPECT_EQ(uvms::scenario_to_yaml(sc.cs, "faulted"), text);
  // no fault: no faults section (paper.yaml is unchanged)
  EXPECT_EQ(paper_yaml().find("faults:"), std::string::npos);
  uvms::CaseStudy other = cs;
  other.faults.payload_time = 21.0;
  EXPECT_FALSE(uvms::same_case_study(other, cs));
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
  EXPECT_FALSE(sc.cs.faults.any());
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
