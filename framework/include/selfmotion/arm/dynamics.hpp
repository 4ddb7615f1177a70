// Rigid-body dynamics of the 7-joint path, tau = M(q) q_ddot + C(q, q_dot) q_dot + g(q), with
// the model's gravity vector. Free functions over (const ArmModel&, ArmData&), all after
// forward_kinematics for the same q. Real-time safe: no allocation, no locks, no exceptions.
#pragma once

#include "selfmotion/arm/data.hpp"

namespace selfmotion::arm {

// data.M by the composite-rigid-body algorithm.
void mass_matrix(const ArmModel& model, ArmData& data) noexcept;

// data.tau = M q_ddot + C q_dot + g by recursive Newton-Euler.
void inverse_dynamics(const ArmModel& model, ArmData& data, const Vector7& q_dot,
                      const Vector7& q_ddot) noexcept;

// data.nle = C(q, q_dot) q_dot + g(q): inverse dynamics at q_ddot = 0.
void nonlinear_effects(const ArmModel& model, ArmData& data, const Vector7& q_dot) noexcept;

// data.g = g(q), the torques that hold the arm still against gravity.
void gravity_torques(const ArmModel& model, ArmData& data) noexcept;

}  // namespace selfmotion::arm
