// speed_watch: the fastest speed of each joint so far, published with every joint state, and a
// fault of the run when a joint goes faster than `limit_rad_s`.
// Ports:     joint_state (JointState) in, required; triggers the step
//            peak (JointState) out: q_dot holds each joint's peak |q_dot| so far, stamp as the input's
// Params:    limit_rad_s (0: no limit)
// Summary:   <node>.peak_joint_speed_rad_s, the fastest of all joints, written in deactivate().
// Real time: step() allocates, locks and logs nothing but the one fault message.
#pragma once

#include "selfmotion/runtime/component.hpp"

namespace lab {

class SpeedWatch final : public selfmotion::Component {
 public:
  static selfmotion::PluginManifest manifest();
  selfmotion::Status configure(selfmotion::Context& ctx) override;
  selfmotion::StepResult step(const selfmotion::StepInfo& info) override;
  selfmotion::Status deactivate() override;

 private:
  selfmotion::Context* ctx_ = nullptr;
  selfmotion::InputPort<selfmotion::msg::JointState>* in_ = nullptr;
  selfmotion::OutputPort<selfmotion::msg::JointState>* peak_out_ = nullptr;
  double limit_ = 0.0;
  bool faulted_ = false;
  selfmotion::msg::JointState peak_{};
};

}  // namespace lab
