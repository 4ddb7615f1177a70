// timed_controller: the project's controller component, loaded from its own plugin, with each
// step timed (CLOCK_MONOTONIC around the controller's step()), for bench_viewer. Same ports,
// parameters and laws as `controller`; adds to the run summary controller.update_p50_s,
// controller.update_p99_s, controller.update_mean_s (wall clock), controller.update_cpu_mean_s
// (the thread's CPU time) and controller.updates.
// The samples go into a buffer reserved in configure: the timed step allocates nothing.
#include <time.h>

#include <algorithm>
#include <vector>

#include "selfmotion/runtime/component.hpp"

namespace {

std::int64_t now_ns(clockid_t clock = CLOCK_MONOTONIC) {
  timespec ts;
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

const std::shared_ptr<selfmotion::PluginLibrary>& controller_library() {
  static const auto lib = selfmotion::PluginLibrary::open(SELFMOTION_CONTROLLER_PLUGIN);
  return lib;
}

}  // namespace

class TimedController final : public selfmotion::Component {
 public:
  static selfmotion::PluginManifest manifest() {
    selfmotion::PluginManifest m = controller_library()->manifest();
    m.name = "timed_controller";
    m.description = "the controller, each step timed (bench_viewer)";
    return m;
  }

  TimedController() : inner_(controller_library(), static_cast<selfmotion::Component*>(controller_library()->create())) {}

  selfmotion::Status configure(selfmotion::Context& ctx) override {
    ctx_ = &ctx;
    samples_.reserve(1 << 21);
    return inner_->configure(ctx);
  }
  selfmotion::Status activate() override { return inner_->activate(); }
  selfmotion::StepResult step(const selfmotion::StepInfo& info) override {
    const std::int64_t t0 = now_ns(), c0 = now_ns(CLOCK_THREAD_CPUTIME_ID);
    const selfmotion::StepResult r = inner_->step(info);
    cpu_ns_ += now_ns(CLOCK_THREAD_CPUTIME_ID) - c0;
    if (samples_.size() < samples_.capacity()) samples_.push_back(now_ns() - t0);
    return r;
  }
  selfmotion::Status deactivate() override {
    selfmotion::Status s = inner_->deactivate();
    if (!samples_.empty()) {
      std::vector<std::int64_t> sorted = samples_;
      std::sort(sorted.begin(), sorted.end());
      const auto at = [&](double q) { return static_cast<double>(sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))]) * 1e-9; };
      double sum = 0;
      for (const std::int64_t v : sorted) sum += static_cast<double>(v);
      ctx_->report("controller.update_p50_s", at(0.5));
      ctx_->report("controller.update_p99_s", at(0.99));
      ctx_->report("controller.update_mean_s", sum / static_cast<double>(sorted.size()) * 1e-9);
      ctx_->report("controller.updates", static_cast<std::int64_t>(sorted.size()));
      ctx_->report("controller.update_cpu_mean_s", static_cast<double>(cpu_ns_) / static_cast<double>(sorted.size()) * 1e-9);
    }
    return s;
  }
  selfmotion::Status cleanup() override { return inner_->cleanup(); }
  selfmotion::Status on_request(const std::string& verb, const std::string& argument) override {
    return inner_->on_request(verb, argument);
  }

 private:
  selfmotion::PluginInstance<selfmotion::Component> inner_;
  selfmotion::Context* ctx_ = nullptr;
  std::vector<std::int64_t> samples_;
  std::int64_t cpu_ns_ = 0;  // the step's own CPU time (CLOCK_THREAD_CPUTIME_ID): preemption left out
};

SELFMOTION_COMPONENT(TimedController);
