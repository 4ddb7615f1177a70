// A joint path followed by cubic Hermite interpolation between timed waypoints (q, q_dot at
// time_from_start), for the planned fallback paths the trajectory component passes on.
//
// Before the first waypoint's time the reference waits at it; from the last one's time on it holds
// the last q at rest (a path should end at rest: its last q_dot is not used). Storage is fixed (kMaxPathWaypoints): load() and evaluate() allocate nothing.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace selfmotion::trajectory {

inline constexpr int kPathJoints = 7;
inline constexpr std::uint32_t kMaxPathWaypoints = 512;

using JointVector = Eigen::Matrix<double, kPathJoints, 1>;

struct JointWaypoint {
  double time_from_start = 0;  // s
  JointVector q = JointVector::Zero();
  JointVector q_dot = JointVector::Zero();
};

struct JointSample {
  JointVector q = JointVector::Zero();
  JointVector q_dot = JointVector::Zero();
  JointVector q_ddot = JointVector::Zero();
  bool done = false;  // past the last waypoint
};

enum class PathError { kOk, kTooFew, kTooMany, kNotIncreasing, kNegativeTime, kNotFinite };
const char* to_string(PathError e) noexcept;

class JointPathSpline {
 public:
  // Replaces the path with `n` waypoints read by `get(i, JointWaypoint&)`. Needs >= 2 waypoints,
  // at most kMaxPathWaypoints, time_from_start >= 0 and strictly increasing, finite values. On an
  // error the previous path is kept.
  template <class Get>
  PathError load(std::uint32_t n, Get&& get) noexcept {
    if (n < 2) return PathError::kTooFew;
    if (n > kMaxPathWaypoints) return PathError::kTooMany;
    for (std::uint32_t i = 0; i < n; ++i) get(i, staging_[i]);
    if (const PathError e = check(n); e != PathError::kOk) return e;
    waypoints_.swap(staging_);
    n_ = n;
    return PathError::kOk;
  }

  // The reference at path time t (s since the path started).
  void evaluate(double t, JointSample& out) const noexcept;

  bool empty() const noexcept { return n_ == 0; }
  std::uint32_t size() const noexcept { return n_; }
  double end_time() const noexcept { return n_ ? waypoints_[n_ - 1].time_from_start : 0.0; }
  const JointWaypoint& waypoint(std::uint32_t i) const noexcept { return waypoints_[i]; }

 private:
  PathError check(std::uint32_t n) const noexcept;
  std::array<JointWaypoint, kMaxPathWaypoints> waypoints_{}, staging_{};
  std::uint32_t n_ = 0;
};

}  // namespace selfmotion::trajectory
