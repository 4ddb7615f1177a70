// posture_hold: holds the posture it starts from, a joint-space PD law with gravity
// compensation. Params: kp (1/s^2), kd (1/s).
#pragma once

#include <memory>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/control/control_law.hpp"

namespace lab {

class PostureHold final : public selfmotion::control::ControlLaw {
 public:
  static selfmotion::PluginManifest manifest();
  selfmotion::Status configure(const selfmotion::arm::ArmModel& model, const selfmotion::Parameters& params,
                               spdlog::logger& log) override;
  void start(const selfmotion::control::ControlInput& in, const selfmotion::control::Vector7& tau_applied) noexcept override;
  void update(const selfmotion::control::ControlInput& in, selfmotion::control::ControlOutput& out) noexcept override;

 private:
  const selfmotion::arm::ArmModel* model_ = nullptr;
  std::unique_ptr<selfmotion::arm::ArmData> data_;  // the real-time workspace, built in configure()
  double kp_ = 0, kd_ = 0;
  selfmotion::arm::Vector7 q_hold_ = selfmotion::arm::Vector7::Zero();
};

}  // namespace lab
