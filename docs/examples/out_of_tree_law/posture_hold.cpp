#include "posture_hold.hpp"

#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace lab {

selfmotion::PluginManifest PostureHold::manifest() {
  selfmotion::ManifestBuilder m(SELFMOTION_PLUGIN_NAME, selfmotion::PluginKind::kControlLaw,
                                "holds the posture it starts from");
  m.param_double("kp", 100.0, 0.0, 1e5, "1/s^2", "joint stiffness")
      .param_double("kd", 20.0, 0.0, 1e4, "1/s", "joint damping")
      .diagnostic("posture_error", "rad", "the largest joint's distance from the held posture");
  return m.build();
}

selfmotion::Status PostureHold::configure(const selfmotion::arm::ArmModel& model, const selfmotion::Parameters& p,
                                          spdlog::logger&) {
  model_ = &model;
  data_ = std::make_unique<selfmotion::arm::ArmData>(model);  // allocate here, never in update()
  kp_ = p.get_double("kp");
  kd_ = p.get_double("kd");
  if (kp_ > 0 && kd_ == 0) return selfmotion::Status::Error("parameter 'kd': expected > 0 with kp > 0, got 0");
  return selfmotion::Status::Ok();
}

void PostureHold::start(const selfmotion::control::ControlInput& in, const selfmotion::control::Vector7&) noexcept {
  q_hold_ = in.q;
}

void PostureHold::update(const selfmotion::control::ControlInput& in, selfmotion::control::ControlOutput& out) noexcept {
  namespace arm = selfmotion::arm;
  arm::forward_kinematics(*model_, *data_, in.q);
  arm::mass_matrix(*model_, *data_);
  arm::nonlinear_effects(*model_, *data_, in.q_dot);
  out.q_ddot = kp_ * (q_hold_ - in.q) - kd_ * in.q_dot;
  out.tau = data_->M * out.q_ddot + data_->nle;
  out.mode = selfmotion::control::Mode::kNormal;
  out.diagnostics[0] = (q_hold_ - in.q).cwiseAbs().maxCoeff();  // the manifest's first diagnostic
}

}  // namespace lab
