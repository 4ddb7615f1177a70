// Fixed-size types of the 7-joint path. Frames are written in names: p_BE is the elbow position
// in base frame B, X_BT the pose of the tip frame T in B, J_BT the tip Jacobian in B.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace selfmotion::arm {

inline constexpr int kDof = 7;

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Vector7 = Eigen::Matrix<double, kDof, 1>;
using RowVector7 = Eigen::Matrix<double, 1, kDof>;
using Matrix7 = Eigen::Matrix<double, kDof, kDof>;
using Matrix3x7 = Eigen::Matrix<double, 3, kDof>;
using Matrix6x7 = Eigen::Matrix<double, 6, kDof>;

}  // namespace selfmotion::arm
