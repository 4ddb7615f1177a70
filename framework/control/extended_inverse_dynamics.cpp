#include "selfmotion/control/extended_inverse_dynamics.hpp"

#include <cmath>

#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace selfmotion::control {

void ExtendedInverseDynamics::declare_inner_loop_params(ManifestBuilder& m) {
  m.param_double("kp_position", 2500.0, 0.0, 1e7, "1/s^2", "inner-loop position stiffness K_P")
      .param_double("kd_position", 100.0, 0.0, 1e5, "1/s", "inner-loop position damping K_D")
      .param_double("ki_position", 0.0, 0.0, 1e9, "1/s^3", "inner-loop position integral gain K_I")
      .param_double("kp_orientation", 2500.0, 0.0, 1e7, "1/s^2", "inner-loop orientation stiffness")
      .param_double("kd_orientation", 100.0, 0.0, 1e5, "1/s", "inner-loop orientation damping")
      .param_double("ki_orientation", 0.0, 0.0, 1e9, "1/s^3", "inner-loop orientation integral gain")
      .param_double("integral_limit", 0.01, 0.0, 1.0, "m", "anti-windup bound of the integrated pose error")
      .param_double("damping_max", 0.05, 0.0, 1.0, "", "damped pseudo-inverse: lambda at zero manipulability")
      .param_double("manipulability_min", 0.005, 0.0, 1.0, "", "damping starts below this sqrt(det(J J^T))");
}

void ExtendedInverseDynamics::declare_params(ManifestBuilder& m) {
  declare_inner_loop_params(m);
  m.param_string("decoupling", std::string("exact"), {"exact", "paper"},
                 "exact: (I - n_q J_N) J# keeps the task out of the arm angle; paper: eq. 24 as printed")
      .param_double("null_damping", 10.0, 0.0, 1e4, "1/s", "null-space joint damping when the arm angle is degenerate");
}

Status ExtendedInverseDynamics::configure(const arm::ArmModel& model, const Parameters& p) {
  try {
    arm::require_srs(model);
    reference_ = arm::make_arm_angle_reference(model);
  } catch (const arm::ModelError& e) {
    return Status::Error(e.what());
  }
  model_ = &model;
  data_ = std::make_unique<arm::ArmData>(model);
  gains_.kp_position = p.get_double("kp_position");
  gains_.kd_position = p.get_double("kd_position");
  gains_.ki_position = p.get_double("ki_position");
  gains_.kp_orientation = p.get_double("kp_orientation");
  gains_.kd_orientation = p.get_double("kd_orientation");
  gains_.ki_orientation = p.get_double("ki_orientation");
  gains_.integral_limit = p.get_double("integral_limit");
  decoupling_ = p.get_string("decoupling") == "paper" ? Decoupling::kPaper : Decoupling::kExact;
  damping_max_ = p.get_double("damping_max");
  manipulability_min_ = p.get_double("manipulability_min");
  null_damping_ = p.get_double("null_damping");
  return Status::Ok();
}

Eigen::Vector3d orientation_error(const Eigen::Matrix3d& R_d, const Eigen::Matrix3d& R) noexcept {
  const Eigen::AngleAxisd aa(R_d * R.transpose());
  return aa.angle() * aa.axis();
}

void damped_pseudo_inverse(const arm::Matrix6x7& J, double manipulability, double lambda_max, double w_min,
                           Eigen::Matrix<double, 7, 6>& J_pinv) noexcept {
  double lambda2 = 0.0;
  if (manipulability < w_min && w_min > 0) {
    const double r = manipulability / w_min;
    lambda2 = lambda_max * lambda_max * (1.0 - r * r);
  }
  Eigen::Matrix<double, 6, 6> A = J * J.transpose();
  A.diagonal().array() += lambda2;
  J_pinv.noalias() = J.transpose() * A.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
}

void ExtendedInverseDynamics::start(const ControlInput& in) noexcept {
  integral_.setZero();
  arm::forward_kinematics(*model_, *data_, in.q);
  reference_.active = false;  // the next update activates it at the current arm plane
  arm::tip_jacobian(*model_, *data_);
  arm::update_arm_angle(*model_, *data_, reference_);
  rho0_ = data_->arm_angle.rho;
}

