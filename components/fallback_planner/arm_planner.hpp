// ArmPlanner: the fallback planner's planning, without ports. Joint-space planning with OMPL
// (any geometric planner by name) for an S-R-S arm among the obstacles of a map and a scene,
// with the distance monitor's own geometry (framework/include/selfmotion/geometry: the link
// capsules and the thickened triangle S-E-W, voxels counted as whole cubes).
//
// Validity. A state is valid when it is inside the joint limits and its clearance (the
// DistanceQuery minimum) is at least margin. A motion is certified, not sampled: every arm point
// moves at most L(a, b) = sum_i R_i |b_i - a_i| along the straight joint-space segment a -> b
// (R_i bounds the distance of any arm point from joint i's axis), and the distance to a set
// only changes by as much as the points move, so a state with slack s = clearance - margin
// certifies the segment a fraction s / L(a, b) on either side. The validator walks the segment
// in such steps and so proves every state of it valid (states with slack below
// kMinSlack count as invalid, so the walk always ends).
//
// Goal. The goal pose is reached by a family of configurations, one per arm angle (the arm's
// self-motion). select_goal finds one by damped Newton steps from a seed, then walks the family
// along n_q (J n_q = 0, J_N n_q = 1, arm/arm_angle.hpp) both ways, each step corrected back onto
// the pose, and keeps the configuration of largest clearance inside the joint limits.
//
// Time. time_parameterise makes every segment of the path rest-to-rest along
// s(u) = 10u^3 - 15u^4 + 6u^5, its duration the least that keeps every joint within its speed
// and acceleration limits, sampled as (t, q, q_dot) waypoints: the joint path follows the
// certified straight segments exactly.
//
// Not real-time: everything here allocates. One ArmPlanner per thread.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <ompl/base/PlannerTerminationCondition.h>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/geometry/arm_geometry.hpp"
#include "selfmotion/geometry/distance_query.hpp"

namespace ompl::base {
class SpaceInformation;
class Planner;
class ProblemDefinition;
}  // namespace ompl::base

namespace selfmotion::planning {

using arm::Vector7;

inline constexpr double kMinSlack = 1e-4;  // [m] clearance above the margin a valid state keeps

// The geometric planners make_planner knows, by their OMPL class names.
const std::vector<std::string>& planner_names();

// Clearance of the arm at a joint state: the distance monitor's minimum over capsules and arm
// plane, capped at d_max (a state farther than d_max reports d_max, a lower bound). The
// planner's validity queries use a short d_max (their cost grows with it), the goal choice a
// long one.
class ArmClearance {
 public:
  ArmClearance(const arm::ArmModel& model, const geometry::ArmGeometry& geometry,
               std::shared_ptr<const geometry::VoxelObstacles> voxels, std::vector<geometry::KnownObstacle> known,
               double d_max);

  double clearance(const Vector7& q);
  // Largest displacement of any arm point along the straight segment a -> b.
  double motion_bound(const Vector7& a, const Vector7& b) const;
  const Vector7& reach() const { return reach_; }
  std::size_t queries() const { return queries_; }

