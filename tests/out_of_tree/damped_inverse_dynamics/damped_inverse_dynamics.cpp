#include "damped_inverse_dynamics.hpp"

#include <Eigen/Cholesky>

#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace lab {

using selfmotion::control::ControlInput;
using selfmotion::control::ControlOutput;
namespace arm = selfmotion::arm;

namespace {

// log(R_d R^T) as a rotation vector in B.
Eigen::Vector3d orientation_error(const Eigen::Matrix3d& R_d, const Eigen::Matrix3d& R) noexcept {
  const Eigen::AngleAxisd aa(R_d * R.transpose());
  return aa.angle() * aa.axis();
}

}  // namespace

selfmotion::PluginManifest DampedInverseDynamics::manifest() {
  selfmotion::ManifestBuilder m(SELFMOTION_PLUGIN_NAME, selfmotion::PluginKind::kControlLaw,
                                "Cartesian inverse dynamics, self-motion damped in joint space (example, out of tree)");
  m.param_double("kp_position", 2500.0, 0.0, 1e7, "1/s^2", "task stiffness, position")
      .param_double("kd_position", 100.0, 0.0, 1e5, "1/s", "task damping, position")
      .param_double("ki_position", 0.0, 0.0, 1e9, "1/s^3", "task integral gain, position")
      .param_double("kp_orientation", 2500.0, 0.0, 1e7, "1/s^2", "task stiffness, orientation")
      .param_double("kd_orientation", 100.0, 0.0, 1e5, "1/s", "task damping, orientation")
      .param_double("ki_orientation", 0.0, 0.0, 1e9, "1/s^3", "task integral gain, orientation")
      .param_double("integral_limit", 0.01, 0.0, 1.0, "m or rad", "anti-windup bound of each integrated error")
      .param_double("lambda", 0.01, 1e-6, 1.0, "", "damping of the pseudo-inverse J#")
      .param_double("D_N", 10.0, 0.0, 1e4, "1/s", "joint-space damping of the self-motion")
      .param_double("K_N", 0.0, 0.0, 1e5, "1/s^2", "pull of the self-motion back to the posture at start")
      // Its own value, shown by the tools under its name with no change to selfmotion.
      .diagnostic("null_speed", "rad/s", "|N q_dot|: the joint speed of the self-motion");
  return m.build();
}

selfmotion::Status DampedInverseDynamics::configure(const arm::ArmModel& model, const selfmotion::Parameters& p,
                                                    spdlog::logger&) {
  model_ = &model;
  data_ = std::make_unique<arm::ArmData>(model);
  kp_ << Eigen::Vector3d::Constant(p.get_double("kp_position")), Eigen::Vector3d::Constant(p.get_double("kp_orientation"));
  kd_ << Eigen::Vector3d::Constant(p.get_double("kd_position")), Eigen::Vector3d::Constant(p.get_double("kd_orientation"));
  ki_ << Eigen::Vector3d::Constant(p.get_double("ki_position")), Eigen::Vector3d::Constant(p.get_double("ki_orientation"));
  integral_limit_ = p.get_double("integral_limit");
  lambda_ = p.get_double("lambda");
  d_null_ = p.get_double("D_N");
  k_null_ = p.get_double("K_N");
  if (ki_.squaredNorm() > 0 && integral_limit_ == 0) {
    return selfmotion::Status::Error("parameter 'integral_limit': expected > 0 with an integral gain, got 0");
  }
  return selfmotion::Status::Ok();
}

void DampedInverseDynamics::start(const ControlInput& in, const Vector7&) noexcept {
  integral_.setZero();
  q_start_ = in.q;
  arm::forward_kinematics(*model_, *data_, in.q);
  p_hold_B_ = data_->X_BT.translation();
  R_hold_B_ = data_->X_BT.linear();
}

void DampedInverseDynamics::update(const ControlInput& in, ControlOutput& out) noexcept {
  arm::ArmData& d = *data_;
  arm::forward_kinematics(*model_, d, in.q);
  arm::tip_jacobian(*model_, d);
  arm::tip_bias_acceleration(*model_, d, in.q_dot);
  arm::mass_matrix(*model_, d);
  arm::nonlinear_effects(*model_, d, in.q_dot);

  const bool track = in.has_reference;
  Vector6 e;
  e.head<3>() = (track ? in.p_ref_B : p_hold_B_) - d.X_BT.translation();
  e.tail<3>() = orientation_error(track ? in.R_ref_B : R_hold_B_, d.X_BT.linear());
  const Vector6 e_v = (track ? in.v_ref : Vector6::Zero()) - d.J_BT * in.q_dot;
  integral_ = (integral_ + e * in.dt).cwiseMax(-integral_limit_).cwiseMin(integral_limit_);
  const Vector6 a_task = (track ? in.a_ref : Vector6::Zero()) + kd_.cwiseProduct(e_v) + kp_.cwiseProduct(e) +
                         ki_.cwiseProduct(integral_);

  // J# = J^T (J J^T + lambda^2 I)^-1: bounded near singularities.
  Eigen::Matrix<double, 6, 6> JJt = d.J_BT * d.J_BT.transpose();
  JJt.diagonal().array() += lambda_ * lambda_;
  const Eigen::Matrix<double, 7, 6> J_pinv = d.J_BT.transpose() * JJt.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  const arm::Matrix7 N = arm::Matrix7::Identity() - J_pinv * d.J_BT;

  const Vector7 q_ddot_null = -d_null_ * in.q_dot - k_null_ * (in.q - q_start_);
  out.q_ddot = J_pinv * (a_task - d.tip_bias) + N * q_ddot_null;
  out.tau = d.M * out.q_ddot + d.nle;
  out.mode = selfmotion::control::Mode::kNormal;
  out.request_hold = false;
  out.ee_position_error = e.head<3>().norm();
  out.ee_orientation_error = e.tail<3>().norm();
  out.d_min = in.has_distance ? in.d_min : 0.0;
  out.repulsion = 0.0;
  out.diagnostics[0] = (N * in.q_dot).norm();
}

}  // namespace lab
