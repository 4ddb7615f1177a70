#include "trajectory_generator.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace selfmotion::trajectory {

std::string TrajectoryGenerator::configure(const TrajectoryConfig& c) {
  if (!(c.emergency_hold_ramp_s > 0) || !std::isfinite(c.emergency_hold_ramp_s)) {
    return "emergency_hold_ramp_s: expected a duration > 0 s, got " + std::to_string(c.emergency_hold_ramp_s);
  }
  if (!(c.hold_ramp_s > 0) || !std::isfinite(c.hold_ramp_s)) {
    return "hold_ramp_s: expected a duration > 0 s, got " + std::to_string(c.hold_ramp_s);
  }
  loop_ = c.loop;
  if (loop_) {
    if (c.path_finishes_task) {
      return "loop: expected joint_path_end: resume (a looping task never finishes), got finish";
    }
    if (!(c.loop_hold_s >= 0) || !std::isfinite(c.loop_hold_s)) {
      return "loop_hold_s: expected a time >= 0 s, got " + std::to_string(c.loop_hold_s);
    }
  }
  if (std::string e = path_.build(c.waypoints, c.durations, c.orientation_wxyz, c.start_hold_s); !e.empty()) return e;
  if (loop_) {
    // Check the given path first (errors name the user's values), then unfold it: forth, a rest
    // segment (zero displacement, so at rest throughout), back along the same points, a rest.
    const std::size_t n = c.waypoints.size() / 3;
    const bool per_point = c.orientation_wxyz.size() == 4 * n;
    std::vector<double> w, d, q;
    auto add_point = [&](std::size_t i) {
      w.insert(w.end(), c.waypoints.begin() + 3 * i, c.waypoints.begin() + 3 * i + 3);
      if (per_point) q.insert(q.end(), c.orientation_wxyz.begin() + 4 * i, c.orientation_wxyz.begin() + 4 * i + 4);
    };
    for (std::size_t i = 0; i < n; ++i) add_point(i);
    d = c.durations;
    if (c.loop_hold_s > 0) {
      add_point(n - 1);
      d.push_back(c.loop_hold_s);
    }
    for (std::size_t i = n - 1; i-- > 0;) {
      add_point(i);
      d.push_back(c.durations[i]);
    }
    if (c.loop_hold_s > 0) {
      add_point(0);
      d.push_back(c.loop_hold_s);
    }
    if (!per_point) q = c.orientation_wxyz;
    if (std::string e = path_.build(w, d, q, c.start_hold_s); !e.empty()) return "loop: " + e;
    forth_s_ = 0;
    for (double x : c.durations) forth_s_ += x;
    loop_hold_s_ = c.loop_hold_s;
    loop_period_ = path_.end_time() - c.start_hold_s;
  }
  scaling_ = TimeScaling(c.hold_ramp_s);
  emergency_hold_ramp_s_ = c.emergency_hold_ramp_s;
  holds_ = 0;
  path_active_ = false;
  goal_active_ = false;
  path_finishes_task_ = c.path_finishes_task;
  return {};
}

void TrajectoryGenerator::start(double t) noexcept { scaling_.reset(t, holds_ ? 0.0 : 1.0); }

void TrajectoryGenerator::set_hold(HoldSource source, bool on, double t) noexcept {
  holds_ = on ? (holds_ | source) : (holds_ & ~static_cast<unsigned>(source));
  if (on && source == kHoldStatus) scaling_.set_target(t, 0.0, emergency_hold_ramp_s_);
  else scaling_.set_target(t, holds_ ? 0.0 : 1.0);
}

