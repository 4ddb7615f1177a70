// ArmPlanner against independent oracles, in the scene of configs/in_plane_obstacle.yaml (the
// paper's panel and a post that closes the elbow's way out):
// - conformance over several OMPL planners by name: solve, clear, solve again, and an
//   always-terminating condition gives a timeout;
// - every state of a returned path, interpolated densely, keeps the margin by a brute-force
//   distance written here (sampled capsule axes and arm plane against boxes and voxel cubes,
//   with their own point-box formula), with the map's voxels and the scene's boxes;
// - the goal reaches the pose (forward kinematics) and is the clearest of its family;
// - the timing keeps every joint within its speed and acceleration limits, rest to rest.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "arm_planner.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace selfmotion::planning {
namespace {

const std::string kRobots = SELFMOTION_SOURCE_DIR "/configs/robots/";

struct Box {
  Eigen::Isometry3d X_BO;
  Eigen::Isometry3d X_OB;
  Eigen::Vector3d half;
};

// Distance from a point to a box, from the point's coordinates in the box's frame.
double point_box(const Eigen::Vector3d& p_B, const Box& b) {
  const Eigen::Vector3d p = b.X_OB * p_B;
  return (p.cwiseAbs() - b.half).cwiseMax(0.0).norm();
}

// The same for a cube along B's axes.
double point_cube(const Eigen::Vector3d& p_B, const Box& b) {
  return ((p_B - b.X_BO.translation()).cwiseAbs() - b.half).cwiseMax(0.0).norm();
}

Box box(const Eigen::Vector3d& centre, const Eigen::Vector3d& size, const Eigen::Matrix3d& R) {
  Box b;
  b.X_BO.setIdentity();
  b.X_BO.linear() = R;
  b.X_BO.translation() = centre;
  b.X_OB = b.X_BO.inverse();
  b.half = 0.5 * size;
  return b;
}

// The scene of configs/scenes/in_plane_obstacle.yaml (panel: normal (-0.5, 0.866, 0), O's y
// as near the world's +z as the normal allows).
std::vector<Box> scene_boxes() {
  const Eigen::Vector3d z = Eigen::Vector3d(-0.5, 0.866, 0).normalized();
  const Eigen::Vector3d y = (Eigen::Vector3d::UnitZ() - z.z() * z).normalized();
  Eigen::Matrix3d R;
  R.col(0) = y.cross(z);
  R.col(1) = y;
  R.col(2) = z;
  return {box({-0.1425, 0.2468, -0.200}, {0.40, 0.40, 0.01}, R),
          box({-0.274, 0.050, -0.387}, {0.06, 0.06, 0.08}, Eigen::Matrix3d::Identity())};
}

std::vector<geometry::KnownObstacle> to_known(const std::vector<Box>& boxes) {
  std::vector<geometry::KnownObstacle> k;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    geometry::KnownObstacle o;
    o.shape = geometry::KnownObstacle::Shape::kBox;
    o.id = static_cast<std::uint32_t>(i + 1);
    o.X_BO = boxes[i].X_BO;
    o.half_size = boxes[i].half;
    k.push_back(o);
  }
  return k;
}

class PlannerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    arm::LoadOptions o;
    o.tip_frame = "tool0";
    model_ = std::make_unique<arm::ArmModel>(arm::ArmModel::from_urdf_file(kRobots + "hit_arm.urdf", o));
    geometry_ = geometry::load_arm_geometry(kRobots + "hit_arm.geometry.yaml", *model_);
    data_ = std::make_unique<arm::ArmData>(*model_);
    start_ << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
    start_ *= M_PI / 180.0;
    // Where self-motion stalls in configs/in_plane_obstacle.yaml, the elbow between panel and post.
    stalled_ << 0.5948, 0.6585, -0.1066, -2.4297, -0.0666, 1.7734, -0.5308;
    goal_pose_.setIdentity();
    goal_pose_.linear() = Eigen::Quaterniond(0, 1, 0, 0).toRotationMatrix();
    goal_pose_.translation() = Eigen::Vector3d(0.0, 0.0, -0.5);
  }

  // Brute force: the capsule axes sampled every 1 mm and the arm plane on a 5 mm barycentric
  // grid, each sample's distance to every box and voxel cube, less the part's radius.
  double brute_distance(const Vector7& q, const std::vector<Box>& boxes, const std::vector<Box>& cubes) {
    arm::forward_kinematics(*model_, *data_, q);
    auto at = [&](const geometry::BodyPoint& p) { return Eigen::Vector3d(data_->X_BL[p.body] * p.p_L); };
    auto nearest = [&](const Eigen::Vector3d& x) {
      double d = 1e9;
      for (const Box& b : boxes) d = std::min(d, point_box(x, b));
      for (const Box& b : cubes) d = std::min(d, point_cube(x, b));
      return d;
    };
    double best = 1e9;
    for (const auto& c : geometry_.capsules) {
      const Eigen::Vector3d a = at(c.from), b = at(c.to);
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 1e-3)));
      for (int i = 0; i <= n; ++i) best = std::min(best, nearest(a + (b - a) * (double(i) / n)) - c.radius);
    }
    if (geometry_.arm_plane) {
      const Eigen::Vector3d s = at(geometry_.s), e = at(geometry_.e), w = at(geometry_.w);
      const int n = static_cast<int>(std::ceil(std::max((e - s).norm(), (w - s).norm()) / 5e-3));
      for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j)
          best = std::min(best, nearest(s + (e - s) * (double(i) / n) + (w - s) * (double(j) / n)) -
                                    geometry_.arm_plane_radius);
    }
    return best;
  }

  // Every state of the path, at most `step` of joint motion apart.
  static std::vector<Vector7> densify(const std::vector<Vector7>& path, double step) {
    std::vector<Vector7> out;
    for (std::size_t k = 1; k < path.size(); ++k) {
      const int n = std::max(1, static_cast<int>(std::ceil((path[k] - path[k - 1]).lpNorm<Eigen::Infinity>() / step)));
      for (int i = 0; i < n; ++i) out.push_back(path[k - 1] + (path[k] - path[k - 1]) * (double(i) / n));
    }
    out.push_back(path.back());
    return out;
  }

  std::unique_ptr<arm::ArmModel> model_;
  geometry::ArmGeometry geometry_;
  std::unique_ptr<arm::ArmData> data_;
  Vector7 start_, stalled_;
  Eigen::Isometry3d goal_pose_;
};

TEST_F(PlannerTest, UnknownPlannerNameIsRefusedWithTheKnownOnes) {
  PlannerOptions o;
  o.planner = "NoSuchPlanner";
  try {
    ArmPlanner p(*model_, geometry_, o);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("RRTConnect"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("got 'NoSuchPlanner'"), std::string::npos) << e.what();
  }
}

TEST_F(PlannerTest, GoalReachesThePoseAndIsTheClearestOfItsFamily) {
  ArmPlanner p(*model_, geometry_, {});
  p.set_obstacles(nullptr, to_known(scene_boxes()));
  const GoalChoice g = p.select_goal(start_, goal_pose_);
  ASSERT_TRUE(g.ok) << g.reason;
  arm::forward_kinematics(*model_, *data_, g.q);
  EXPECT_LT((data_->X_BT.translation() - goal_pose_.translation()).norm(), 1e-6);
  EXPECT_LT(Eigen::AngleAxisd(data_->X_BT.rotation().transpose() * goal_pose_.rotation()).angle(), 1e-6);
  EXPECT_GT(g.candidates, 20);
  // The same pose with the elbow where self-motion alone leaves it (between panel and post) is
  // blocked; the chosen one is clear by much more than the margin.
  EXPECT_GT(brute_distance(g.q, scene_boxes(), {}), 0.05);
  std::printf("goal: arm angle %+.0f deg, clearance %.1f mm, %d candidates\n", g.arm_angle_deg, g.clearance * 1e3,
              g.candidates);
}

