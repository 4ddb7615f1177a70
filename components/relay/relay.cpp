// relay: sends every JointState it receives straight back out, optionally scaled.
//
// Ports:   in  (JointState)  required; triggers the step
//          out (JointState)  the same sample, q and q_dot multiplied by `gain`, stamp unchanged
// Params:  gain
// Trigger: `trigger: [in]` in the graph (dispatch: inline for the lowest latency).
#include "selfmotion/runtime/component.hpp"

namespace selfmotion::components {

class Relay final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("relay", PluginKind::kComponent, "echoes JointState samples, optionally scaled")
        .input<msg::JointState>("in", "samples to echo")
        .output<msg::JointState>("out", "the echoed samples")
        .param_double("gain", 1.0, -1e6, 1e6, "", "factor applied to q and q_dot of every echoed sample")
        .build();
  }

  Status configure(Context& ctx) override {
    in_ = ctx.input<msg::JointState>("in");
    out_ = ctx.output<msg::JointState>("out");
    gain_ = ctx.params().get_double("gain");
    return Status::Ok();
  }

  StepResult step(const StepInfo&) override {
    msg::JointState s;
    in_->take_each(s, [this](const msg::JointState& sample) {
      msg::JointState echo = sample;
      for (int i = 0; i < msg::kJoints; ++i) {
        echo.q[i] *= gain_;
        echo.q_dot[i] *= gain_;
      }
      out_->write(echo);
    });
    return StepResult::kOk;
  }

 private:
  InputPort<msg::JointState>* in_ = nullptr;
  OutputPort<msg::JointState>* out_ = nullptr;
  double gain_ = 1.0;
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::Relay);
