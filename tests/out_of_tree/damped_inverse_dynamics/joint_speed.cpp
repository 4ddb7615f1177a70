#include "joint_speed.hpp"

#include <algorithm>
#include <cmath>

namespace lab {

selfmotion::PluginManifest JointSpeed::manifest() {
  return selfmotion::ManifestBuilder(SELFMOTION_PLUGIN_NAME, selfmotion::PluginKind::kComponent,
                                     "the fastest joint speed of a run, into its summary (example, out of tree)")
      .input<selfmotion::msg::JointState>("joint_state", "measured joint state; triggers the step")
      .param_int("joint", -1, -1, selfmotion::msg::kJoints - 1, "joint index, or -1 for the fastest of all")
      .build();
}

selfmotion::Status JointSpeed::configure(selfmotion::Context& ctx) {
  ctx_ = &ctx;
  joint_state_in_ = ctx.input<selfmotion::msg::JointState>("joint_state");
  joint_ = static_cast<int>(ctx.params().get_int("joint"));
  return selfmotion::Status::Ok();
}

selfmotion::StepResult JointSpeed::step(const selfmotion::StepInfo&) {
  selfmotion::msg::JointState s;
  joint_state_in_->take_each(s, [this](const selfmotion::msg::JointState& sample) {
    for (int i = 0; i < selfmotion::msg::kJoints; ++i) {
      if (joint_ < 0 || i == joint_) peak_ = std::max(peak_, std::abs(sample.q_dot[i]));
    }
  });
  return selfmotion::StepResult::kOk;
}

selfmotion::Status JointSpeed::deactivate() {
  ctx_->report(ctx_->node_name() + ".peak_joint_speed_rad_s", peak_);
  return selfmotion::Status::Ok();
}

}  // namespace lab