class PlannerConformance : public PlannerTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(PlannerConformance, SolveClearSolveAgainAndTimeout) {
  PlannerOptions o;
  o.planner = GetParam();
  ArmPlanner p(*model_, geometry_, o);
  p.set_obstacles(nullptr, to_known(scene_boxes()));
  const GoalChoice g = p.select_goal(stalled_, goal_pose_);
  ASSERT_TRUE(g.ok) << g.reason;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const PlanResult r = p.plan(stalled_, g.q, 20.0);
    ASSERT_EQ(r.status, PlanStatus::kSolved) << GetParam() << ": " << r.reason;
    ASSERT_GE(r.path.size(), 2u);
    EXPECT_EQ(r.path.front(), stalled_);
    EXPECT_LT((r.path.back() - g.q).norm(), 1e-9);
    EXPECT_DOUBLE_EQ(r.margin, o.margin);  // the stalled state is 23 mm clear
    for (std::size_t i = 1; i < r.path.size(); ++i) EXPECT_TRUE(p.segment_valid(r.path[i - 1], r.path[i], r.margin));
    std::printf("%s attempt %d: %zu vertices, %.1f ms, margin %.1f mm\n", GetParam().c_str(), attempt, r.path.size(),
                r.solve_s * 1e3, r.margin * 1e3);
    p.clear();
  }
  const PlanResult t = p.plan(stalled_, g.q, ompl::base::plannerAlwaysTerminatingCondition());
  EXPECT_EQ(t.status, PlanStatus::kTimeout) << t.reason;
  EXPECT_TRUE(t.path.empty());
}

INSTANTIATE_TEST_SUITE_P(ByName, PlannerConformance,
                         ::testing::Values("RRTConnect", "RRT", "BiTRRT", "BKPIECE1", "LBKPIECE1", "BiEST", "SBL",
                                           "PRM", "LazyPRM"));

TEST_F(PlannerTest, EveryStateOfThePathKeepsTheMarginByBruteForceWithMapAndScene) {
  // The post as a map (a shell of 10 mm voxel cubes), the panel as a known obstacle.
  const std::vector<Box> boxes = scene_boxes();
  const double res = 0.01;
  std::vector<geometry::VoxelKey> keys;
  std::vector<Box> cubes;
  const Box& post = boxes[1];
  const Eigen::Vector3d lo = post.X_BO.translation() - post.half, hi = post.X_BO.translation() + post.half;
  const geometry::VoxelKey a = geometry::VoxelObstacles::key_of(lo + Eigen::Vector3d::Constant(1e-9), res);
  const geometry::VoxelKey b = geometry::VoxelObstacles::key_of(hi - Eigen::Vector3d::Constant(1e-9), res);
  for (int x = a.x; x <= b.x; ++x)
    for (int y = a.y; y <= b.y; ++y)
      for (int z = a.z; z <= b.z; ++z) {
        if (x != a.x && x != b.x && y != a.y && y != b.y && z != a.z && z != b.z) continue;
        keys.push_back({x, y, z});
        const Eigen::Vector3d c = (Eigen::Vector3d(x, y, z) + Eigen::Vector3d::Constant(0.5)) * res;
        cubes.push_back(box(c, Eigen::Vector3d::Constant(res), Eigen::Matrix3d::Identity()));
      }
  auto voxels = std::make_shared<const geometry::VoxelObstacles>(res, keys);
  for (const char* name : {"RRTConnect", "BiTRRT", "BKPIECE1"}) {
    PlannerOptions o;
    o.planner = name;
    ArmPlanner p(*model_, geometry_, o);
    p.set_obstacles(voxels, to_known({boxes[0]}));
    const GoalChoice g = p.select_goal(stalled_, goal_pose_);
    ASSERT_TRUE(g.ok) << g.reason;
    const PlanResult r = p.plan(stalled_, g.q, 20.0);
    ASSERT_EQ(r.status, PlanStatus::kSolved) << r.reason;
    double worst = 1e9;
    const auto dense = densify(r.path, 0.5 * M_PI / 180.0);
    for (const Vector7& q : dense) worst = std::min(worst, brute_distance(q, {boxes[0]}, cubes));
    EXPECT_GE(worst, r.margin) << name;
    std::printf("%s: %zu states checked, least brute-force distance %.2f mm (margin %.1f mm)\n", name, dense.size(),
                worst * 1e3, r.margin * 1e3);
  }
}

