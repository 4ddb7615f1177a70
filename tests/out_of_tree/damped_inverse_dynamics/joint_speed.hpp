// joint_speed: an example component built out of tree (docs/PLUGINS.md): the fastest joint
// speed a run saw, into the run's summary as `<node>.peak_joint_speed_rad_s`.
//
// Ports:     joint_state (JointState) in, required; triggers the step
// Params:    joint (-1: the fastest of all joints, else its index 0-6)
// Trigger:   `trigger: [joint_state]`; dispatch thread or inline
// Real time: step() allocates, locks and logs nothing; the summary is written in deactivate().
#pragma once

#include "selfmotion/runtime/component.hpp"

namespace lab {

class JointSpeed final : public selfmotion::Component {
 public:
  static selfmotion::PluginManifest manifest();

  selfmotion::Status configure(selfmotion::Context& ctx) override;
  selfmotion::StepResult step(const selfmotion::StepInfo& info) override;
  selfmotion::Status deactivate() override;

 private:
  selfmotion::Context* ctx_ = nullptr;
  selfmotion::InputPort<selfmotion::msg::JointState>* joint_state_in_ = nullptr;
  int joint_ = -1;
  double peak_ = 0.0;
};

}  // namespace lab
