// Where an S-R-S arm's tool can go: the exact reach test of a pose (AVOIDANCE.md §1).
//
// The wrist centre W is fixed in the tip's body, so a tool pose (p_BT, R_BT) fixes it:
// W = p_BT + R_BT p_TW. The distance |W - S| from the shoulder depends on the elbow joint q4
// alone (S and W are fixed in the bodies on either side of axis 4), and |W - S|^2 is
// a + b cos q4 + c sin q4, so the distances the arm can span are one interval [sw_min, sw_max]:
// the extremes of that sinusoid over q4's limits. With the shoulder and the wrist free, that
// interval is the whole answer: a pose is reachable iff |W - S| lies in it. The limits of joints
// 1-3 and 5-7 are not part of the test: a pose it passes may still need one of them outside its
// range (a pose it refuses is unreachable whatever they are).
//
// make_srs_reach runs at configuration time (allocates, throws ModelError unless S-R-S);
// srs_reach is allocation-free and noexcept.
#pragma once

#include <Eigen/Core>

#include "selfmotion/arm/model.hpp"

namespace selfmotion::arm {

struct SrsReach {
  Eigen::Vector3d p_BS = Eigen::Vector3d::Zero();  // shoulder, fixed in B
  Eigen::Vector3d p_TW = Eigen::Vector3d::Zero();  // wrist centre in the tip frame T
  double sw_min = 0.0;  // [m] the shoulder-wrist distances q4's limits allow
  double sw_max = 0.0;
};

struct ReachResult {
  bool reachable = false;
  Eigen::Vector3d p_BW = Eigen::Vector3d::Zero();  // the wrist centre the pose needs
  double sw = 0.0;       // [m] |W - S|
  double outside = 0.0;  // [m] how far |W - S| is out of [sw_min, sw_max]: 0 when reachable,
                         // > 0 beyond sw_max (too far), < 0 below sw_min (too close)
};

SrsReach make_srs_reach(const ArmModel& model);

// `tolerance` [m]: how far outside the interval still counts as reachable (rounding).
ReachResult srs_reach(const SrsReach& reach, const Eigen::Vector3d& p_BT, const Eigen::Matrix3d& R_BT,
                      double tolerance = 1e-9) noexcept;

}  // namespace selfmotion::arm
