// The inverse-dynamics core both arm-angle laws share (AVOIDANCE.md §6, the paper's eqs. 11,
// 24, 25): a Cartesian position-and-orientation inner loop, and the extended Jacobian [J; J_N]
// that realises a task acceleration and an arm-angle acceleration at once.
//
//   a*     = x_ddot_d + K_D (x_dot_d - J q_dot) + s (K_P e_x + K_I integral(e_x))   s: emergency ramp
//   q_ddot = (I - n_q J_N) J# (a* - h) + n_q (psi_ddot_des - h_N)      decoupling: exact
//   q_ddot = J# (a* - h) + n_q (psi_ddot_des - h_N)                    decoupling: paper (eq. 24)
//   tau    = M(q) q_ddot + C(q, q_dot) q_dot + g(q)                    (eq. 25, no contact force)
// e_x = [p_d - p; log(R_d R^T)]; J# the damped pseudo-inverse (damping grows as the
// manipulability falls below a threshold). Where the arm angle is degenerate (stretched elbow,
// wrist at the shoulder, blind self-motion) n_q is not used: the null space is damped instead.
//
// A law calls prepare() each cycle (kinematics, dynamics, arm angle, task error), reads what it
// needs from data(), then finish() with its psi_ddot_des. All of it is real-time safe.
#pragma once

#include "selfmotion/arm/arm_angle.hpp"
#include "selfmotion/arm/data.hpp"
#include "selfmotion/control/control_law.hpp"

namespace selfmotion::control {

enum class Decoupling { kExact, kPaper };

struct InnerLoopGains {
  double kp_position = 2500, kd_position = 100, ki_position = 0;           // 1/s^2, 1/s, 1/s^3
  double kp_orientation = 2500, kd_orientation = 100, ki_orientation = 0;
  double integral_limit = 0.01;  // m (or rad) of accumulated error, anti-windup
};

class ExtendedInverseDynamics {
 public:
  // Adds the parameters this core reads (gains, damping, decoupling) to a law's manifest.
  static void declare_params(ManifestBuilder& m);
  // Only the inner loop's and the pseudo-inverse's (gains, integral_limit, damping_max,
  // manipulability_min): for a law that realises its null space without the arm angle.
  static void declare_inner_loop_params(ManifestBuilder& m);

  ExtendedInverseDynamics() = default;
  Status configure(const arm::ArmModel& model, const Parameters& params);

  // Resets integrators and activates the transported arm angle at the current arm plane.
  void start(const ControlInput& in) noexcept;
  // Kinematics, dynamics, arm angle (psi, J_N, n_q, h_N) and the task error at `in`.
  void prepare(const ControlInput& in) noexcept;
  // q_ddot and tau for `psi_ddot_des`; `task_gain_scale` s in [0, 1] scales the stiffness K_P
  // and K_I (the emergency ramp; the integral is frozen while s < 1) but not the damping K_D,
  // which stays at full strength so the tool is braked while its stiffness fades
  // (docs/CONTROL_LAWS.md). Fills out.tau, out.q_ddot, out.psi, the pose errors, and mode
  // kDegenerate when the arm angle could not be used.
  void finish(const ControlInput& in, double psi_ddot_des, double task_gain_scale, ControlOutput& out) noexcept;

  const arm::ArmData& data() const { return *data_; }
  const arm::ArmModel& model() const { return *model_; }
  bool arm_angle_usable() const;
  // Arm angle relative to the one at start() (the transported reference starts at 0).
  double psi() const { return data_->arm_angle.psi; }
  double psi_dot() const { return psi_dot_; }
  double rho0() const { return rho0_; }
  const Vector6& task_error() const { return e_x_; }

 private:
  const arm::ArmModel* model_ = nullptr;
  std::unique_ptr<arm::ArmData> data_;
  arm::ArmAngleReference reference_;
  InnerLoopGains gains_;
  Decoupling decoupling_ = Decoupling::kExact;
  double damping_max_ = 0.05;          // lambda at zero manipulability
  double manipulability_min_ = 0.005;  // below this the damping grows
  double null_damping_ = 10.0;         // 1/s, for degenerate cycles
  Vector6 e_x_ = Vector6::Zero();
  Vector6 e_v_ = Vector6::Zero();
  Vector6 integral_ = Vector6::Zero();
  double psi_dot_ = 0.0;
  double rho0_ = 0.0;
};

// log(R_d R^T) as a rotation vector in B: the orientation error of R towards R_d.
Eigen::Vector3d orientation_error(const Eigen::Matrix3d& R_d, const Eigen::Matrix3d& R) noexcept;

// J# = J^T (J J^T + lambda^2 I)^-1 with lambda^2 = lambda_max^2 (1 - (w / w_min)^2) below w_min.
void damped_pseudo_inverse(const arm::Matrix6x7& J, double manipulability, double lambda_max, double w_min,
                           Eigen::Matrix<double, 7, 6>& J_pinv) noexcept;

}  // namespace selfmotion::control
