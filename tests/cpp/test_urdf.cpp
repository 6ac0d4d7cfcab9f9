// The URDF reader (io/urdf.hpp): the chain found, fixed joints folded, beyond_tip, the FLU -> NED
// mount, and every error named by file, element and value. The dynamics of imported models are
// checked against Pinocchio's URDF parser in tests/python/test_urdf.py.

#if defined(UVMS_HAVE_URDF) && defined(UVMS_HAVE_YAML)

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "support/expect.hpp"
#include "support/source_tree.hpp"
#include "uvms/io/scenario.hpp"
#include "uvms/io/urdf.hpp"

namespace uvms::urdf_test {
namespace {

constexpr double kHalfPi = 1.5707963267948966;

const char* const kTwoLinks = R"(<?xml version="1.0"?>
<robot name="two">
  <link name="base"><inertial><mass value="3"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><dynamics damping="0.25"/></joint>
  <link name="l1"><inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <joint name="cover" type="fixed"><parent link="l1"/><child link="c1"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/></joint>
  <link name="c1"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j2" type="prismatic"><parent link="c1"/><child link="l2"/>
    <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/><axis xyz="0 0 1"/></joint>
  <link name="l2"><inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="grip" type="fixed"><parent link="l2"/><child link="jaw"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/></joint>
  <link name="jaw"><inertial><mass value="0.25"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="side" type="fixed"><parent link="l1"/><child link="camera"/></joint>
  <link name="camera"/>
</robot>
)";

UrdfOptions options(const std::string& base = "base", const std::string& tip = "l2") {
  UrdfOptions o;
  o.base_link = base;
  o.tip_link = tip;
  return o;
}

TEST(Urdf, FindsTheChainFoldsFixedJointsAndListsTheRest) {
  const UrdfArm arm = import_urdf_string(kTwoLinks, options(), "two.urdf");
  ASSERT_EQ(arm.joints.size(), 2u);
  EXPECT_EQ(arm.joint_names, (std::vector<std::string>{"j1", "j2"}));
  EXPECT_EQ(arm.joints[0].type, JointType::Revolute);
  EXPECT_EQ(arm.joints[1].type, JointType::Prismatic);
  EXPECT_EQ(arm.joints[0].friction, 0.25);
  // l1 and c1 are one body: 2 kg, CoM at 0.2 m along the common normal (x_1 here)
  EXPECT_EQ(arm.link_groups[1], (std::vector<std::string>{"l1", "c1"}));
  EXPECT_NEAR(arm.links[0].mass, 2.0, 1e-15);
  // the prismatic axis (z turned by pitch pi/2: along x, 0.1 m up) meets axis 1 at 0.1 m:
  // intersecting axes, a = 0, d = 0.1, x_1 = z_0 x z_1 = y, alpha = pi/2
  EXPECT_NEAR(arm.joints[0].a, 0.0, 1e-12);
  EXPECT_NEAR(arm.joints[0].d, 0.1, 1e-12);
  EXPECT_NEAR(arm.joints[0].alpha, kHalfPi, 1e-12);
  EXPECT_EQ(arm.ignored_links, (std::vector<std::string>{"jaw", "camera"}));
  EXPECT_EQ(arm.base_load.mass, 3.0);
  EXPECT_EQ(arm.dry_links.size(), 4u);  // base, l1, c1, l2: no hydrodynamics given
  EXPECT_NE(arm.report().find("dry links (no hydrodynamics): base l1 c1 l2"), std::string::npos)
      << arm.report();
}

TEST(Urdf, FoldsTheLinksBelowTheTipOnRequest) {
  UrdfOptions o = options();
  o.beyond_tip = BeyondTip::Fold;
  const UrdfArm arm = import_urdf_string(kTwoLinks, o, "two.urdf");
  EXPECT_EQ(arm.folded_beyond_tip, (std::vector<std::string>{"jaw"}));
  EXPECT_NEAR(arm.links[1].mass, 0.75, 1e-15);
  // CoM of l2 + jaw: (0.5 * 0.05 + 0.25 * 0.1) / 0.75 along the prismatic axis from l2's origin
  const Vector3 c = arm.tool.R.transpose() * (arm.links[1].r_G - arm.tool.r);  // in l2's frame
  EXPECT_MATRIX_NEAR(c, Vector3(0.0, 0.0, (0.025 + 0.025) / 0.75), 1e-12);
}

TEST(Urdf, MountConvertsFluToNedOnce) {
  const UrdfArm arm = import_urdf_string(kTwoLinks, options(), "two.urdf");
  Transform flu;  // base_link 0.5 m forward, 0.25 m up, axes those of the vehicle's FLU frame
  flu.r = Vector3(0.5, 0.0, 0.25);
  const Transform m = mount_from_flu(arm, flu);
  EXPECT_MATRIX_NEAR(m.R, Matrix3(Vector3(1, -1, -1).asDiagonal()) * arm.base_dh0.R, 1e-15);
  EXPECT_MATRIX_NEAR(m.r,
                     Vector3(0.5, 0.0, -0.25) + m.R * Vector3::Zero() +
                         Matrix3(Vector3(1, -1, -1).asDiagonal()) * arm.base_dh0.r,
                     1e-15);
  ChainParameters c;
  attach_urdf_arm(c, arm, flu, /*fold_base=*/true);
  EXPECT_NEAR(c.vehicle.mass, 1.0 + 3.0, 1e-15);  // the default vehicle plus the base link
  EXPECT_NO_THROW(ChainModel{c});
}

void expect_error(const std::string& text, const UrdfOptions& o, const std::string& message) {
  try {
    (void)import_urdf_string(text, o, "bad.urdf");
    ADD_FAILURE() << "no throw; expected " << message;
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("bad.urdf: ", 0), 0u) << what;
    EXPECT_NE(what.find(message), std::string::npos) << what << "\n  expected: " << message;
  }
}

