#include "goal_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace selfmotion::trajectory {

namespace {

Eigen::Quaterniond quaternion(const double wxyz[4]) { return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]); }

std::string num(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

GoalScreen screen_goal(const TaskCheck& check, const Eigen::Vector3d& p, const double wxyz[4]) noexcept {
  const Eigen::Quaterniond q = quaternion(wxyz);
  if (!p.allFinite() || !q.coeffs().allFinite()) return GoalScreen::kNotFinite;
  if (!(std::abs(q.norm() - 1.0) <= 1e-3)) return GoalScreen::kNotUnit;
  if (!check.reach(p, q.normalized()).reachable) return GoalScreen::kOutOfReach;
  return GoalScreen::kOk;
}

std::string describe_screen(GoalScreen screen, const TaskCheck& check, const Eigen::Vector3d& p,
                            const double wxyz[4]) {
  const Eigen::Quaterniond q = quaternion(wxyz);
  switch (screen) {
    case GoalScreen::kOk: return {};
    case GoalScreen::kNotFinite: return "the goal is not finite (a NaN or an infinity in its pose)";
    case GoalScreen::kNotUnit:
      return "the goal's orientation is not a unit quaternion (w x y z): norm " + num("%.6g", q.norm());
    case GoalScreen::kOutOfReach: return check.goal_out_of_reach(p, q.normalized());
  }
  return "unknown";
}

GoalPlan plan_goal(TaskCheck& check, const Eigen::Vector3d& p_start, const Eigen::Quaterniond& quat_start,
                   const arm::Vector7& q, const Eigen::Vector3d& p_goal, const double quat_goal_wxyz[4],
                   const GoalLimits& limits) {
  GoalPlan plan;
  if (const GoalScreen s = screen_goal(check, p_goal, quat_goal_wxyz); s != GoalScreen::kOk) {
    plan.error = describe_screen(s, check, p_goal, quat_goal_wxyz);
    return plan;
  }
  if (!q.allFinite()) {
    plan.error = "the measured joint state is not finite";
    return plan;
  }
  const Eigen::Quaterniond qs = quat_start.normalized();
  const Eigen::Quaterniond qg = quaternion(quat_goal_wxyz).normalized();
  const std::vector<double> waypoints = {p_start.x(), p_start.y(), p_start.z(), p_goal.x(), p_goal.y(), p_goal.z()};
  const std::vector<double> orientations = {qs.w(), qs.x(), qs.y(), qs.z(), qg.w(), qg.x(), qg.y(), qg.z()};
  // Timing first at 1 s: the peaks do not depend on the duration (task_check.hpp).
  if (std::string e = plan.path.build(waypoints, {1.0}, orientations, 0.0); !e.empty()) {
    plan.error = "the segment to the goal: " + e;
    return plan;
  }
  const CartesianPath::Segment& seg = plan.path.segments().front();
  if (std::string e = check.check_goal_segment(seg); !e.empty()) {
    plan.error = e;
    return plan;
  }
  const SegmentPeaks peaks = check.peaks(seg, q);
  if (!peaks.finite) {
    plan.error = "the motion to the goal passes through a singularity of the arm (its joint motion is unbounded)";
    return plan;
  }
  plan.shortest = check.shortest_duration(peaks, limits.margin, limits.a_max, &plan.joint);
  if (plan.shortest > limits.max_duration_s) {
    plan.error = "the motion to the goal needs at least " + num("%.4g", plan.shortest) + " s for joint " +
                 std::to_string(plan.joint + 1) + " within " + num("%.3g", limits.margin) +
                 " x its limits, more than goal_max_duration_s = " + num("%.4g", limits.max_duration_s) + " s";
    return plan;
  }
  plan.duration = std::max(plan.shortest, limits.min_duration_s);
  if (std::string e = plan.path.build(waypoints, {plan.duration}, orientations, 0.0); !e.empty()) {
    plan.error = "the segment to the goal: " + e;
  }
  return plan;
}

}  // namespace selfmotion::trajectory
