// Arm geometry files: the robots' own files load, poses follow forward kinematics, and a bad
// file is refused with its place.
#include <gtest/gtest.h>

#include <filesystem>

#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/geometry/arm_geometry.hpp"

namespace sg = selfmotion::geometry;
namespace sa = selfmotion::arm;
using sg::Vec3;

namespace {
const std::string kRobots = SELFMOTION_SOURCE_DIR "/configs/robots/";

const sa::ArmModel& hit_arm() {
  static const sa::ArmModel m = sa::ArmModel::from_urdf_file(kRobots + "hit_arm.urdf");
  return m;
}

std::string error_of(const std::string& text) {
  try {
    sg::parse_arm_geometry(text, "bad.yaml", hit_arm());
  } catch (const sg::GeometryError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ArmGeometry, HitArmFileGivesTheLinksAndThePlane) {
  const std::string path = kRobots + "hit_arm.geometry.yaml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not there yet";
  const sg::ArmGeometry g = sg::load_arm_geometry(path, hit_arm());
  EXPECT_EQ(sg::geometry_urdf_path(path), kRobots + "hit_arm.urdf");
  ASSERT_GE(g.capsules.size(), 3u);
  EXPECT_TRUE(g.arm_plane);
  EXPECT_DOUBLE_EQ(g.arm_plane_radius, 0.04);
  // At q = 0 the arm hangs straight down: S (0,0,-0.1), E (0,0,-0.5), W (0,0,-0.78), tip -0.92.
  sa::ArmData data(hit_arm());
  sa::forward_kinematics(hit_arm(), data, sa::Vector7::Zero());
  sg::ArmPose pose;
  sg::pose_arm(g, data, pose);
  bool upper = false, fore = false;
  for (int i = 0; i < pose.capsule_count; ++i) {
    const sg::PosedCapsule& c = pose.capsules[i];
    if (c.part == sg::ArmPart::kUpperArm) {
      upper = true;
      EXPECT_LT((c.axis.a - Vec3(0, 0, -0.1)).norm(), 1e-12);
      EXPECT_LT((c.axis.b - Vec3(0, 0, -0.5)).norm(), 1e-12);
    }
    if (c.part == sg::ArmPart::kForearm) {
      fore = true;
      EXPECT_LT((c.axis.b - Vec3(0, 0, -0.78)).norm(), 1e-12);
    }
    if (c.part == sg::ArmPart::kWrist) {
      EXPECT_LT((c.axis.b - Vec3(0, 0, -0.92)).norm(), 1e-12);
    }
  }
  EXPECT_TRUE(upper && fore);
  EXPECT_LT((pose.plane.b - Vec3(0, 0, -0.5)).norm(), 1e-12);
}

TEST(ArmGeometry, PoseFollowsForwardKinematics) {
  const sg::ArmGeometry g = sg::parse_arm_geometry(R"(
capsules:
  - {name: upper_arm, from: S, to: E, radius: 0.04}
  - {name: forearm, from: E, to: W, radius: 0.03}
  - {name: tool, part: wrist, from: W, to: {frame: link_7, xyz: [0, 0, -0.14]}, radius: 0.02}
)", "inline", hit_arm());
  EXPECT_DOUBLE_EQ(g.arm_plane_radius, 0.03);  // the thinner link
  sa::ArmData data(hit_arm());
  sa::Vector7 q;
  q << 0.3, -0.7, 0.2, 1.1, -0.4, 0.9, 0.1;
  sa::forward_kinematics(hit_arm(), data, q);
  sg::ArmPose pose;
  sg::pose_arm(g, data, pose);
  // E is the origin of body 4 (joint 4 sits at the elbow), W of body 6; the tool end is the tip.
  EXPECT_LT((pose.capsules[0].axis.b - data.X_BL[4].translation()).norm(), 1e-12);
  EXPECT_LT((pose.capsules[1].axis.b - data.X_BL[6].translation()).norm(), 1e-12);
  EXPECT_LT((pose.capsules[2].axis.b - data.X_BT.translation()).norm(), 1e-12);
  EXPECT_LT((pose.plane.a - Vec3(0, 0, -0.1)).norm(), 1e-12);
  // A point 0.01 outside the forearm's surface.
  const Vec3 mid = 0.5 * (pose.capsules[1].axis.a + pose.capsules[1].axis.b);
  const Vec3 side = (pose.capsules[1].axis.b - pose.capsules[1].axis.a).cross(Vec3(0.3, 0.2, 0.9)).normalized();
  EXPECT_NEAR(sg::distance_to_capsules(pose, mid + 0.04 * side), 0.01, 1e-12);
}

TEST(ArmGeometry, Iiwa14FileLoads) {
  const std::string path = kRobots + "iiwa14.geometry.yaml";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not there yet";
  const std::string urdf = sg::geometry_urdf_path(path);
  const sa::ArmModel iiwa = sa::ArmModel::from_urdf_file(urdf);
  const sg::ArmGeometry g = sg::load_arm_geometry(path, iiwa);
  EXPECT_TRUE(g.arm_plane);
  EXPECT_EQ(g.capsules.size(), 4u);
}

TEST(ArmGeometry, BadFilesSayWhereAndWhat) {
  EXPECT_NE(error_of("capsules:\n  - {name: a, from: S, to: Q, radius: 0.04}\n").find("bad.yaml:2:"), std::string::npos);
  EXPECT_NE(error_of("capsules:\n  - {name: a, from: S, to: Q, radius: 0.04}\n").find("got 'Q'"), std::string::npos);
  EXPECT_NE(error_of("capsules:\n  - {name: a, from: S, to: E, radius: -1}\n").find("expected a radius > 0"), std::string::npos);
  EXPECT_NE(error_of("capsules:\n  - {name: a, from: S, to: E}\n").find("expected `radius:`"), std::string::npos);
  EXPECT_NE(error_of("robot: iiwa14\ncapsules: []\n").find("expected robot 'hit_arm'"), std::string::npos);
  EXPECT_NE(error_of("capsules:\n  - {name: a, from: {frame: nope}, to: E, radius: 0.1}\n").find("unknown frame 'nope'"),
            std::string::npos);
  EXPECT_NE(error_of("capsules: [\n").find("bad.yaml:"), std::string::npos);
  EXPECT_NE(error_of("capsulez: []\n").find("unknown key 'capsulez'"), std::string::npos);
}
