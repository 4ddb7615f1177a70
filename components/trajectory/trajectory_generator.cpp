#include "trajectory_generator.hpp"

#include <cmath>

namespace selfmotion::trajectory {

std::string TrajectoryGenerator::configure(const TrajectoryConfig& c) {
  if (!(c.hold_ramp_s > 0) || !std::isfinite(c.hold_ramp_s)) {
    return "hold_ramp_s: expected a duration > 0 s, got " + std::to_string(c.hold_ramp_s);
  }
  if (std::string e = path_.build(c.waypoints, c.durations, c.orientation_wxyz, c.start_hold_s); !e.empty()) return e;
  scaling_ = TimeScaling(c.hold_ramp_s);
  holds_ = 0;
  path_active_ = false;
  path_finishes_task_ = c.path_finishes_task;
  return {};
}

void TrajectoryGenerator::start(double t) noexcept { scaling_.reset(t, holds_ ? 0.0 : 1.0); }

void TrajectoryGenerator::set_hold(HoldSource source, bool on, double t) noexcept {
  holds_ = on ? (holds_ | source) : (holds_ & ~static_cast<unsigned>(source));
  scaling_.set_target(t, holds_ ? 0.0 : 1.0);
}

void TrajectoryGenerator::update(double t, CartesianSample& out, Phase& phase) noexcept {
  if (path_active_ && t - path_t0_ >= spline_.end_time()) {
    path_active_ = false;
    set_hold(kHoldJointPath, false, t);
    if (path_finishes_task_) scaling_.reset(t, holds_ ? 0.0 : 1.0, path_.end_time());
  }
  const TimeScaling::State s = scaling_.at(t);
  path_.evaluate(s.T, s.sigma, s.sigma_dot, out);
  if (s.T >= path_.end_time()) phase = Phase::kDone;
  else if (holds_ != 0 || s.T < path_.start_hold_s()) phase = Phase::kHolding;
  else phase = Phase::kMoving;
}

bool TrajectoryGenerator::joint_reference(double t, JointSample& out) const noexcept {
  if (spline_.empty()) return false;
  spline_.evaluate(t - path_t0_, out);
  return true;
}

}  // namespace selfmotion::trajectory