std::string edit(std::string s, const std::string& from, const std::string& to) {
  const auto k = s.find(from);
  EXPECT_NE(k, std::string::npos) << from;
  return s.replace(k, from.size(), to);
}

TEST(Urdf, EveryErrorNamesTheFileTheElementAndTheValue) {
  const std::string t = kTwoLinks;
  const UrdfOptions o = options();
  expect_error(edit(t, "</robot>", ""), o, "not valid XML");
  expect_error("<robt/>", o, "(document): must have a <robot> element");
  expect_error(t, options("base", "hand"), "tip_link: no such link in the file (got 'hand')");
  expect_error(t, options("bas", "l2"), "base_link: no such link in the file (got 'bas')");
  expect_error(t, options("l2", "base"), "tip_link: is not below base_link 'l2' (got 'base')");
  expect_error(edit(t, "<child link=\"l1\"/>", "<child link=\"l9\"/>"), o,
               "joint 'j1' <child link>: no such link (got l9)");
  expect_error(edit(t, "<axis xyz=\"0 0 1\"/><dynamics", "<axis xyz=\"0 0 0\"/><dynamics"), o,
               "joint 'j1' <axis xyz>: must not be zero (got [0; 0; 0])");
  expect_error(edit(t, "<axis xyz=\"0 0 1\"/><dynamics", "<axis xyz=\"0 0\"/><dynamics"), o,
               "joint 'j1' <axis xyz>: must be 3 numbers (got '0 0')");
  expect_error(edit(t, "<mass value=\"1\"/>", "<mass value=\"-1\"/>"), o,
               "link 'l1' <inertial> <mass value>: must be >= 0 (got -1)");
  expect_error(edit(t, "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\"",
                    "ixx=\"0.01\" ixy=\"0.5\" ixz=\"0\" iyy=\"0.02\""),
               o, "link 'l1' <inertial> <inertia>: must be positive semidefinite (got [0.01, 0.5");
  expect_error(edit(t, "type=\"revolute\"", "type=\"floating\""), o,
               "joint 'j1': is on the chain: only revolute, continuous, prismatic and fixed joints "
               "can be (got type 'floating')");
  expect_error(edit(t, "type=\"revolute\"", "type=\"planar\""), o, "(got type 'planar')");
  expect_error(edit(t, "type=\"revolute\"", "type=\"hinge\""), o,
               "joint 'j1' type: unknown joint type (got 'hinge')");
  expect_error(edit(t, "<dynamics damping=\"0.25\"/>", "<mimic joint=\"j2\"/>"), o,
               "joint 'j1': is a mimic joint on the chain");
  expect_error(edit(t, "<dynamics damping=\"0.25\"/>", "<dynamics damping=\"-1\"/>"), o,
               "joint 'j1' <dynamics damping>: must be >= 0 (got -1)");
  expect_error(edit(t, "<link name=\"c1\">", "<link name=\"l1\">"), o,
               "link 'l1': is defined twice");
  expect_error(edit(t, "<origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/>", "<origin xyz=\"0 0 nan\"/>"), o,
               "joint 'j1' <origin> xyz: must be finite (got '0 0 nan')");
  // a moving link without mass
  expect_error(edit(t, "<mass value=\"0.5\"/>", "<mass value=\"0\"/>"), o,
               "link 'l2': is moved by joint 'j2' and must have a mass > 0 (got 0)");
  // hydrodynamics for a link that is not in the file
  UrdfOptions h = o;
  h.hydrodynamics["l7"] = LinkHydrodynamics{};
  expect_error(t, h, "hydrodynamics: names a link that is not in the file (got l7)");
  // quadratic damping on axes that the DH frame does not share
  UrdfOptions q = o;
  q.hydrodynamics["l2"].damping.D_quad = Vector6::Ones();
  EXPECT_NO_THROW((void)import_urdf_string(t, q, "ok.urdf"));  // l2's axes are DH-aligned
  q.hydrodynamics.clear();
  q.hydrodynamics["l1"].damping.D_quad = Vector6::Ones();
  // (a rotated fixed joint inside body 1 turns axis 2, so DH frame 1, against l1's axes)
  expect_error(edit(t, "<origin xyz=\"0.2 0 0\" rpy=\"0 0 0\"/></joint>\n  <link name=\"c1\">",
                    "<origin xyz=\"0.2 0 0\" rpy=\"0.3 0.2 0.1\"/></joint>\n  <link name=\"c1\">"),
               q, "link 'l1' quadratic damping");
  // a file that cannot be opened
  try {
    (void)import_urdf_file("/nonexistent/arm.urdf", o);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/arm.urdf: cannot open the URDF file");
  }
}