bool ExtendedInverseDynamics::arm_angle_usable() const {
  using namespace arm;
  const unsigned bad = kElbowStretched | kWristAtShoulder | kSelfMotionBlind | kNotActivated | kReferenceParallel;
  return (data_->arm_angle.status & bad) == 0;
}

void ExtendedInverseDynamics::prepare(const ControlInput& in) noexcept {
  auto& d = *data_;
  arm::forward_kinematics(*model_, d, in.q);
  arm::tip_jacobian(*model_, d);
  arm::tip_bias_acceleration(*model_, d, in.q_dot);
  arm::mass_matrix(*model_, d);
  arm::nonlinear_effects(*model_, d, in.q_dot);
  arm::update_arm_angle(*model_, d, reference_);
  arm::arm_angle_bias(*model_, d, reference_, in.q_dot);
  if (rho0_ <= 0.0) rho0_ = d.arm_angle.rho;
  psi_dot_ = d.arm_angle.J_N.dot(in.q_dot);

  const Eigen::Vector3d p = d.X_BT.translation();
  const Eigen::Matrix3d R = d.X_BT.rotation();
  const Eigen::Vector3d p_ref = in.has_reference ? in.p_ref_B : p;
  const Eigen::Matrix3d R_ref = in.has_reference ? in.R_ref_B : R;
  e_x_.head<3>() = p_ref - p;
  e_x_.tail<3>() = orientation_error(R_ref, R);
  const Vector6 v_ref = in.has_reference ? in.v_ref : Vector6::Zero();
  e_v_ = v_ref - d.J_BT * in.q_dot;
}

void ExtendedInverseDynamics::finish(const ControlInput& in, double psi_ddot_des, double scale,
                                     ControlOutput& out) noexcept {
  auto& d = *data_;
  const auto& g = gains_;
  // Integrate the pose error only while the task gains are fully on (not during emergency).
  if (scale >= 1.0 && (g.ki_position > 0 || g.ki_orientation > 0)) {
    integral_ += e_x_ * in.dt;
    integral_ = integral_.cwiseMax(-g.integral_limit).cwiseMin(g.integral_limit);
  }
  Vector6 a_star = in.has_reference ? in.a_ref : Vector6::Zero();
  a_star.head<3>() += scale * (g.kd_position * e_v_.head<3>() + g.kp_position * e_x_.head<3>() +
                               g.ki_position * integral_.head<3>());
  a_star.tail<3>() += scale * (g.kd_orientation * e_v_.tail<3>() + g.kp_orientation * e_x_.tail<3>() +
                               g.ki_orientation * integral_.tail<3>());
  if (scale < 1.0) {
    // With the stiffness ramped down, keep the tool from drifting: damp its velocity fully.
    a_star.head<3>() += (1.0 - scale) * g.kd_position * e_v_.head<3>();
    a_star.tail<3>() += (1.0 - scale) * g.kd_orientation * e_v_.tail<3>();
  }

  Eigen::Matrix<double, 7, 6> J_pinv;
  damped_pseudo_inverse(d.J_BT, d.arm_angle.manipulability, damping_max_, manipulability_min_, J_pinv);
  const Vector7 q_ddot_task = J_pinv * (a_star - d.tip_bias);
  const auto& aa = d.arm_angle;
  out.mode = Mode::kNormal;
  if (arm_angle_usable()) {
    if (decoupling_ == Decoupling::kExact) {
      out.q_ddot = q_ddot_task - aa.n_q * aa.J_N.dot(q_ddot_task) + aa.n_q * (psi_ddot_des - aa.h_N);
    } else {
      out.q_ddot = q_ddot_task + aa.n_q * (psi_ddot_des - aa.h_N);
    }
  } else {
    // No usable arm angle: damp whatever the task leaves free.
    const Vector7 damping = -null_damping_ * in.q_dot;
    out.q_ddot = q_ddot_task + damping - J_pinv * (d.J_BT * damping);
    out.mode = Mode::kDegenerate;
  }
  out.tau.noalias() = d.M * out.q_ddot;
  out.tau += d.nle;
  out.ee_position_error = e_x_.head<3>().norm();
  out.ee_orientation_error = e_x_.tail<3>().norm();
}

}  // namespace selfmotion::control
