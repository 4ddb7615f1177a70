// The Cartesian task of the trajectory component: a start hold, then straight-line segments
// between waypoints, each rest-to-rest along the 7th-order polynomial (rest_to_rest.hpp), with
// the orientation turning along the geodesic from one waypoint's orientation to the next on the
// same timing: R(T) = R_a exp(s(T) theta [k]), k theta = log(R_a^T R_b).
//
// Frames: B is the robot base; p_B the tool point, quat_B = (w, x, y, z) takes tool to base,
// w_B and alpha_B are in B. Built once (allocates); evaluate() allocates nothing.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace selfmotion::trajectory {

struct CartesianSample {
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();
  Eigen::Quaterniond quat_B = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d alpha_B = Eigen::Vector3d::Zero();
  double progress = 0;  // fraction of the motion time (after the start hold) covered, 0..1
};

class CartesianPath {
 public:
  // Builds the path. waypoints: x,y,z triples (>= 2 points); durations: one per segment (> 0);
  // orientations_wxyz: one quaternion for every waypoint, or 4 values for all. Returns an empty
  // string when it is valid, else the reason naming the parameter ("expected X, got Y").
  std::string build(const std::vector<double>& waypoints, const std::vector<double>& durations,
                    const std::vector<double>& orientations_wxyz, double start_hold_s);

  // The reference at task time T, differentiated with respect to real time t for a task-time
  // rate sigma = dT/dt and sigma_dot: v = p' sigma, a = p'' sigma^2 + p' sigma_dot.
  void evaluate(double T, double sigma, double sigma_dot, CartesianSample& out) const noexcept;

  double start_hold_s() const noexcept { return start_hold_; }
  double end_time() const noexcept { return end_; }  // start hold plus every segment
  std::size_t waypoint_count() const noexcept { return segments_.size() + 1; }

 public:
  struct Segment {
    double T_begin = 0, duration = 1;
    Eigen::Vector3d p_a, dp;     // start and displacement
    Eigen::Quaterniond quat_a;   // start orientation
    Eigen::Vector3d axis_body;   // k, in the frame of quat_a
    Eigen::Vector3d axis_B;      // R_a k: constant along the segment
    double angle = 0;            // theta in [0, pi]
  };
  const std::vector<Segment>& segments() const noexcept { return segments_; }

 private:
  std::vector<Segment> segments_;
  double start_hold_ = 0, end_ = 0;
};

}  // namespace selfmotion::trajectory
