// joint_trajectory: computed torque in joint space, to follow planned joint paths:
//   tau = M(q) (q_ddot_ref + K_D (q_dot_ref - q_dot) + K_P (q_ref - q)) + C(q, q_dot) q_dot + g(q)
// Without a joint reference it holds the configuration it started from (bumpless).
#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/control/control_law.hpp"
#include "selfmotion/control/extended_inverse_dynamics.hpp"

namespace selfmotion::plugins {

class JointTrajectory final : public control::ControlLaw {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("joint_trajectory", PluginKind::kControlLaw,
                           "computed-torque tracking of a joint path (fallback plans)")
        .param_double("kp", 400.0, 0.0, 1e7, "1/s^2", "joint stiffness K_P")
        .param_double("kd", 40.0, 0.0, 1e5, "1/s", "joint damping K_D")
        .build();
  }

  Status configure(const arm::ArmModel& model, const Parameters& p, spdlog::logger&) override {
    model_ = &model;
    data_ = std::make_unique<arm::ArmData>(model);
    kp_ = p.get_double("kp");
    kd_ = p.get_double("kd");
    return Status::Ok();
  }

  void start(const control::ControlInput& in, const control::Vector7&) noexcept override { q_hold_ = in.q; }

  void update(const control::ControlInput& in, control::ControlOutput& out) noexcept override {
    auto& d = *data_;
    arm::forward_kinematics(*model_, d, in.q);
    arm::mass_matrix(*model_, d);
    arm::nonlinear_effects(*model_, d, in.q_dot);
    const control::Vector7 q_ref = in.has_joint_reference ? in.q_ref : q_hold_;
    const control::Vector7 qd_ref = in.has_joint_reference ? in.q_dot_ref : control::Vector7::Zero();
    const control::Vector7 qdd_ref = in.has_joint_reference ? in.q_ddot_ref : control::Vector7::Zero();
    out.q_ddot = qdd_ref + kd_ * (qd_ref - in.q_dot) + kp_ * (q_ref - in.q);
    out.tau.noalias() = d.M * out.q_ddot;
    out.tau += d.nle;
    out.mode = control::Mode::kNormal;
    out.d_min = in.has_distance ? in.d_min : 0.0;
    if (in.has_reference) {
      out.ee_position_error = (in.p_ref_B - d.X_BT.translation()).norm();
      out.ee_orientation_error = control::orientation_error(in.R_ref_B, d.X_BT.rotation()).norm();
    }
  }

 private:
  const arm::ArmModel* model_ = nullptr;
  std::unique_ptr<arm::ArmData> data_;
  double kp_ = 400.0, kd_ = 40.0;
  control::Vector7 q_hold_ = control::Vector7::Zero();
};

}  // namespace selfmotion::plugins

SELFMOTION_CONTROL_LAW(selfmotion::plugins::JointTrajectory);
