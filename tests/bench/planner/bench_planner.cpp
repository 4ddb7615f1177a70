// bench_planner: planning time in the in-plane scene (configs/scenes/in_plane_obstacle.yaml:
// the paper's panel and the post that closes the elbow's way out), both planners on the same
// 5 mm OcTree of the scene, from the state where self-motion stalled to the same goal:
// - ours: ArmPlanner (RRTConnect, certified motions against VoxelObstacles, margin 20 mm);
// - baseline: a plain OMPL SimpleSetup (RRTConnect, OMPL's discrete motion checking) whose
//   validity checker calls FCL 0.7's OcTree collision with the capsules inflated by the margin.
// Each one's time to an exact solution (no simplification), median and spread over N runs.
// Not a ctest test. Usage: bench_planner [runs]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/RandomNumbers.h>

#include "arm_planner.hpp"
#include "map_state.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/scene/scene.hpp"

namespace sp = selfmotion::planning;
namespace sa = selfmotion::arm;
namespace sg = selfmotion::geometry;
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5)];
}

// Every 5 mm voxel whose centre lies inside a box of the scene.
std::shared_ptr<octomap::OcTree> scene_map(const selfmotion::scene::Scene& scene, double res) {
  auto tree = std::make_shared<octomap::OcTree>(res);
  for (const auto& o : scene.obstacles) {
    const Eigen::Vector3d h = 0.5 * o.box_size;
    const double r = h.norm();
    const Eigen::Vector3d c = o.X_WO.translation();
    for (double x = c.x() - r; x <= c.x() + r; x += res)
      for (double y = c.y() - r; y <= c.y() + r; y += res)
        for (double z = c.z() - r; z <= c.z() + r; z += res) {
          const octomap::OcTreeKey k = tree->coordToKey(x, y, z);
          const octomap::point3d p = tree->keyToCoord(k);
          const Eigen::Vector3d local = o.X_WO.inverse() * Eigen::Vector3d(p.x(), p.y(), p.z());
          if ((local.cwiseAbs() - h).maxCoeff() <= 0.5 * res) tree->updateNode(k, true);
        }
  }
  return tree;
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::atoi(argv[1]) : 30;
  const double d_max = argc > 2 ? std::atof(argv[2]) : sp::PlannerOptions{}.d_max;
  ompl::RNG::setSeed(1);
  const std::string dir = SELFMOTION_SOURCE_DIR "/configs/";
  sa::LoadOptions lo;
  lo.tip_frame = "tool0";
  const sa::ArmModel model = sa::ArmModel::from_urdf_file(dir + "robots/hit_arm.urdf", lo);
  const sg::ArmGeometry geometry = sg::load_arm_geometry(dir + "robots/hit_arm.geometry.yaml", model);
  const auto scene = selfmotion::scene::load_scene_file(dir + "scenes/in_plane_obstacle.yaml");
  const double res = 0.005, margin = 0.02;
  const auto tree = scene_map(scene, res);
  std::vector<sg::VoxelKey> keys;
  selfmotion::perception::occupied_voxels(*tree, keys);
  auto voxels = std::make_shared<const sg::VoxelObstacles>(res, keys);

  // Where self-motion stalled in configs/in_plane_obstacle.yaml (between panel and post).
  sa::Vector7 start;
  start << 0.5948, 0.6585, -0.1066, -2.4297, -0.0666, 1.7734, -0.5308;
  Eigen::Isometry3d goal_pose = Eigen::Isometry3d::Identity();
  goal_pose.linear() = Eigen::Quaterniond(0, 1, 0, 0).toRotationMatrix();
  goal_pose.translation() = Eigen::Vector3d(0, 0, -0.5);

  sp::PlannerOptions options;
  options.margin = margin;
  options.d_max = d_max;
  sp::ArmPlanner ours(model, geometry, options);
  ours.set_obstacles(voxels, {});
  const sp::GoalChoice goal = ours.select_goal(start, goal_pose);
  if (!goal.ok) {
    std::printf("no goal: %s\n", goal.reason.c_str());
    return 1;
  }
  std::printf("planner: %zu voxels at %.3f m; start clearance %.1f mm; goal at arm angle %+.0f deg, clearance %.1f mm\n",
              voxels->voxel_count(), res, ours.clearance(start) * 1e3, goal.arm_angle_deg, goal.clearance * 1e3);

  std::vector<double> ours_ms;
  double margin_used = margin;
  const std::size_t queries_before = ours.arm_clearance().queries();
  int ours_fail = 0;
  for (int i = 0; i < runs; ++i) {
    const sp::PlanResult r = ours.plan(start, goal.q, 10.0);
    margin_used = r.margin;
    if (r.status != sp::PlanStatus::kSolved) ++ours_fail;
    else ours_ms.push_back(r.solve_s * 1e3);
  }

  const std::size_t ours_queries = ours.arm_clearance().queries() - queries_before;

  // Baseline: SimpleSetup + FCL OcTree collision, capsules inflated by the margin ours used
  // (relaxed at a start closer than 20 mm).
  auto space = std::make_shared<ob::RealVectorStateSpace>(7);
  ob::RealVectorBounds bounds(7);
  for (int i = 0; i < 7; ++i) {
    bounds.setLow(static_cast<unsigned>(i), model.joints()[static_cast<std::size_t>(i)].lower);
    bounds.setHigh(static_cast<unsigned>(i), model.joints()[static_cast<std::size_t>(i)].upper);
  }
  space->setBounds(bounds);
  og::SimpleSetup ss(space);
  auto fcl_tree = std::make_shared<fcl::OcTreed>(std::static_pointer_cast<const octomap::OcTree>(tree));
  fcl::CollisionObjectd map_object(fcl_tree);
  sa::ArmData data(model);
  sg::ArmPose pose;
  std::size_t fcl_checks = 0;
  ss.setStateValidityChecker([&](const ob::State* s) {
    ++fcl_checks;
    const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    sa::Vector7 q;
    for (int i = 0; i < 7; ++i) q[i] = v[i];
    sa::forward_kinematics(model, data, q);
    sg::pose_arm(geometry, data, pose);
    for (int c = 0; c < pose.capsule_count; ++c) {
      const auto& cap = pose.capsules[c];
      const double length = (cap.axis.b - cap.axis.a).norm();
      fcl::Transform3d tf = fcl::Transform3d::Identity();
      tf.translation() = 0.5 * (cap.axis.a + cap.axis.b);
      tf.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (cap.axis.b - cap.axis.a) / length)
                        .toRotationMatrix();
      fcl::CollisionObjectd obj(std::make_shared<fcl::Capsuled>(cap.radius + margin_used, length), tf);
      fcl::CollisionRequestd req;
      fcl::CollisionResultd res_fcl;
      if (fcl::collide(&map_object, &obj, req, res_fcl) > 0) return false;
    }
    return true;
  });
  ss.setPlanner(std::make_shared<og::RRTConnect>(ss.getSpaceInformation()));
  ob::ScopedState<> s(space), g(space);
  for (unsigned i = 0; i < 7; ++i) {
    s[i] = start[static_cast<int>(i)];
    g[i] = goal.q[static_cast<int>(i)];
  }
  ss.setStartAndGoalStates(s, g);
  // OMPL's discrete motion check at its default resolution (1 % of the space's extent, here
  // 0.16 rad, up to centimetres of arm motion between checks), and ten times finer.
  struct Baseline {
    double resolution;
    std::vector<double> ms;
    int fail = 0;
    double checks = 0;
  };
  std::vector<Baseline> baselines = {{0.01, {}, 0, 0}, {0.001, {}, 0, 0}};
  for (Baseline& b : baselines) {
    ss.getSpaceInformation()->setStateValidityCheckingResolution(b.resolution);
    ss.setup();
    fcl_checks = 0;
    for (int i = 0; i < runs; ++i) {
      ss.clear();
      const auto t0 = std::chrono::steady_clock::now();
      const ob::PlannerStatus st = ss.getPlanner()->solve(10.0);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (st == ob::PlannerStatus::EXACT_SOLUTION) b.ms.push_back(ms);
      else ++b.fail;
    }
    b.checks = double(fcl_checks) / runs;
  }

  std::printf("RRTConnect, %d runs each, time to an exact solution; margin %.1f mm, d_max %.2f m:\n", runs,
              margin_used * 1e3, d_max);
  if (!ours_ms.empty())
    std::printf("  ours (certified motions, DistanceQuery):            median %.1f ms, p10 %.1f, p90 %.1f, max %.1f; %d failed\n",
                percentile(ours_ms, 0.5), percentile(ours_ms, 0.1), percentile(ours_ms, 0.9), percentile(ours_ms, 1.0),
                ours_fail);
  for (const Baseline& b : baselines) {
    if (b.ms.empty()) continue;
    std::printf("  SimpleSetup + FCL OcTree collide, resolution %.3f: median %.1f ms, p10 %.1f, p90 %.1f, max %.1f; "
                "%d failed; %.0f checks per run (%.1fx ours)\n",
                b.resolution, percentile(b.ms, 0.5), percentile(b.ms, 0.1), percentile(b.ms, 0.9), percentile(b.ms, 1.0),
                b.fail, b.checks, ours_ms.empty() ? 0.0 : percentile(b.ms, 0.5) / percentile(ours_ms, 0.5));
  }
  if (!ours_ms.empty())
    std::printf("  goal (ours, median <= 50 ms): %s; ours: %.0f clearance queries per run\n",
                percentile(ours_ms, 0.5) <= 50 ? "met" : "NOT met", double(ours_queries) / runs);
  return 0;
}
