// The S-R-S structure of a 7-joint arm, found from its joint axes at q = 0 (AVOIDANCE.md §1):
// axes 1-3 meet at the shoulder S, axes 5-7 at the wrist W, and the elbow E is the point of axis
// 4 that the perpendiculars from S and W both reach (no elbow offset). S is fixed in the base,
// E in body 3, W in body 4, whatever the configuration.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace selfmotion::arm {

inline constexpr int kBodyOfS = 0;
inline constexpr int kBodyOfE = 3;
inline constexpr int kBodyOfW = 4;

// One reason an arm is not S-R-S.
struct SrsViolation {
  std::string part;  // "chain", "shoulder", "elbow" or "wrist"
  int axis_a = 0;    // joint numbers 1..7 of the pair concerned; 0 when no pair is
  int axis_b = 0;
  double distance = 0.0;  // [m] how far the pair misses (or the size of the defect)
  std::string message;    // "expected ..., got ..."
};

struct SrsReport {
  bool is_srs = false;
  double tolerance = 0.0;  // [m]
  std::vector<SrsViolation> violations;

  // Valid when is_srs. Positions in B at q = 0, and the body-fixed points the arm angle uses.
  Eigen::Vector3d p_BS = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_BE = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_BW = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_BT = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_LS = Eigen::Vector3d::Zero();  // in body kBodyOfS
  Eigen::Vector3d p_LE = Eigen::Vector3d::Zero();  // in body kBodyOfE
  Eigen::Vector3d p_LW = Eigen::Vector3d::Zero();  // in body kBodyOfW
  double d_bs = 0.0;  // [m] base origin to S
  double d_se = 0.0;  // S to E
  double d_ew = 0.0;  // E to W
  double d_wf = 0.0;  // W to the tip (the flange)

  // "not an S-R-S arm: ..." with every violation, or an empty string.
  std::string failure() const;
};

}  // namespace selfmotion::arm
