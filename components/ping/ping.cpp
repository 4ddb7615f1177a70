// ping: a periodic source of JointState samples, and a counter of the echoes that come back.
//
// Ports:   out  (JointState)  a sample per step: q[0] a sine, stamp.time_ns the send time
//                             (CLOCK_MONOTONIC), stamp.cycle the step counter
//          echo (JointState)  optional; samples sent back by e.g. a relay, counted
// Params:  amplitude, frequency_hz (the sine)
// Rate:    periodic (rate: in the graph). Real-time safe step: no allocation, no lock of its own.
#include <cmath>

#include "selfmotion/runtime/component.hpp"

namespace selfmotion::components {

class Ping final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("ping", PluginKind::kComponent, "periodic JointState source; counts echoed samples")
        .output<msg::JointState>("out", "a sample per step")
        .input<msg::JointState>("echo", "echoed samples, counted", false)
        .param_double("amplitude", 1.0, 0.0, 10.0, "rad", "amplitude of the sine on q[0]")
        .param_double("frequency_hz", 0.5, 0.0, 1000.0, "Hz", "frequency of the sine on q[0]")
        .build();
  }

  Status configure(Context& ctx) override {
    out_ = ctx.output<msg::JointState>("out");
    echo_ = ctx.input<msg::JointState>("echo");
    amplitude_ = ctx.params().get_double("amplitude");
    omega_ = 2 * M_PI * ctx.params().get_double("frequency_hz");
    logger_ = ctx.logger();
    return Status::Ok();
  }

  StepResult step(const StepInfo& info) override {
    msg::JointState echoed;
    echoes_ += static_cast<std::uint64_t>(echo_->take_each(echoed, [](const msg::JointState&) {}));
    msg::JointState sample{};
    sample.stamp.cycle = info.cycle;
    sample.stamp.time_ns = info.time_ns;
    const double t = static_cast<double>(info.cycle) * static_cast<double>(info.period_ns) * 1e-9;
    sample.q[0] = amplitude_ * std::sin(omega_ * t);
    sample.q_dot[0] = amplitude_ * omega_ * std::cos(omega_ * t);
    out_->write(sample);
    return StepResult::kOk;
  }

  Status cleanup() override {
    logger_->info("sent {}, echoes received {}", out_->sent(), echoes_);
    return Status::Ok();
  }

 private:
  OutputPort<msg::JointState>* out_ = nullptr;
  InputPort<msg::JointState>* echo_ = nullptr;
  double amplitude_ = 0, omega_ = 0;
  std::uint64_t echoes_ = 0;
  std::shared_ptr<spdlog::logger> logger_;
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::Ping);
