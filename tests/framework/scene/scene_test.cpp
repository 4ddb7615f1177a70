// Scene files: the shipped scenes load with the poses AVOIDANCE.md section 7 asks for, the three
// rotation forms agree with each other and with hand-computed matrices, and every kind of bad
// input is refused with its FILE:LINE:COL.
#include <gtest/gtest.h>

#include <filesystem>

#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/scene/scene.hpp"

namespace {

using selfmotion::scene::load_scene_file;
using selfmotion::scene::load_scene_string;
using selfmotion::scene::Scene;
using selfmotion::scene::SceneError;
using selfmotion::scene::Shape;

const std::string kScenes = std::string(SELFMOTION_SOURCE_DIR) + "/configs/scenes/";

// The diagnostics a bad scene text produces (empty when it loads).
std::vector<std::string> errors_of(const std::string& text) {
  try {
    load_scene_string(text, "bad.yaml");
  } catch (const SceneError& e) {
    return e.diagnostics();
  }
  return {};
}

// Expects exactly one diagnostic, at `place`, containing `words`.
void expect_error(const std::string& text, const std::string& place, const std::string& words) {
  const auto errors = errors_of(text);
  ASSERT_EQ(errors.size(), 1u) << text;
  EXPECT_EQ(errors[0].rfind("bad.yaml:" + place + ": error: ", 0), 0u) << errors[0];
  EXPECT_NE(errors[0].find(words), std::string::npos) << errors[0];
}

// Distance from a point to a box given by its pose and full size (brute force over the faces).
double point_box_distance(const Eigen::Vector3d& p, const selfmotion::scene::Obstacle& box) {
  const Eigen::Vector3d local = box.X_WO.inverse() * p;
  const Eigen::Vector3d outside = (local.cwiseAbs() - 0.5 * box.box_size).cwiseMax(0.0);
  return outside.norm();
}

TEST(SceneFiles, SolarPanelMatchesTheExperiment) {
  const Scene s = load_scene_file(kScenes + "solar_panel.yaml");
  EXPECT_EQ(s.name, "solar_panel");
  ASSERT_EQ(s.obstacles.size(), 1u);
  const auto& panel = s.obstacles[0];
  EXPECT_EQ(panel.name, "panel");
  EXPECT_EQ(panel.id, 1u);
  EXPECT_EQ(panel.shape, Shape::kBox);
  EXPECT_TRUE(panel.box_size.isApprox(Eigen::Vector3d(0.40, 0.40, 0.01)));
  EXPECT_TRUE(panel.X_WO.translation().isApprox(Eigen::Vector3d(-0.1425, 0.2468, -0.200)));
  const Eigen::Vector3d n = Eigen::Vector3d(-0.5, 0.866, 0).normalized();
  EXPECT_NEAR((panel.X_WO.linear().col(2) - n).norm(), 0, 1e-12);
  EXPECT_NEAR((panel.X_WO.linear().col(1) - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);  // upright
  EXPECT_NEAR(panel.X_WO.translation().norm(), 0.348, 5e-4);  // "its centre 0.348 m from the base"
  EXPECT_TRUE(s.robot.X_WB.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_TRUE(std::filesystem::exists(s.robot.urdf)) << s.robot.urdf;
}

// AVOIDANCE.md section 7: at q0 the elbow is at (0.042, 0.220, -0.431) and its 0.04 m capsule
// is 75 mm from the panel. Checks the scene against the arm library's kinematics.
TEST(SceneFiles, ElbowAtStartIs75mmFromThePanel) {
  const Scene s = load_scene_file(kScenes + "solar_panel.yaml");
  const auto model = selfmotion::arm::ArmModel::from_urdf_file(s.robot.urdf);
  selfmotion::arm::ArmData data(model);
  selfmotion::arm::Vector7 q0;
  q0 << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
  selfmotion::arm::forward_kinematics(model, data, q0 * M_PI / 180.0);
  const Eigen::Vector3d elbow = data.X_BL[4].translation();  // body 4: moved by joint 4, origin at E
  EXPECT_NEAR((elbow - Eigen::Vector3d(0.042, 0.220, -0.431)).norm(), 0, 1.5e-3) << elbow.transpose();
  EXPECT_NEAR(point_box_distance(s.robot.X_WB * elbow, s.obstacles[0]) - 0.04, 0.075, 2e-3);
}

TEST(SceneFiles, EmptySceneHasNoObstacles) {
  const Scene s = load_scene_file(kScenes + "empty.yaml");
  EXPECT_EQ(s.name, "empty");
  EXPECT_TRUE(s.obstacles.empty());
  EXPECT_TRUE(std::filesystem::exists(s.robot.urdf));
}

TEST(ScenePoses, RotationFormsAgree) {
  const Scene s = load_scene_string(R"(
obstacles:
  - {name: a, type: sphere, radius: 0.1, rpy: [0.3, -0.2, 1.1]}
  - {name: b, type: sphere, radius: 0.1, rpy_deg: [17.188733853924695, -11.459155902616464, 63.02535746439057]}
  - {name: c, type: sphere, radius: 0.1, quaternion: [0.83094242, 0.17835891, -0.00643556, 0.52695482]}
  - {name: d, type: plane, normal: [0, 0, 2]}
  - {name: e, type: cylinder, radius: 0.1, length: 0.5, normal: [1, 0, 0], position: [1, 2, 3]}
)");
  ASSERT_EQ(s.obstacles.size(), 5u);
  // Rz(1.1) Ry(-0.2) Rx(0.3) by hand.
  const double cr = std::cos(0.3), sr = std::sin(0.3), cp = std::cos(-0.2), sp = std::sin(-0.2), cy = std::cos(1.1),
               sy = std::sin(1.1);
  Eigen::Matrix3d R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  EXPECT_NEAR((s.obstacles[0].X_WO.linear() - R).norm(), 0, 1e-12);
  EXPECT_NEAR((s.obstacles[1].X_WO.linear() - R).norm(), 0, 1e-12);
  EXPECT_NEAR((s.obstacles[2].X_WO.linear() - R).norm(), 0, 1e-7);  // quaternion given to 8 digits
  // A vertical normal keeps O aligned with W's y.
  EXPECT_NEAR((s.obstacles[3].X_WO.linear() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  const Eigen::Matrix3d Re = s.obstacles[4].X_WO.linear();
  EXPECT_NEAR((Re.col(2) - Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
  EXPECT_NEAR((Re.col(1) - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  EXPECT_NEAR(Re.determinant(), 1.0, 1e-12);
  EXPECT_TRUE(s.obstacles[4].X_WO.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_EQ(s.obstacles[4].id, 5u);  // default id: position in the list, from 1
}

TEST(ScenePoses, NormalFrameIsRightHandedForManyDirections) {
  for (const Eigen::Vector3d& n : {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(1e-9, 0, 1),
                                   Eigen::Vector3d(-0.5, 0.866, 0), Eigen::Vector3d(0.3, -0.1, -0.9)}) {
    const Eigen::Matrix3d R = selfmotion::scene::rotation_from_normal(n);
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_NEAR((R.col(2) - n.normalized()).norm(), 0, 1e-12);
  }
}

TEST(SceneErrors, YamlSyntaxHasItsPlace) {
  expect_error("obstacles:\n  - {name: a, type: box\n", "3:1", "YAML syntax");
}

TEST(SceneErrors, StructureAndKeys) {
  expect_error("- 1\n- 2\n", "1:1", "expected a map with keys scene, robot, obstacles");
  expect_error("scene: x\nobstacle: []\n", "2:1", "unknown key 'obstacle' in the scene");
  expect_error("obstacles: {a: 1}\n", "1:12", "obstacles: expected a list");
  expect_error("obstacles:\n  - {name: a, type: box, size: [1, 1, 1], colour: red}\n", "2:43",
               "unknown key 'colour'");
  expect_error("robot: {urdf: a.urdf, base: {position: [0, 0, 0], yaw: 1}}\n", "1:51",
               "unknown key 'yaw' in robot.base");
}

TEST(SceneErrors, ShapesAndDimensions) {
  expect_error("obstacles:\n  - {name: a, type: cube}\n", "2:21", "expected one of box, sphere, capsule, cylinder, plane, got 'cube'");
  expect_error("obstacles:\n  - {name: a}\n", "2:5", "missing 'type'");
  expect_error("obstacles:\n  - {name: a, type: box}\n", "2:5", "a box needs 'size'");
  expect_error("obstacles:\n  - {name: a, type: box, size: [1, 1]}\n", "2:32", "expected a list of 3 numbers, got a list of 2");
  expect_error("obstacles:\n  - {name: a, type: box, size: [1, 0, 1]}\n", "2:36", "size[1]: expected a positive length");
  expect_error("obstacles:\n  - {name: a, type: box, size: [1, 1, 1], radius: 2}\n", "2:51", "'radius' does not apply to a box");
  expect_error("obstacles:\n  - {name: a, type: sphere, radius: -0.1}\n", "2:37", "expected a positive length in m, got -0.1");
  expect_error("obstacles:\n  - {name: a, type: capsule, radius: 0.1}\n", "2:5", "a capsule needs 'length'");
  expect_error("obstacles:\n  - {name: a, type: cylinder, radius: 0.1, length: zero}\n", "2:52", "expected a finite number, got 'zero'");
  expect_error("obstacles:\n  - {name: a, type: plane, size: [1, 1, 1]}\n", "2:34", "'size' does not apply to a plane");
}

TEST(SceneErrors, Rotations) {
  expect_error("obstacles:\n  - {name: a, type: sphere, radius: 1, rpy: [0, 0, 0], normal: [0, 0, 1]}\n", "2:64",
               "give one rotation, got both 'rpy' and 'normal'");
  expect_error("obstacles:\n  - {name: a, type: sphere, radius: 1, quaternion: [1, 1, 0, 0]}\n", "2:52",
               "expected a unit quaternion [w, x, y, z], got norm 1.414");
  expect_error("obstacles:\n  - {name: a, type: plane, normal: [0, 0, 0]}\n", "2:36", "expected a non-zero direction");
  expect_error("obstacles:\n  - {name: a, type: sphere, radius: 1, position: [0, .nan, 0]}\n", "2:54",
               "position[1]: expected a finite number");
}

TEST(SceneErrors, NamesAndIds) {
  expect_error("obstacles:\n  - {name: a, type: plane}\n  - {name: a, type: plane}\n", "3:5",
               "obstacle name 'a' already used at bad.yaml:2:5");
  expect_error("obstacles:\n  - {name: a, type: plane, id: 7}\n  - {name: b, type: plane, id: 7}\n", "3:5",
               "id 7 already used at bad.yaml:2:5");
  expect_error("obstacles:\n  - {name: a, type: plane, id: -1}\n", "2:32", "expected an integer 0..4294967295, got -1");
}

TEST(SceneErrors, EveryProblemIsReportedAtOnce) {
  const auto errors = errors_of(
      "scene: x\nextra: 1\nobstacles:\n  - {name: a, type: cube}\n  - {name: b, type: sphere, radius: 0}\n");
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_NE(errors[0].find("bad.yaml:2:1:"), std::string::npos);
  EXPECT_NE(errors[1].find("bad.yaml:4:21:"), std::string::npos);
  EXPECT_NE(errors[2].find("bad.yaml:5:37:"), std::string::npos);
}

TEST(SceneErrors, MissingFileAndRelativeUrdf) {
  try {
    load_scene_file("/nonexistent/scene.yaml");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.yaml: error: cannot open scene file"), std::string::npos);
  }
  const Scene s = load_scene_string("robot: {urdf: ../robots/x.urdf}\n", "t.yaml", "/a/scenes");
  EXPECT_EQ(s.robot.urdf, "/a/robots/x.urdf");
}

}  // namespace

namespace {

using selfmotion::scene::peak_speed;
using selfmotion::scene::pose_at;
using selfmotion::scene::present_at;

const char* kBall =
    "obstacles:\n"
    "  - name: ball\n"
    "    type: sphere\n"
    "    radius: 0.05\n"
    "    position: [0.0, 0.0, 0.0]\n"
    "    rpy_deg: [0, 0, 90]\n";

// Moving obstacles: the pose at a time against hand-computed values (the time laws written out
// here, not called), holds at the ends, the window, and the peak speed by finite differences.
TEST(SceneMotion, LinearWaypointsMoveAtConstantSpeedAndHoldAtTheEnds) {
  const Scene s = load_scene_string(std::string(kBall) +
                                    "    motion:\n"
                                    "      interpolation: linear\n"
                                    "      waypoints:\n"
                                    "        - {t: 1.0, position: [0.0, 0.0, 0.0]}\n"
                                    "        - {t: 3.0, position: [0.4, 0.0, 0.0]}\n"
                                    "        - {t: 4.0, position: [0.4, 0.3, 0.0], rpy_deg: [0, 0, 0]}\n");
  const auto& o = s.obstacles[0];
  EXPECT_TRUE(o.motion.moves());
  EXPECT_NEAR((pose_at(o, 0.0).translation() - Eigen::Vector3d(0, 0, 0)).norm(), 0.0, 1e-12);  // held
  EXPECT_NEAR((pose_at(o, 2.0).translation() - Eigen::Vector3d(0.2, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((pose_at(o, 2.5).translation() - Eigen::Vector3d(0.3, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((pose_at(o, 3.5).translation() - Eigen::Vector3d(0.4, 0.15, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((pose_at(o, 9.0).translation() - Eigen::Vector3d(0.4, 0.3, 0)).norm(), 0.0, 1e-12);  // held
  // Waypoints without a rotation keep the obstacle's own (90 deg about z); the last turns to 0,
  // and half way there the slerp is at 45 deg.
  const double yaw_2 = std::atan2(pose_at(o, 2.0).linear()(1, 0), pose_at(o, 2.0).linear()(0, 0));
  const double yaw_35 = std::atan2(pose_at(o, 3.5).linear()(1, 0), pose_at(o, 3.5).linear()(0, 0));
  EXPECT_NEAR(yaw_2, M_PI / 2, 1e-12);
  EXPECT_NEAR(yaw_35, M_PI / 4, 1e-12);
  EXPECT_NEAR(peak_speed(o), 0.3, 1e-12);  // 0.3 m in the 1 s of the last segment
}

TEST(SceneMotion, SmoothWaypointsFollowTheMinimumJerkLawAndPeakAtFifteenEighths) {
  const Scene s = load_scene_string(std::string(kBall) +
                                    "    motion:\n"
                                    "      waypoints:\n"
                                    "        - {t: 0.0, position: [0.0, 0.0, 0.0]}\n"
                                    "        - {t: 2.0, position: [0.0, 0.0, 0.6]}\n");
  const auto& o = s.obstacles[0];
  for (double t : {0.25, 0.5, 1.0, 1.5}) {
    const double u = t / 2.0;
    const double law = 10 * u * u * u - 15 * u * u * u * u + 6 * u * u * u * u * u;
    EXPECT_NEAR(pose_at(o, t).translation().z(), 0.6 * law, 1e-12) << t;
  }
  // Finite differences of the pose: the fastest is at mid-way, 15/8 of the mean 0.3 m/s.
  double fastest = 0.0;
  for (double t = 0.0; t < 2.0; t += 1e-3)
    fastest = std::max(fastest, (pose_at(o, t + 1e-6).translation() - pose_at(o, t).translation()).norm() / 1e-6);
  EXPECT_NEAR(fastest, 0.5625, 1e-5);
  EXPECT_NEAR(peak_speed(o), 0.5625, 1e-12);
}

TEST(SceneMotion, PeriodicMotionAndTheWindow) {
  const Scene s = load_scene_string(std::string(kBall) +
                                    "    motion:\n"
                                    "      periodic: {axis: [0, 2, 0], amplitude: 0.1, period_s: 4.0, phase_s: 1.0}\n"
                                    "      appear_s: 2.0\n"
                                    "      disappear_s: 6.0\n");
  const auto& o = s.obstacles[0];
  EXPECT_NEAR(pose_at(o, 1.0).translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(pose_at(o, 2.0).translation().y(), 0.1, 1e-12);  // a quarter period after the phase
  EXPECT_NEAR(pose_at(o, 4.0).translation().y(), -0.1, 1e-12);
  EXPECT_NEAR(pose_at(o, 2.0).translation().x(), 0.0, 1e-12);
  EXPECT_FALSE(present_at(o, 1.999));
  EXPECT_TRUE(present_at(o, 2.0));
  EXPECT_TRUE(present_at(o, 5.999));
  EXPECT_FALSE(present_at(o, 6.0));
  EXPECT_NEAR(peak_speed(o), 2 * M_PI * 0.1 / 4.0, 1e-12);
  // A fixed obstacle is where the file puts it, always there.
  const Scene fixed = load_scene_string(kBall);
  EXPECT_FALSE(fixed.obstacles[0].motion.changes());
  EXPECT_TRUE(pose_at(fixed.obstacles[0], 5.0).isApprox(fixed.obstacles[0].X_WO));
  EXPECT_TRUE(present_at(fixed.obstacles[0], -1e9));
}

TEST(SceneErrors, Motion) {
  const std::string ball = "obstacles:\n  - {name: a, type: sphere, radius: 0.1, ";
  expect_error(ball + "motion: 3}\n", "2:50", "motion: expected a map");
  expect_error(ball + "motion: {}}\n", "2:50", "expected waypoints, periodic, appear_s or disappear_s, got none");
  expect_error(ball + "motion: {appear_s: 1, speed: 1}}\n", "2:64", "unknown key 'speed' in obstacle 'a'.motion");
  expect_error(ball + "motion: {waypoints: []}}\n", "2:62", "waypoints: expected a list of {t, position} maps");
  expect_error(ball + "motion: {waypoints: [{position: [0, 0, 0]}]}}\n", "2:63", "missing 't'");
  expect_error(ball + "motion: {waypoints: [{t: 0}]}}\n", "2:63", "missing 'position'");
  expect_error(ball + "motion: {waypoints: [{t: 1, position: [0, 0, 0]}, {t: 1, position: [1, 0, 0]}]}}\n", "2:96",
               "expected a time after the previous waypoint's 1 s, got 1");
  expect_error(ball + "motion: {waypoints: [{t: 0, position: [0, 0, 0]}], interpolation: cubic}}\n", "2:108",
               "interpolation: expected smooth or linear, got 'cubic'");
  expect_error(ball + "motion: {periodic: {axis: [0, 0, 0], amplitude: 1, period_s: 1}}}\n", "2:68",
               "periodic.axis: expected a non-zero direction");
  expect_error(ball + "motion: {periodic: {axis: [1, 0, 0], amplitude: 1, period_s: 0}}}\n", "2:103",
               "period_s: expected a positive time");
  expect_error(ball + "motion: {appear_s: 3, disappear_s: 2}}\n", "2:77", "disappear_s: expected a time after appear_s");
}

}  // namespace
