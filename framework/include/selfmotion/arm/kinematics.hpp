// Kinematics of the 7-joint path: free functions over (const ArmModel&, ArmData&).
//
// Jacobian convention (the "hybrid" one of KDL): J_BT q_dot = [v_T; w], v_T the velocity of the
// tip point T and w the tip's angular velocity, both in base frame B. J_dot q_dot is the same
// pair's rate at q_ddot = 0: [a_T; w_dot] with a_T the classical acceleration of the point T.
//
// Real-time safe: no allocation, no locks, no exceptions. Each function states what must have
// run before it for the same q; body indices follow ArmModel (0 base, k moved by joint k).
#pragma once

#include "selfmotion/arm/data.hpp"

namespace selfmotion::arm {

// X_BL, z_B, p_BC and X_BT at q.
void forward_kinematics(const ArmModel& model, ArmData& data, const Vector7& q) noexcept;

// data.J_BT. After forward_kinematics.
void tip_jacobian(const ArmModel& model, ArmData& data) noexcept;

// J_pP (3x7): the velocity of the point P, rigidly attached to `body` and currently at p_BP, is
// J_pP q_dot. Columns of joints that do not move the body are zero. After forward_kinematics.
void point_jacobian(const ArmModel& model, const ArmData& data, int body,
                    const Eigen::Vector3d& p_BP, Matrix3x7& J_pP) noexcept;

// data.tip_bias = J_dot q_dot, and the per-body velocity terms. After forward_kinematics.
void tip_bias_acceleration(const ArmModel& model, ArmData& data, const Vector7& q_dot) noexcept;

// The acceleration of the point P (attached to `body`, at p_BP) at q_ddot = 0: J_pP_dot q_dot.
// After tip_bias_acceleration.
Eigen::Vector3d point_bias_acceleration(const ArmData& data, int body,
                                        const Eigen::Vector3d& p_BP) noexcept;

}  // namespace selfmotion::arm