TEST(Urdf, TheIndustrialArmImportsAndReports) {
  const UrdfArm arm = import_urdf_file((test::test_data_dir() / "industrial7.urdf").string(),
                                       options("base_link", "tool0"));
  EXPECT_EQ(arm.joints.size(), 7u);
  const std::string r = arm.report();
  EXPECT_NE(r.find("7 joints, standard DH"), std::string::npos) << r;
  EXPECT_NE(r.find("ignored (off the chain): camera_link gripper_base finger_left finger_right"),
            std::string::npos)
      << r;
  ChainParameters c;
  attach_urdf_arm(c, arm, Transform{}, true);
  EXPECT_NO_THROW(ChainModel{c});
}

TEST(Urdf, ABasesFilesStayRelativeToTheBase) {
  // a scenario in another directory on a base whose arm is a URDF: the base's `urdf` and
  // `hydrodynamics` are relative to the base, the top file's own to the top file
  namespace fs = std::filesystem;
  const fs::path shipped = test::scenario_dir() / "bluerov2_alpha5.yaml";
  const fs::path dir = fs::temp_directory_path() / "uvms_urdf_test_base" / "elsewhere";
  fs::remove_all(dir.parent_path());
  fs::create_directories(dir);
  const std::string rel = fs::relative(shipped, dir).generic_string();
  ASSERT_EQ(rel.rfind("../", 0), 0u) << rel;  // a relative base in another directory
  { std::ofstream(dir / "child.yaml") << "base: " << rel << "\nname: child\n"; }
  const Scenario want = load_scenario_file(shipped.string());
  Scenario child = load_scenario_file((dir / "child.yaml").string());
  EXPECT_EQ(child.name, "child");
  child.name = want.name;
  EXPECT_TRUE(same_scenario(child, want));
  // a base of a base (the thruster scenario on the shipped one), from the other directory
  {
    std::ofstream(dir / "grandchild.yaml")
        << "base: "
        << fs::relative(shipped.parent_path() / "bluerov2_alpha5_thrusters.yaml", dir)
               .generic_string()
        << "\nname: grandchild\n";
  }
  EXPECT_NO_THROW((void)load_scenario_file((dir / "grandchild.yaml").string()));
  // a file the top file names is relative to the top file: the base's URDF is still found, the
  // top file's hydrodynamics file is looked for beside it
  {
    std::ofstream(dir / "own.yaml")
        << "base: " << rel << "\nplant:\n  arm:\n    hydrodynamics: mine.yaml\n";
  }
  try {
    (void)load_scenario_file((dir / "own.yaml").string());
    ADD_FAILURE() << "a missing hydrodynamics file loaded";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir / "mine.yaml").string() + ": cannot open the hydrodynamics file"),
              std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace uvms::urdf_test

#endif
