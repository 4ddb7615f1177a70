// A tool goal received at run time (the trajectory's `new_goal` input), checked as a waypoint is
// (task_check.hpp) and turned into the one rest-to-rest segment that takes the reference there
// from where it rests.
//
// - screen_goal (allocation-free, noexcept: the loop runs it when a goal arrives): finite values,
//   a unit quaternion (to 1e-3), and the goal pose within the S-R-S reach. A goal it refuses never
//   disturbs the task.
// - plan_goal (allocates: the trajectory's worker thread runs it, off the loop): the straight
//   segment from the reference's pose at rest to the goal, its orientation on the geodesic, within
//   reach at 199 points along it (as a waypoint's segment); its resolved-rate joint motion from the
//   measured q finite (no singularity); its duration the shortest that keeps every joint within
//   margin x its velocity and acceleration limits (TaskCheck::shortest_duration), at least
//   min_duration_s; a goal that needs more than max_duration_s is refused.
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "cartesian_path.hpp"
#include "task_check.hpp"

namespace selfmotion::trajectory {

enum class GoalScreen { kOk, kNotFinite, kNotUnit, kOutOfReach };

// quat_wxyz: w, x, y, z.
GoalScreen screen_goal(const TaskCheck& check, const Eigen::Vector3d& p_goal, const double quat_wxyz[4]) noexcept;
// Why screen_goal refused (allocates).
std::string describe_screen(GoalScreen screen, const TaskCheck& check, const Eigen::Vector3d& p_goal,
                            const double quat_wxyz[4]);

struct GoalLimits {
  double margin = 0.9;                                   // feasibility_margin
  arm::Vector7 a_max = arm::Vector7::Constant(10.0);     // rad/s^2
  double min_duration_s = 1.0, max_duration_s = 60.0;    // s
};

struct GoalPlan {
  std::string error;      // empty: accepted
  CartesianPath path;     // accepted: start -> goal, start hold 0, one segment of `duration`
  double duration = 0;    // s
  double shortest = 0;    // s, the shortest feasible duration (before min_duration_s)
  int joint = -1;         // 0-based, the joint that binds the shortest duration
};

GoalPlan plan_goal(TaskCheck& check, const Eigen::Vector3d& p_start, const Eigen::Quaterniond& quat_start,
                   const arm::Vector7& q, const Eigen::Vector3d& p_goal, const double quat_goal_wxyz[4],
                   const GoalLimits& limits);

}  // namespace selfmotion::trajectory