void TrajectoryGenerator::update(double t, CartesianSample& out, Phase& phase) noexcept {
  if (path_active_ && t - path_t0_ >= spline_.end_time()) {
    path_active_ = false;
    set_hold(kHoldJointPath, false, t);
    if (path_finishes_task_) scaling_.reset(t, holds_ ? 0.0 : 1.0, end_time());
  }
  const TimeScaling::State s = scaling_.at(t);
  // A goal waiting to be checked is not the old end: never done meanwhile.
  const bool goal_waits = (holds_ & kHoldGoal) != 0;
  if (goal_active_) {
    evaluate(s.T, s.sigma, s.sigma_dot, out);
    if (s.T >= end_time() && !goal_waits) phase = Phase::kDone;
    else if (holds_ != 0) phase = Phase::kHolding;
    else phase = Phase::kMoving;
    return;
  }
  const double T = loop_time(s.T);
  path_.evaluate(T, s.sigma, s.sigma_dot, out);
  const double in_loop = T - path_.start_hold_s();
  const bool loop_rest = loop_ && ((in_loop >= forth_s_ && in_loop < forth_s_ + loop_hold_s_) ||
                                   in_loop >= loop_period_ - loop_hold_s_);
  if (!loop_ && s.T >= path_.end_time() && !goal_waits) phase = Phase::kDone;
  else if (holds_ != 0 || T < path_.start_hold_s() || loop_rest) phase = Phase::kHolding;
  else phase = Phase::kMoving;
}

void TrajectoryGenerator::evaluate(double T, double sigma, double sigma_dot, CartesianSample& out) const noexcept {
  if (goal_active_ && T >= goal_T0_) {
    goal_path_.evaluate(T - goal_T0_, sigma, sigma_dot, out);
    out.progress = goal_progress0_ + (1.0 - goal_progress0_) * out.progress;
    return;
  }
  path_.evaluate(loop_time(T), sigma, sigma_dot, out);
}

void TrajectoryGenerator::sample(double t, CartesianSample& out) const noexcept {
  const TimeScaling::State s = scaling_.at(t);
  evaluate(s.T, s.sigma, s.sigma_dot, out);
}

namespace {
// The reference's velocity and acceleration vanish exactly (segment ends, holds at rest).
bool at_rest(const CartesianSample& x) noexcept {
  return x.v_B.isZero(0.0) && x.w_B.isZero(0.0) && x.a_B.isZero(0.0) && x.alpha_B.isZero(0.0);
}
}  // namespace

void TrajectoryGenerator::hold_for_goal(double t) noexcept {
  CartesianSample now;
  sample(t, now);
  set_hold(kHoldGoal, true, t);
  // Where the path rests (its first three derivatives vanish) sigma may stop at once.
  if (at_rest(now)) scaling_.reset(t, 0.0, scaling_.at(t).T);
}

bool TrajectoryGenerator::at_rest_for_goal(double t) const noexcept {
  if ((holds_ & kHoldGoal) == 0 || scaling_.target() != 0.0) return false;
  const TimeScaling::State s = scaling_.at(t);
  return s.sigma == 0.0 && s.sigma_dot == 0.0;
}

void TrajectoryGenerator::start_goal(double t, CartesianPath& segment) noexcept {
  const TimeScaling::State s = scaling_.at(t);
  CartesianSample now;
  evaluate(s.T, s.sigma, s.sigma_dot, now);
  goal_progress0_ = now.progress;
  std::swap(goal_path_, segment);
  goal_T0_ = s.T;
  goal_active_ = true;
  holds_ &= ~static_cast<unsigned>(kHoldGoal);
  // The segment starts at rest (s' = s'' = s''' = 0 at u = 0): sigma may jump to 1 there.
  scaling_.reset(t, holds_ ? 0.0 : 1.0, s.T);
}

double TrajectoryGenerator::loop_time(double T) const noexcept {
  const double hold = path_.start_hold_s();
  if (!loop_ || T < hold) return T;
  return hold + std::fmod(T - hold, loop_period_);
}

std::uint64_t TrajectoryGenerator::loops(double t) const noexcept {
  // A goal ended the loop: the count stops where it started.
  const double T_now = scaling_.at(t).T;
  const double T = (goal_active_ ? std::min(T_now, goal_T0_) : T_now) - path_.start_hold_s();
  if (!loop_ || T < 0) return 0;
  return static_cast<std::uint64_t>(std::floor(T / loop_period_));
}

bool TrajectoryGenerator::joint_reference(double t, JointSample& out) const noexcept {
  if (spline_.empty()) return false;
  spline_.evaluate(t - path_t0_, out);
  return true;
}

}  // namespace selfmotion::trajectory