TEST_F(PlannerTest, StartCloserThanTheMarginRelaxesItOrFails) {
  PlannerOptions o;
  o.margin = 0.1;  // the start is 75 mm from the panel
  o.min_margin = 0.05;
  ArmPlanner p(*model_, geometry_, o);
  p.set_obstacles(nullptr, to_known(scene_boxes()));
  const GoalChoice g = p.select_goal(start_, goal_pose_);
  ASSERT_TRUE(g.ok);
  const PlanResult r = p.plan(start_, g.q, ompl::base::plannerAlwaysTerminatingCondition());
  EXPECT_NEAR(r.margin, r.start_clearance - 2e-3, 1e-12);  // 2 mm of slack kept at the start
  o.min_margin = 0.09;
  ArmPlanner strict(*model_, geometry_, o);
  strict.set_obstacles(nullptr, to_known(scene_boxes()));
  const PlanResult f = strict.plan(start_, g.q, 1.0);
  EXPECT_EQ(f.status, PlanStatus::kFailed);
  EXPECT_NE(f.reason.find("start too close"), std::string::npos) << f.reason;
}

TEST(TimeParameterise, RestToRestWithinTheLimits) {
  std::vector<Vector7> path(3);
  path[0].setZero();
  path[1] << 1.0, -0.5, 0.2, 0.0, 0.3, -1.2, 0.05;
  path[2] << 0.2, 0.4, 0.2, 0.8, 0.3, -1.0, 0.0;
  const Vector7 v = Vector7::Constant(0.6), a = Vector7::Constant(1.5);
  const auto w = time_parameterise(path, v, a, 0.01);
  ASSERT_GT(w.size(), 10u);
  EXPECT_EQ(w.front().q, path[0]);
  EXPECT_EQ(w.back().q, path[2]);
  double peak_v = 0, peak_a = 0;
  bool passed_vertex = false;
  for (std::size_t i = 1; i < w.size(); ++i) {
    ASSERT_GT(w[i].t, w[i - 1].t);
    peak_v = std::max(peak_v, (w[i].q_dot.cwiseQuotient(v)).lpNorm<Eigen::Infinity>());
    // Finite differences of the velocity, against the limit.
    peak_a = std::max(peak_a, ((w[i].q_dot - w[i - 1].q_dot) / (w[i].t - w[i - 1].t)).cwiseQuotient(a).lpNorm<Eigen::Infinity>());
    if ((w[i].q - path[1]).norm() < 1e-12) {
      passed_vertex = true;
      EXPECT_LT(w[i].q_dot.norm(), 1e-12);  // rest at every vertex
    }
  }
  EXPECT_TRUE(passed_vertex);
  EXPECT_LE(peak_v, 1.0 + 1e-9);
  EXPECT_GT(peak_v, 0.9);  // the slowest-allowed joint does use its limit
  EXPECT_LE(peak_a, 1.0 + 1e-3);
  EXPECT_THROW(time_parameterise(path, Vector7::Zero(), a, 0.01), std::invalid_argument);
}

}  // namespace
}  // namespace selfmotion::planning
