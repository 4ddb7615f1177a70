// The behaviour of the trajectory component without its ports: the Cartesian task under time
// scaling, the hold sources that stop it, and the joint path that may preempt it.
//
// Time t is in seconds since the task started (start()). Holding ramps the task-time rate sigma
// to 0 over hold_ramp_s, resuming ramps it back to 1; the task holds while any source asks
// (an operator request, the controller's status, a joint path being followed). With loop, the
// task never ends: after the last waypoint and loop_hold_s at rest it runs the waypoints back to
// the first, holds loop_hold_s again, and repeats (a soak's workload). configure() allocates;
// everything after it is allocation-free and noexcept.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cartesian_path.hpp"
#include "joint_path_spline.hpp"
#include "rest_to_rest.hpp"

namespace selfmotion::trajectory {

// The values of msgs::kPhase* (checked against the IDL in the component).
enum class Phase : std::uint8_t { kMoving = 0, kHolding = 1, kDone = 2 };

// kHoldFallback: the controller asked for a fallback plan; held until a joint path arrives.
// kHoldGoal: a goal received at run time waits for the reference to come to rest (and is
// checked there); while it asks, the phase is never kDone (the old end is no longer the goal).
enum HoldSource : unsigned {
  kHoldRequest = 1u, kHoldStatus = 2u, kHoldJointPath = 4u, kHoldFallback = 8u, kHoldGoal = 16u
};

struct TrajectoryConfig {
  std::vector<double> waypoints;         // x,y,z triples, m
  std::vector<double> durations;         // s, one per segment
  std::vector<double> orientation_wxyz;  // 4 values, or 4 per waypoint
  double start_hold_s = 0;
  double hold_ramp_s = 0.5;
  double emergency_hold_ramp_s = 0.05;  // a hold asked for by an emergency status stops this quickly
  bool path_finishes_task = false;  // a joint path that ends also ends the Cartesian task
  bool loop = false;                // forth, hold, back, hold, forever
  double loop_hold_s = 2.0;         // rest at each end of a loop, s
};

class TrajectoryGenerator {
 public:
  // Empty string when the configuration is valid, else the reason naming the parameter.
  std::string configure(const TrajectoryConfig& config);

  // The task starts (task time 0) at real time t, moving unless a hold is already asked for.
  void start(double t) noexcept;
  // A hold source asks for a hold (on) or withdraws it, at real time t.
  void set_hold(HoldSource source, bool on, double t) noexcept;
  bool holding() const noexcept { return holds_ != 0; }
  unsigned hold_sources() const noexcept { return holds_; }

  // Starts following a joint path at real time t (the Cartesian task holds until it ends).
  template <class Get>
  PathError start_joint_path(double t, std::uint32_t n, Get&& get) noexcept {
    const PathError e = spline_.load(n, get);
    if (e != PathError::kOk) return e;
    path_t0_ = t;
    path_active_ = true;
    set_hold(kHoldJointPath, true, t);
    set_hold(kHoldFallback, false, t);
    return e;
  }
  bool joint_path_active() const noexcept { return path_active_; }
  bool has_joint_path() const noexcept { return !spline_.empty(); }

  // Goals received at run time (docs/components/trajectory.md, "Goals"). hold_for_goal asks the
  // task to come to rest: at once when the reference is at rest at t (the path's derivatives
  // vanish there, so sigma may drop to 0 without a jump), else along a hold ramp. at_rest_for_goal
  // is true once sigma is 0 and stays 0. start_goal (at rest) replaces the rest of the task by
  // `segment` (a one-segment path from the reference's pose at rest, start hold 0): its task
  // time starts at the current T, sigma goes to 1 at once (the segment starts at rest) unless
  // another source holds; progress runs from its value at rest to 1 over the segment. The path
  // is swapped in (no allocation); the previous goal path comes back in `segment`.
  // release_goal_hold: the goal was refused; the task goes on (a resume ramp) if nothing else holds.
  void hold_for_goal(double t) noexcept;
  bool at_rest_for_goal(double t) const noexcept;
  void start_goal(double t, CartesianPath& segment) noexcept;
  void release_goal_hold(double t) noexcept { set_hold(kHoldGoal, false, t); }
  bool goal_active() const noexcept { return goal_active_; }
  // The reference at real time t without ending a joint path (the pose a goal starts from).
  void sample(double t, CartesianSample& out) const noexcept;

  // The Cartesian reference at real time t; ends a finished joint path first (and, with
  // path_finishes_task, the task: its time jumps to the end, the reference to the last waypoint).
  void update(double t, CartesianSample& out, Phase& phase) noexcept;
  // The joint reference of the current (or last) joint path at real time t; false when none.
  bool joint_reference(double t, JointSample& out) const noexcept;

  // Loops completed at real time t (a loop is forth, hold, back, hold); 0 without loop.
  std::uint64_t loops(double t) const noexcept;

  const CartesianPath& path() const noexcept { return path_; }
  const CartesianPath& goal_path() const noexcept { return goal_path_; }  // the last goal's (valid once goal_active())
  TimeScaling::State scaling(double t) const noexcept { return scaling_.at(t); }

 private:
  CartesianPath path_;
  TimeScaling scaling_;
  double emergency_hold_ramp_s_ = 0.05;
  JointPathSpline spline_;
  unsigned holds_ = 0;
  bool path_active_ = false, path_finishes_task_ = false, loop_ = false;
  double path_t0_ = 0;
  // With loop: the path is forth, hold, back, hold; T past the start hold wraps by its period.
  double loop_period_ = 0, forth_s_ = 0, loop_hold_s_ = 0;
  double loop_time(double T) const noexcept;
  // With a goal: its one-segment path from task time goal_T0_ on, progress from goal_progress0_.
  CartesianPath goal_path_;
  bool goal_active_ = false;
  double goal_T0_ = 0, goal_progress0_ = 0;
  double end_time() const noexcept { return goal_active_ ? goal_T0_ + goal_path_.end_time() : path_.end_time(); }
  void evaluate(double T, double sigma, double sigma_dot, CartesianSample& out) const noexcept;
};

}  // namespace selfmotion::trajectory
