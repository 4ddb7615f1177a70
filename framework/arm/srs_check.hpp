// Internal: the S-R-S check the ArmModel constructor runs.
#pragma once

#include "selfmotion/arm/model.hpp"

namespace selfmotion::arm::detail {

// From the joint axes at q = 0; p_BT is the tip position at q = 0.
SrsReport check_srs(const std::vector<JointInfo>& joints, const Eigen::Vector3d& p_BT, double tolerance);

}  // namespace selfmotion::arm::detail
