// Scene studies without running anything (apps/selfmotion/scene_study.cpp): the verdict on a
// run's summary, scene files read back by the scene loader, and drawn scenes checked against
// analytic distances and against their own seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "scene_study.hpp"
#include "selfmotion/scene/scene.hpp"

namespace {

using selfmotion::cli::ArmPath;
using selfmotion::cli::ArmSweep;
using selfmotion::cli::DrawnScene;
using selfmotion::cli::FamilyKind;
using selfmotion::cli::SceneFamily;
using selfmotion::cli::SceneStudy;
using nlohmann::json;
namespace scene = selfmotion::scene;

const std::string kConfigs = std::string(SELFMOTION_SOURCE_DIR) + "/configs/";

json good() {
  return {{"outcome", "done"},       {"fault", ""},
          {"collided", false},       {"min_distance_m", 0.045},
          {"max_ee_error_moving_m", 0.0005}, {"final_ee_error_m", 0.00003}};
}

std::string judge(const json* summary, int status, std::vector<std::string>& all) {
  SceneStudy study;
  std::string why;
  return selfmotion::cli::judge_run(study, status, summary, all, why);
}

TEST(JudgeRun, EachFailureHasItsCategory) {
  std::vector<std::string> all;
  json s = good();
  EXPECT_EQ(judge(&s, 0, all), "");
  EXPECT_TRUE(all.empty());

  s = good();
  s["collided"] = true;
  s["min_distance_m"] = -0.002;
  EXPECT_EQ(judge(&s, 0, all), "collided");
  EXPECT_EQ(all, (std::vector<std::string>{"collided", "below_d_lim"}));

  s = good();
  s["min_distance_m"] = 0.0099;
  EXPECT_EQ(judge(&s, 0, all), "below_d_lim");

  s = good();
  s["max_ee_error_moving_m"] = 0.0011;
  EXPECT_EQ(judge(&s, 0, all), "tool_error");
  s = good();
  s["final_ee_error_m"] = 0.00011;
  EXPECT_EQ(judge(&s, 0, all), "tool_error");

  s = good();
  s["outcome"] = "stalled";
  EXPECT_EQ(judge(&s, 1 << 8, all), "stalled");
  s["outcome"] = "timed_out";
  EXPECT_EQ(judge(&s, 1 << 8, all), "timed_out");
  s["outcome"] = "stopped";
  EXPECT_EQ(judge(&s, 0, all), "not_done");

  // A fault comes first, whatever else happened.
  s = good();
  s["outcome"] = "faulted";
  s["fault"] = "node 'driver': joint 1 faulted: velocity_limit";
  s["collided"] = true;
  EXPECT_EQ(judge(&s, 1 << 8, all), "faulted");
  EXPECT_EQ(all.size(), 2u);

  // No summary, or a non-zero exit with figures that look fine: faulted.
  EXPECT_EQ(judge(nullptr, 0, all), "faulted");
  s = good();
  EXPECT_EQ(judge(&s, 1 << 8, all), "faulted");
  // Missing figures never pass.
  s = good();
  s.erase("min_distance_m");
  EXPECT_EQ(judge(&s, 0, all), "below_d_lim");
}

TEST(SceneYaml, ReadsBackAsTheSameObstacle) {
  const scene::Scene base = scene::load_scene_file(kConfigs + "scenes/solar_panel.yaml");
  scene::Obstacle o;
  o.name = "obstacle";
  o.id = 2;
  o.shape = scene::Shape::kCapsule;
  o.radius = 0.035;
  o.length = 0.21;
  o.X_WO.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  o.X_WO.translation() = Eigen::Vector3d(0.1, -0.2, -0.3);
  o.motion.smooth = false;
  const Eigen::Quaterniond q(o.X_WO.rotation());
  o.motion.waypoints = {{1.0, {0.1, -0.2, -0.3}, q}, {2.5, {0.0, 0.1, -0.4}, q}, {4.0, {0.1, -0.2, -0.3}, q}};
  const std::string text = selfmotion::cli::scene_yaml(base, "round_trip", o);
  const scene::Scene back = scene::load_scene_string(text, "round_trip");
  ASSERT_EQ(back.obstacles.size(), 2u);
  EXPECT_EQ(back.name, "round_trip");
  const scene::Obstacle& panel = back.obstacles[0];
  EXPECT_LT((panel.X_WO.matrix() - base.obstacles[0].X_WO.matrix()).norm(), 1e-8);
  EXPECT_LT((panel.box_size - base.obstacles[0].box_size).norm(), 1e-9);
  const scene::Obstacle& c = back.obstacles[1];
  EXPECT_EQ(c.shape, scene::Shape::kCapsule);
  EXPECT_NEAR(c.radius, 0.035, 1e-12);
  EXPECT_NEAR(c.length, 0.21, 1e-12);
  for (double t : {0.0, 1.0, 1.7, 2.5, 3.2, 4.0, 9.0}) {
    const Eigen::Isometry3d a = scene::pose_at(o, t), b = scene::pose_at(c, t);
    EXPECT_LT((a.matrix() - b.matrix()).norm(), 1e-8) << "t = " << t;
  }
}

// A path of the HIT arm from the paper's start pose, the elbow swinging as joint 1 turns.
ArmPath test_path() {
  ArmPath p;
  const double q0[7] = {100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3};
  for (int i = 0; i <= 800; ++i) {
    const double t = 0.01 * i;
    std::array<double, 7> q{};
    for (std::size_t j = 0; j < 7; ++j) q[j] = q0[j] * M_PI / 180;
    q[0] += 0.4 * std::sin(M_PI * t / 16);  // 0.4 rad over 8 s, smoothly
    q[3] += 0.2 * t / 8;
    p.t.push_back(t);
    p.q.push_back(q);
  }
  return p;
}

// Distance from x to the segment [a, b].
double segment_point(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& x) {
  const Eigen::Vector3d ab = b - a;
  const double s = std::clamp((x - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + s * ab - x).norm();
}

class DrawScenes : public ::testing::Test {
 protected:
  void SetUp() override {
    base = scene::load_scene_file(kConfigs + "scenes/empty.yaml");
    sweep = std::make_unique<ArmSweep>(kConfigs + "robots/hit_arm.urdf", kConfigs + "robots/hit_arm.geometry.yaml",
                                       test_path(), base.robot.X_WB);
    study.seed = 42;
    SceneFamily ball;
    ball.name = "ball";
    ball.kind = FamilyKind::kSphere;
    ball.count = 12;
    ball.time_s = {3.0, 7.0};
    ball.clearance_m = {-0.02, 0.01};
    SceneFamily moving = ball;
    moving.name = "moving_capsule";
    moving.kind = FamilyKind::kCapsule;
    moving.moving = true;
    moving.count = 8;
    SceneFamily panel;
    panel.name = "panel";
    panel.kind = FamilyKind::kPanel;
    panel.count = 8;
    panel.position = {-0.1425, 0.2468, -0.2};
    panel.normal = {-0.5, 0.866, 0};
    panel.edge_m = {0.3, 0.5};
    study.families = {ball, moving, panel};
  }
  scene::Scene base;
  std::unique_ptr<ArmSweep> sweep;
  SceneStudy study;
};

TEST_F(DrawScenes, SpheresSitBesideTheElbowAtTheirClearance) {
  const auto scenes = selfmotion::cli::draw_scenes(study, base, *sweep);
  ASSERT_EQ(scenes.size(), 28u);
  int balls = 0;
  for (const DrawnScene& s : scenes) {
    if (s.family != "ball") continue;
    ++balls;
    // The elbow at t_cross by the sweep, against the obstacle centre: |c - E| = r + r_link + clearance.
    Eigen::Vector3d e, v;
    sweep->elbow(s.t_cross, e, v);
    const double gap = (s.obstacle.X_WO.translation() - e).norm() - s.obstacle.radius - sweep->elbow_radius();
    EXPECT_NEAR(gap, s.clearance, 1e-9) << s.id;
    EXPECT_GE(s.clearance, -0.02);
    EXPECT_LT(s.clearance, 0.01);
    EXPECT_GE(s.t_cross, 3.0);
    EXPECT_LT(s.t_cross, 7.0);
    // Its side is across the elbow's path: the centre lies in the plane normal to the path.
    EXPECT_NEAR((s.obstacle.X_WO.translation() - e).normalized().dot(v.normalized()), 0.0, 1e-9) << s.id;
    // The whole arm's distance at the nearest sample, as the distance query measures it, is no
    // more than the elbow point's own (capsules around E).
    const std::size_t i = static_cast<std::size_t>(std::lround(s.t_cross / 0.01));
    EXPECT_LE(sweep->distance(i, s.obstacle, false), std::max(0.0, s.clearance) + 0.002) << s.id;
  }
  EXPECT_EQ(balls, 12);
}

TEST_F(DrawScenes, MovingObstaclesArriveOnTimeAndLeave) {
  const auto scenes = selfmotion::cli::draw_scenes(study, base, *sweep);
  for (const DrawnScene& s : scenes) {
    if (!s.moving) continue;
    const auto& w = s.obstacle.motion.waypoints;
    ASSERT_EQ(w.size(), 4u) << s.id;
    EXPECT_NEAR(w[1].t, s.t_cross, 1e-12);
    // Constant speed in and out, the drawn one.
    EXPECT_NEAR((w[1].position - w[0].position).norm() / (w[1].t - w[0].t), s.speed, 1e-9) << s.id;
    EXPECT_NEAR((w[3].position - w[2].position).norm() / (w[3].t - w[2].t), s.speed, 1e-9) << s.id;
    EXPECT_NEAR(selfmotion::scene::peak_speed(s.obstacle), s.speed, 1e-6) << s.id;
    EXPECT_LT((w[3].position - w[0].position).norm(), 1e-12) << "leaves the way it came";
    EXPECT_GE(w[0].t, 0.5 - 1e-9);
    // Capsules lie across the side they sit on: their axis is normal to the centre's offset.
    Eigen::Vector3d e, v;
    sweep->elbow(s.t_cross, e, v);
    const Eigen::Vector3d axis = Eigen::Quaterniond(w[1].orientation) * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(axis.dot((w[1].position - e).normalized()), 0.0, 1e-6) << s.id;
  }
}

TEST_F(DrawScenes, ObstaclesKeepClearOfTheWristWhereverTheyAre) {
  // Brute force: each sphere's centre, where it is at each path sample, against the wrist
  // capsule's axis on an analytic segment distance (not the distance query the drawing used).
  const auto scenes = selfmotion::cli::draw_scenes(study, base, *sweep);
  int checked = 0;
  for (const DrawnScene& s : scenes) {
    if (s.obstacle.shape != scene::Shape::kSphere) continue;
    for (std::size_t i = 0; i < sweep->path().t.size(); i += 5) {
      const auto& pose = sweep->pose(i);
      const Eigen::Vector3d c = scene::pose_at(s.obstacle, sweep->path().t[i]).translation();
      for (int k = 0; k < pose.capsule_count; ++k) {
        const auto& cap = pose.capsules[static_cast<std::size_t>(k)];
        if (cap.part != selfmotion::geometry::ArmPart::kWrist) continue;
        const double d = segment_point(cap.axis.a, cap.axis.b, c) - cap.radius - s.obstacle.radius;
        EXPECT_GE(d, study.wrist_clear_m - 1e-9) << s.id << " at sample " << i;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

TEST_F(DrawScenes, SameSeedSameScenesAndFamiliesDrawIndependently) {
  const auto a = selfmotion::cli::draw_scenes(study, base, *sweep);
  const auto b = selfmotion::cli::draw_scenes(study, base, *sweep);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].yaml, b[i].yaml);
  // Another count for the first family and another family order: the panels stay as they were.
  SceneStudy other = study;
  other.families[0].count = 3;
  std::swap(other.families[1], other.families[2]);
  const auto c = selfmotion::cli::draw_scenes(other, base, *sweep);
  std::vector<const DrawnScene*> pa, pc;
  for (const auto& s : a) if (s.family == "panel") pa.push_back(&s);
  for (const auto& s : c) if (s.family == "panel") pc.push_back(&s);
  ASSERT_EQ(pa.size(), pc.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_LT((pa[i]->obstacle.X_WO.matrix() - pc[i]->obstacle.X_WO.matrix()).norm(), 1e-15);
    EXPECT_LT((pa[i]->obstacle.box_size - pc[i]->obstacle.box_size).norm(), 1e-15);
  }
  // Another seed: other scenes.
  other = study;
  other.seed = 43;
  const auto d = selfmotion::cli::draw_scenes(other, base, *sweep);
  int same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += a[i].yaml == d[i].yaml;
  EXPECT_EQ(same, 0);
}

TEST_F(DrawScenes, PanelsStayWithinTheirRanges) {
  const auto scenes = selfmotion::cli::draw_scenes(study, base, *sweep);
  const Eigen::Vector3d n0 = Eigen::Vector3d(-0.5, 0.866, 0).normalized();
  for (const DrawnScene& s : scenes) {
    if (s.family != "panel") continue;
    const auto& o = s.obstacle;
    EXPECT_LE((o.X_WO.translation() - Eigen::Vector3d(-0.1425, 0.2468, -0.2)).norm(), 0.04 + 1e-12);
    const Eigen::Vector3d n = o.X_WO.rotation().col(2);
    // Turned about z by at most 25 deg and tilted by at most 15 deg: the normal within 25 + 15
    // of the reference, its elevation within 15.
    EXPECT_LE(std::acos(std::clamp(n.dot(n0), -1.0, 1.0)), (25.0 + 15.0) * M_PI / 180 + 1e-9);
    EXPECT_LE(std::abs(std::asin(std::clamp(n.z(), -1.0, 1.0))), 15.0 * M_PI / 180 + 1e-9);
    EXPECT_GE(o.box_size.x(), 0.3);
    EXPECT_LE(o.box_size.x(), 0.5);
    EXPECT_DOUBLE_EQ(o.box_size.z(), 0.01);
  }
}

}  // namespace
