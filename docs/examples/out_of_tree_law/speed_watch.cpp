#include "speed_watch.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace lab {

selfmotion::PluginManifest SpeedWatch::manifest() {
  return selfmotion::ManifestBuilder(SELFMOTION_PLUGIN_NAME, selfmotion::PluginKind::kComponent,
                                     "the fastest joint speeds of a run; a fault beyond a limit")
      .input<selfmotion::msg::JointState>("joint_state", "measured joint state; triggers the step")
      .output<selfmotion::msg::JointState>("peak", "q_dot: each joint's peak speed so far (rad/s)")
      .param_double("limit_rad_s", 0.0, 0.0, 100.0, "rad/s", "a faster joint faults the run (0: no limit)")
      .build();
}

selfmotion::Status SpeedWatch::configure(selfmotion::Context& ctx) {
  ctx_ = &ctx;
  in_ = ctx.input<selfmotion::msg::JointState>("joint_state");
  peak_out_ = ctx.output<selfmotion::msg::JointState>("peak");
  limit_ = ctx.params().get_double("limit_rad_s");
  return selfmotion::Status::Ok();
}

selfmotion::StepResult SpeedWatch::step(const selfmotion::StepInfo&) {
  selfmotion::msg::JointState s;
  in_->take_each(s, [this](const selfmotion::msg::JointState& sample) {
    for (int i = 0; i < selfmotion::msg::kJoints; ++i) {
      const double v = std::abs(sample.q_dot[i]);
      peak_.q_dot[i] = std::max(peak_.q_dot[i], v);
      if (limit_ > 0 && v > limit_ && !faulted_) {
        faulted_ = true;
        ctx_->fault("joint " + std::to_string(i + 1) + " at " + std::to_string(v) + " rad/s, beyond limit_rad_s");
      }
    }
    peak_.stamp = sample.stamp;
    peak_out_->write(peak_);
  });
  return selfmotion::StepResult::kOk;
}

selfmotion::Status SpeedWatch::deactivate() {
  double fastest = 0.0;
  for (int i = 0; i < selfmotion::msg::kJoints; ++i) fastest = std::max(fastest, peak_.q_dot[i]);
  ctx_->report(ctx_->node_name() + ".peak_joint_speed_rad_s", fastest);
  return selfmotion::Status::Ok();
}

}  // namespace lab
