// damped_inverse_dynamics: an example control law built out of tree against an installed
// selfmotion (docs/PLUGINS.md). The paper's Cartesian inverse dynamics (Jiang et al. 2013,
// eqs. 11 and 25) with the redundancy resolved in joint space instead of by the arm angle:
//
//   a*     = x_ddot_d + K_D (x_dot_d - J q_dot) + K_P e_x + K_I integral(e_x)
//   q_ddot = J# (a* - J_dot q_dot) + (I - J# J) (-D_N q_dot - K_N (q - q_start))
//   tau    = M(q) q_ddot + C(q, q_dot) q_dot + g(q)
//
// e_x = [p_d - p; log(R_d R^T)]; J# = J^T (J J^T + lambda^2 I)^-1. The null-space term damps
// self-motion and (K_N > 0) pulls the posture back to the one at start(). No obstacle
// avoidance: in the paper's scene its elbow reaches the panel, as the baseline's does.
//
// Parameters: kp/kd/ki_position, kp/kd/ki_orientation, integral_limit, lambda, D_N, K_N.
// Real time: update() and start() allocate, lock and throw nothing; the workspace is built
// once in configure().
#pragma once

#include <memory>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/control/control_law.hpp"

namespace lab {

class DampedInverseDynamics final : public selfmotion::control::ControlLaw {
 public:
  static selfmotion::PluginManifest manifest();

  selfmotion::Status configure(const selfmotion::arm::ArmModel& model, const selfmotion::Parameters& params,
                               spdlog::logger& log) override;
  void start(const selfmotion::control::ControlInput& in, const selfmotion::control::Vector7& tau_applied) noexcept override;
  void update(const selfmotion::control::ControlInput& in, selfmotion::control::ControlOutput& out) noexcept override;

 private:
  using Vector6 = selfmotion::arm::Vector6;
  using Vector7 = selfmotion::arm::Vector7;

  const selfmotion::arm::ArmModel* model_ = nullptr;
  std::unique_ptr<selfmotion::arm::ArmData> data_;  // the real-time workspace
  Vector6 kp_ = Vector6::Zero(), kd_ = Vector6::Zero(), ki_ = Vector6::Zero();
  double integral_limit_ = 0.01;
  double lambda_ = 0.01;
  double d_null_ = 10.0, k_null_ = 0.0;

  Vector6 integral_ = Vector6::Zero();
  Vector7 q_start_ = Vector7::Zero();
  Eigen::Vector3d p_hold_B_ = Eigen::Vector3d::Zero();  // held when there is no reference
  Eigen::Matrix3d R_hold_B_ = Eigen::Matrix3d::Identity();
};

}  // namespace lab