 private:
  const arm::ArmModel& model_;
  const geometry::ArmGeometry& geometry_;
  arm::ArmData data_;
  geometry::ArmPose pose_;
  geometry::DistanceQuery query_;
  geometry::DistanceOptions options_;
  geometry::DistanceResult result_;
  Vector7 reach_ = Vector7::Zero();
  std::size_t queries_ = 0;
};

struct PlannerOptions {
  std::string planner = "RRTConnect";
  double margin = 0.02;            // [m] clearance every state of the path keeps
  double min_margin = 0.012;       // [m] the least the margin may relax to for a start already closer
                                   //     (it relaxes to 2 mm below the start's clearance)
  double d_max = 0.08;             // [m] range of the validity queries (cost grows with it)
  double goal_d_max = 0.25;        // [m] range of the goal family's clearance queries
  double range = 0.0;              // planner's step (rad in joint space); 0: OMPL's default
  double simplify_s = 0.05;        // [s] budget of path simplification
  double goal_step_deg = 3.0;      // arm-angle step of the goal family walk
  double goal_span_deg = 180.0;    // how far the walk goes each way
  double goal_tolerance_m = 1e-6;  // pose error a goal configuration may keep
};

enum class PlanStatus { kSolved, kTimeout, kFailed };
const char* to_string(PlanStatus status);

struct GoalChoice {
  bool ok = false;
  Vector7 q = Vector7::Zero();
  double clearance = 0.0;
  double arm_angle_deg = 0.0;  // along the family, from the first solution found
  int candidates = 0;          // family members inside the joint limits
  std::string reason;          // when not ok
};

struct PlanResult {
  PlanStatus status = PlanStatus::kFailed;
  std::string reason;
  std::vector<Vector7> path;  // start ... goal, every segment certified
  double solve_s = 0.0;       // planner time
  double simplify_s = 0.0;
  double margin = 0.0;        // the margin the path keeps
  double start_clearance = 0.0;
};

struct TimedWaypoint {
  double t = 0.0;
  Vector7 q = Vector7::Zero();
  Vector7 q_dot = Vector7::Zero();
};

class ArmPlanner {
 public:
  // Throws std::invalid_argument for an unknown planner name (the message lists the known ones).
  ArmPlanner(const arm::ArmModel& model, const geometry::ArmGeometry& geometry, PlannerOptions options);
  ~ArmPlanner();

  // New obstacles; clears the planner's data.
  void set_obstacles(std::shared_ptr<const geometry::VoxelObstacles> voxels, std::vector<geometry::KnownObstacle> known);

  double clearance(const Vector7& q) { return clearance_->clearance(q); }
  bool within_limits(const Vector7& q) const;
  // Whether the straight segment a -> b is certified valid at `margin`.
  bool segment_valid(const Vector7& a, const Vector7& b, double margin);

  GoalChoice select_goal(const Vector7& seed, const Eigen::Isometry3d& X_BT_goal);

  // Plans start -> goal until `ptc` says stop. A start closer than the margin (+ 2 mm) relaxes
  // the margin to 2 mm below its clearance, down to min_margin. `untimed_simplification`: the
  // path is simplified for its fixed number of rounds, without the simplify_s wall-clock budget
  // (with a ptc that counts iterations, the whole plan is then the same on any machine).
  PlanResult plan(const Vector7& start, const Vector7& goal, const ompl::base::PlannerTerminationCondition& ptc,
                  bool untimed_simplification = false);
  PlanResult plan(const Vector7& start, const Vector7& goal, double budget_s);
  // Forgets the planner's data (a new problem).
  void clear();

  const ArmClearance& arm_clearance() const { return *clearance_; }
  const PlannerOptions& options() const { return options_; }
  const std::shared_ptr<ompl::base::SpaceInformation>& space_information() const { return si_; }

 private:
  void build_space();
  bool pose_newton(Vector7& q, const Eigen::Isometry3d& X_BT_goal, int iterations);

  const arm::ArmModel& model_;
  const geometry::ArmGeometry& geometry_;
  PlannerOptions options_;
  std::unique_ptr<ArmClearance> clearance_, goal_clearance_;
  arm::ArmData data_;
  Vector7 lower_, upper_;
  double margin_ = 0.02;  // the margin the validity checker applies now
  std::shared_ptr<ompl::base::SpaceInformation> si_;
  std::shared_ptr<ompl::base::Planner> planner_;
};

// Rest-to-rest timing of each segment within |q_dot_i| <= v_max_i and |q_ddot_i| <= a_max_i,
// sampled every sample_s (and at each segment's ends). Throws std::invalid_argument for limits
// that are not positive.
std::vector<TimedWaypoint> time_parameterise(const std::vector<Vector7>& path, const Vector7& v_max,
                                             const Vector7& a_max, double sample_s);

}  // namespace selfmotion::planning
