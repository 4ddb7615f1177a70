// Loading: what a URDF turns into, what is refused and how the refusal reads, and the S-R-S check.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "arm_cases.hpp"
#include "selfmotion/arm/arm_angle.hpp"
#include "selfmotion/arm/data.hpp"

namespace selfmotion::arm {
namespace {

using testing::kHitArmUrdf;
using testing::kIiwaUrdf;
namespace fs = std::filesystem;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The hit arm with `from` replaced by `to` at its first occurrence after `anchor`.
std::string hit_arm_with(const std::string& anchor, const std::string& from, const std::string& to) {
  std::string xml = read(kHitArmUrdf);
  const std::size_t at = xml.find(from, xml.find(anchor));
  EXPECT_NE(at, std::string::npos) << from << " after " << anchor;
  return xml.replace(at, from.size(), to);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ModelError& e) {
    return e.what();
  }
  return "no ModelError";
}

std::string load_error(const std::string& xml, const std::string& tip = "") {
  return error_of([&] { ArmModel::from_urdf_string(xml, LoadOptions{tip, {0, 0, -9.81}, 1e-6}); });
}

TEST(ArmModel, LoadsTheHitArmReading) {
  const ArmModel m = ArmModel::from_urdf_file(kHitArmUrdf);
  ASSERT_EQ(m.dof(), 7);
  EXPECT_EQ(m.name(), "hit_arm");
  EXPECT_EQ(m.base().name, "base");
  EXPECT_EQ(m.tip().name, "tool0");  // the leaf after the last joint
  EXPECT_EQ(m.tip().body, 7);
  const double masses[] = {3.47, 2.37, 2.25, 1.79, 1.72, 0.0, 1.80};
  const Eigen::Vector3d axes[] = {-Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ(),
                                  Eigen::Vector3d::UnitY(),  -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(),
                                  -Eigen::Vector3d::UnitZ()};
  for (int i = 0; i < 7; ++i) {
    const JointInfo& j = m.joints()[i];
    EXPECT_EQ(j.name, "joint_" + std::to_string(i + 1));
    EXPECT_TRUE(j.axis_J.isApprox(axes[i]));
    EXPECT_NEAR(j.upper, 170.0 * M_PI / 180.0, 1e-4);
    EXPECT_NEAR(j.lower, -170.0 * M_PI / 180.0, 1e-4);
    EXPECT_GE(j.effort, 100.0);
    EXPECT_GT(j.velocity, 0.0);
    EXPECT_DOUBLE_EQ(m.bodies()[i + 1].mass, masses[i]);
  }
  EXPECT_NEAR(m.bodies()[7].I_C(2, 2), 0.002, 1e-15);  // the first row value about the long axis
  EXPECT_NEAR(m.bodies()[7].p_LC.z(), -0.07, 1e-15);
  EXPECT_TRUE(m.gravity_B().isApprox(Eigen::Vector3d(0, 0, -9.81)));
}

TEST(ArmModel, LoadsTheIiwaInPlaceWithoutItsMeshes) {
  const ArmModel m = ArmModel::from_urdf_file(kIiwaUrdf);
  ASSERT_EQ(m.dof(), 7);
  EXPECT_EQ(m.tip().name, "iiwa_link_7");  // two fixed leaves hang from link 7: no single end
  EXPECT_EQ(m.joints()[0].name, "iiwa_joint_1");
  EXPECT_DOUBLE_EQ(m.joints()[0].effort, 320.0);
  EXPECT_DOUBLE_EQ(m.joints()[0].velocity, 1.4835298641951802);
  EXPECT_DOUBLE_EQ(m.joints()[6].upper, 3.05432619099);
  EXPECT_DOUBLE_EQ(m.bodies()[0].mass, 5.0);  // link_0, folded into the base
  EXPECT_DOUBLE_EQ(m.bodies()[7].mass, 1.2);
  const FrameInfo* ee = m.find_frame("iiwa_link_ee");
  ASSERT_NE(ee, nullptr);
  EXPECT_EQ(ee->body, 7);
  EXPECT_NEAR(ee->X_LF.translation().z(), 0.045, 1e-15);
}

TEST(ArmModel, FoldsInertialsOfFixedLinksIntoTheirBody) {
  const std::string xml =
      hit_arm_with("<link name=\"tool0\"", "<link name=\"tool0\"/>",
                   "<link name=\"tool0\"><inertial><origin xyz=\"0 0 0\"/><mass value=\"0.5\"/>"
                   "<inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.001\"/>"
                   "</inertial></link>");
  const ArmModel m = ArmModel::from_urdf_string(xml);
  const BodyInertia& b = m.bodies()[7];
  EXPECT_DOUBLE_EQ(b.mass, 2.3);
  EXPECT_NEAR(b.p_LC.z(), (1.8 * -0.07 + 0.5 * -0.14) / 2.3, 1e-15);
  // Parallel axis theorem about the merged centre, about x.
  const double c = b.p_LC.z();
  EXPECT_NEAR(b.I_C(0, 0), 0.005 + 1.8 * (c + 0.07) * (c + 0.07) + 0.001 + 0.5 * (c + 0.14) * (c + 0.14), 1e-15);
}

TEST(ArmModel, AcceptsAContinuousJointWithUnboundedPosition) {
  const ArmModel m = ArmModel::from_urdf_string(
      hit_arm_with("<joint name=\"joint_7\"", "type=\"revolute\"", "type=\"continuous\""));
  EXPECT_EQ(m.joints()[6].upper, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.joints()[6].lower, -std::numeric_limits<double>::infinity());
}

TEST(ArmModel, TakesATipAndGravityFromTheOptions) {
  const ArmModel m = ArmModel::from_urdf_file(kHitArmUrdf, LoadOptions{"link_4", {0, 0, -1.62}, 1e-6});
  EXPECT_EQ(m.tip().name, "link_4");
  EXPECT_EQ(m.tip().body, 4);
  EXPECT_TRUE(m.gravity_B().isApprox(Eigen::Vector3d(0, 0, -1.62)));
}

TEST(ArmModelErrors, RefuseABranchingTree) {
  const std::string branch =
      "<joint name=\"extra_joint\" type=\"revolute\"><parent link=\"link_3\"/><child link=\"extra\"/>"
      "<axis xyz=\"1 0 0\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/></joint>"
      "<link name=\"extra\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link></robot>";
  const std::string e = load_error(hit_arm_with("</robot>", "</robot>", branch));
  EXPECT_NE(e.find("link 'link_3': expected a serial chain, got a branch"), std::string::npos) << e;
  EXPECT_NE(e.find("'joint_4'"), std::string::npos) << e;
  EXPECT_NE(e.find("'extra_joint'"), std::string::npos) << e;
}

TEST(ArmModelErrors, RefuseAPrismaticJoint) {
  const std::string e = load_error(hit_arm_with("<joint name=\"joint_3\"", "type=\"revolute\"", "type=\"prismatic\""));
  EXPECT_NE(e.find("joint 'joint_3': expected revolute, continuous or fixed, got prismatic"), std::string::npos) << e;
}

// urdfdom reads <limit effort= velocity=/> as lower = upper = 0: a revolute joint of the chain
// that could not move. Refused with the joint's name and the file, not taken as [0, 0].
TEST(ArmModelErrors, RefuseARevoluteJointWithoutLowerAndUpper) {
  const std::string xml = hit_arm_with("<joint name=\"joint_3\"", "lower=\"-2.9671\" upper=\"2.9671\" ", "");
  const std::string e = load_error(xml);
  EXPECT_NE(e.find("joint 'joint_3': expected a revolute joint's <limit> with lower < upper, got [0, 0]"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("without lower= and upper="), std::string::npos) << e;

  const fs::path file = fs::temp_directory_path() / "selfmotion_hit_arm_no_limits.urdf";
  std::ofstream(file) << xml;
  const std::string from_file = error_of([&] { ArmModel::from_urdf_file(file.string()); });
  EXPECT_EQ(from_file.rfind(file.string() + ": joint 'joint_3': expected", 0), 0u) << from_file;
}

TEST(ArmModelErrors, RefuseARevoluteJointWithEqualOrSwappedLimits) {
  std::string e = load_error(hit_arm_with("<joint name=\"joint_5\"", "lower=\"-2.9671\"", "lower=\"2.9671\""));
  EXPECT_NE(e.find("joint 'joint_5': expected a revolute joint's <limit> with lower < upper, got [2.9671, 2.9671]"),
            std::string::npos)
      << e;
  e = load_error(hit_arm_with("<joint name=\"joint_2\"", "lower=\"-2.9671\"", "lower=\"2.99\""));
  EXPECT_NE(e.find("joint 'joint_2': expected a revolute joint's <limit> with lower < upper, got [2.99, 2.9671]"),
            std::string::npos)
      << e;
}

TEST(ArmModelErrors, RefuseAMovingLinkWithoutInertial) {
  std::string xml = read(kHitArmUrdf);
  const std::size_t begin = xml.find("<inertial>", xml.find("<link name=\"link_5\">"));
  xml.erase(begin, xml.find("</inertial>", begin) + std::string("</inertial>").size() - begin);
  const std::string e = load_error(xml);
  EXPECT_NE(e.find("link 'link_5' (child of joint 'joint_5'): expected an <inertial>, got none"), std::string::npos) << e;
}

TEST(ArmModelErrors, RefuseAnUnknownTip) {
  const std::string e = load_error(read(kHitArmUrdf), "flange");
  EXPECT_NE(e.find("unknown tip frame 'flange': expected a link of the chain, one of base, link_1"), std::string::npos)
      << e;
}

TEST(ArmModelErrors, RefuseWhatIsNotAUrdf) {
  EXPECT_NE(load_error("<robot name=\"x\"><link").find("URDF: expected a URDF robot description"), std::string::npos);
  const std::string e = error_of([] { ArmModel::from_urdf_file("/nonexistent/arm.urdf"); });
  EXPECT_NE(e.find("/nonexistent/arm.urdf: expected a readable URDF file, got none"), std::string::npos) << e;
}

TEST(ArmModelErrors, RefuseSixJointsOnTheSevenJointPath) {
  const ArmModel m =
      ArmModel::from_urdf_string(hit_arm_with("<joint name=\"joint_7\"", "type=\"revolute\"", "type=\"fixed\""));
  EXPECT_EQ(m.dof(), 6);
  const std::string e = error_of([&] { ArmData data(m); });
  EXPECT_NE(e.find("arm 'hit_arm': expected 7 joints for the 7-joint path, got 6"), std::string::npos) << e;
  EXPECT_FALSE(m.srs().is_srs);
  EXPECT_NE(error_of([&] { require_srs(m); }).find("chain: expected 7 joints, got 6"), std::string::npos);
}

TEST(SrsStructure, OfTheHitArm) {
  const ArmModel m = ArmModel::from_urdf_file(kHitArmUrdf);
  const SrsReport& r = m.srs();
  ASSERT_TRUE(r.is_srs) << r.failure();
  EXPECT_TRUE(r.p_BS.isApprox(Eigen::Vector3d(0, 0, -0.10), 1e-12));
  EXPECT_TRUE(r.p_BE.isApprox(Eigen::Vector3d(0, 0, -0.50), 1e-12));
  EXPECT_TRUE(r.p_BW.isApprox(Eigen::Vector3d(0, 0, -0.78), 1e-12));
  EXPECT_NEAR(r.d_bs, 0.10, 1e-12);
  EXPECT_NEAR(r.d_se, 0.40, 1e-12);
  EXPECT_NEAR(r.d_ew, 0.28, 1e-12);
  EXPECT_NEAR(r.d_wf, 0.14, 1e-12);
}

TEST(SrsStructure, OfTheIiwa) {
  const ArmModel m = ArmModel::from_urdf_file(kIiwaUrdf, LoadOptions{"iiwa_link_ee", {0, 0, -9.81}, 1e-6});
  const SrsReport& r = m.srs();
  ASSERT_TRUE(r.is_srs) << r.failure();
  EXPECT_TRUE(r.p_BS.isApprox(Eigen::Vector3d(0, 0, 0.36), 1e-12));
  EXPECT_TRUE(r.p_BE.isApprox(Eigen::Vector3d(0, 0, 0.78), 1e-12));
  EXPECT_TRUE(r.p_BW.isApprox(Eigen::Vector3d(0, 0, 1.18), 1e-12));
  EXPECT_NEAR(r.d_bs, 0.36, 1e-12);
  EXPECT_NEAR(r.d_se, 0.42, 1e-12);
  EXPECT_NEAR(r.d_ew, 0.40, 1e-12);
  EXPECT_NEAR(r.d_wf, 0.126, 1e-12);
}

TEST(SrsStructure, RefusesAShoulderWhoseAxesMiss) {
  const ArmModel m = ArmModel::from_urdf_string(
      hit_arm_with("<joint name=\"joint_3\"", "xyz=\"0 0 -0.20\"", "xyz=\"0.05 0 -0.20\""));
  EXPECT_FALSE(m.srs().is_srs);
  const std::string e = error_of([&] { make_arm_angle_reference(m); });
  EXPECT_NE(e.find("not an S-R-S arm: shoulder: expected axes 1 and 3 to meet at the shoulder, got them 0.05 m apart"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("expected axes 2 and 3 to meet at the shoulder, got them 0.05 m apart"), std::string::npos) << e;
  EXPECT_EQ(e.find("axes 1 and 2"), std::string::npos) << e;
  ASSERT_EQ(m.srs().violations.size(), 2u);
  EXPECT_EQ(m.srs().violations[0].axis_a, 1);
  EXPECT_EQ(m.srs().violations[0].axis_b, 3);
  EXPECT_NEAR(m.srs().violations[0].distance, 0.05, 1e-12);
}

TEST(SrsStructure, RefusesAnElbowOffset) {
  const ArmModel m = ArmModel::from_urdf_string(
      hit_arm_with("<joint name=\"joint_5\"", "xyz=\"0 0 -0.14\"", "xyz=\"0 0.03 -0.14\""));
  const std::string e = error_of([&] { require_srs(m); });
  EXPECT_NE(e.find("elbow: expected the perpendiculars from S and W to meet axis 4 in one point, got them 0.03 m apart"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace selfmotion::arm
