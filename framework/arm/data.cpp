#include "selfmotion/arm/data.hpp"

namespace selfmotion::arm {

ArmData::ArmData(const ArmModel& model) {
  if (model.dof() != kDof)
    throw ModelError("arm '" + model.name() + "': expected " + std::to_string(kDof) +
                     " joints for the 7-joint path, got " + std::to_string(model.dof()));
  X_BL.fill(Eigen::Isometry3d::Identity());
  z_B.fill(Eigen::Vector3d::Zero());
  p_BC.fill(Eigen::Vector3d::Zero());
  w_B.fill(Eigen::Vector3d::Zero());
  wdot_B.fill(Eigen::Vector3d::Zero());
  a_BLo.fill(Eigen::Vector3d::Zero());
  I_BC.fill(Eigen::Matrix3d::Zero());
}

}  // namespace selfmotion::arm
