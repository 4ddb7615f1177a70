// The trajectory's pre-flight: whether the arm can do the task it is about to publish
// (docs/PREFLIGHT.md). Needs the robot (the component's `urdf` parameter).
//
// - reach (at configure): every waypoint with its orientation, and every point along the
//   segments, against the S-R-S reach test (selfmotion/arm/reach.hpp);
// - start (on the first measured joint state): the tool's measured pose against the first
//   waypoint, within start_tolerance (position) and start_orientation_tolerance;
// - feasibility (same moment): every segment's joint motion, followed from the measured q by
//   resolved rates: dq/ds = J#(q) X' along the segment's path parameter s (X' = [dp; theta k] is
//   constant on a straight segment turning about a fixed axis), J# the pseudo-inverse weighted
//   by the velocity limits (the joint motion with the least sum of (q_dot_i / v_max_i)^2). The
//   segment's timing u = t / T, s = s(u) gives q_dot = q_u / T and q_ddot = q_uu / T^2 with q_u,
//   q_uu independent of T, sampled at kSamplesPerSegment points of u (1.5 ms apart for the paper's
//   6 s segment, the same grid whatever the duration); so the peaks scale exactly
//   and the shortest duration that keeps every joint within margin x its limits is
//       T_min = max_i max(|q_u,i|max / (m v_max,i), sqrt(|q_uu,i|max / (m a_max,i))).
//
// Everything allocates (configure time, or the one first joint state before any reference is
// published); nothing here runs in the loop.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cartesian_path.hpp"
#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/arm/reach.hpp"

namespace selfmotion::trajectory {

struct SegmentPeaks {
  arm::Vector7 q_u = arm::Vector7::Zero();   // max |dq/du| per joint [rad]
  arm::Vector7 q_uu = arm::Vector7::Zero();  // max |d2q/du2| per joint [rad]
  arm::Vector7 q_end = arm::Vector7::Zero(); // q at the segment's end
  bool finite = true;                        // false: the motion blew up (a singularity)
};

class TaskCheck {
 public:
  static constexpr int kSamplesPerSegment = 4000;

  // Throws arm::ModelError unless the model is S-R-S.
  explicit TaskCheck(std::shared_ptr<const arm::ArmModel> model);

  // Empty when every waypoint (x,y,z triples, orientations as given to CartesianPath) and every
  // point along the path's first `segments` segments is within reach, else the first that is not.
  std::string check_reach(const CartesianPath& path, std::size_t segments) const;

  // A goal (goal_plan.hpp): the pose's reach (allocation-free), and the message when it is out of
  // reach; the segment to it sampled as a waypoint's segment is.
  arm::ReachResult reach(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) const noexcept;
  std::string goal_out_of_reach(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) const;
  std::string check_goal_segment(const CartesianPath::Segment& segment) const;

  // Empty when the tool at q is within the tolerances of the path's start pose.
  std::string check_start(const CartesianPath& path, const arm::Vector7& q, double tolerance_m,
                          double tolerance_rad);

  // Empty when every one of the first `segments` segments, followed from q, keeps every joint
  // within margin x its velocity and acceleration limits; else the first segment that does not,
  // the joint, its peaks and the shortest duration that would do.
  std::string check_feasibility(const CartesianPath& path, std::size_t segments, const arm::Vector7& q,
                                double margin, const arm::Vector7& a_max);

  // The segment's T-independent peaks, followed from q (for the check and its tests).
  SegmentPeaks peaks(const CartesianPath::Segment& segment, const arm::Vector7& q);
  // The shortest duration with those peaks within margin x (v_max, a_max); joint (0-based) that binds.
  double shortest_duration(const SegmentPeaks& p, double margin, const arm::Vector7& a_max, int* joint) const;

  const arm::ArmModel& model() const { return *model_; }
  arm::Vector7 velocity_limits() const { return v_max_; }

 private:
  // The first of a segment's interior samples (200 along it) out of the arm's reach: how far
  // along it is (s in (0, 1)), where, and why; s < 0 when every sample is in reach.
  struct SegmentMiss {
    double s = -1;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    arm::ReachResult reach;
  };
  SegmentMiss first_miss(const CartesianPath::Segment& segment) const noexcept;
  arm::Vector7 rate(const arm::Vector7& q, const arm::Vector6& x_s);  // dq/ds = J# X'
  std::shared_ptr<const arm::ArmModel> model_;
  arm::SrsReach reach_;
  arm::ArmData data_;
  arm::Vector7 v_max_;
};

}  // namespace selfmotion::trajectory
