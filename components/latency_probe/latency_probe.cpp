// latency_probe: measures how old JointState samples are when the runtime delivers them.
// Wired to the end of a chain that starts at a `ping` in the same host (ping -> ... -> probe),
// it measures the chain's round trip through the framework, DDS included.
//
// Ports:   in (JointState)  required; trigger it (dispatch: inline) so the age is taken on arrival
// Params:  report_file (statistics as JSON at cleanup), warmup, capacity
// Trigger: `trigger: [in]`. The step allocates nothing: the sample buffer is reserved in configure.
#include <time.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "selfmotion/runtime/clock.hpp"
#include "selfmotion/runtime/component.hpp"

namespace selfmotion::components {

class LatencyProbe final : public Component {
 public:
  static PluginManifest manifest() {
    return ManifestBuilder("latency_probe", PluginKind::kComponent,
                           "age of JointState samples on delivery (round trip of a ping chain)")
        .input<msg::JointState>("in", "samples stamped by a ping on this host")
        .param_string("report_file", std::string(), {},
                      "statistics written here as JSON at cleanup (empty: log only)")
        .param_int("warmup", 200, 0, 1000000, "first samples left out of the statistics")
        .unit("samples")
        .param_int("capacity", 1000000, 1, 100000000,
                   "samples kept for the statistics; reserved in configure, so the step allocates nothing")
        .unit("samples")
        .build();
  }

  Status configure(Context& ctx) override {
    in_ = ctx.input<msg::JointState>("in");
    report_file_ = ctx.params().get_string("report_file");
    warmup_ = static_cast<std::uint64_t>(ctx.params().get_int("warmup"));
    age_ns_.reserve(static_cast<std::size_t>(ctx.params().get_int("capacity")));
    logger_ = ctx.logger();
    return Status::Ok();
  }

  StepResult step(const StepInfo&) override {
    msg::JointState s;
    in_->take_each(s, [this](const msg::JointState& sample) {
      const std::int64_t now = monotonic_ns();
      if (sample.stamp.cycle >= warmup_ && age_ns_.size() < age_ns_.capacity()) {
        age_ns_.push_back(now - sample.stamp.time_ns);
      }
    });
    return StepResult::kOk;
  }

  Status cleanup() override {
    std::vector<std::int64_t> sorted = age_ns_;
    std::sort(sorted.begin(), sorted.end());
    auto pct = [&](double p) {
      if (sorted.empty()) return 0.0;
      return static_cast<double>(sorted[static_cast<std::size_t>(p * static_cast<double>(sorted.size() - 1))]) * 1e-3;
    };
    nlohmann::json j = {{"samples", sorted.size()},   {"min_us", pct(0.0)}, {"median_us", pct(0.5)},
                        {"p90_us", pct(0.9)},         {"p99_us", pct(0.99)}, {"max_us", pct(1.0)}};
    logger_->info("{} samples: median {:.1f} us, p99 {:.1f} us", sorted.size(), pct(0.5), pct(0.99));
    if (report_file_.empty()) return Status::Ok();
    std::ofstream f(report_file_);
    if (!f) return Status::Error("cannot write report_file '" + report_file_ + "'");
    f << j.dump(2) << "\n";
    return Status::Ok();
  }

 private:
  InputPort<msg::JointState>* in_ = nullptr;
  std::string report_file_;
  std::uint64_t warmup_ = 0;
  std::vector<std::int64_t> age_ns_;
  std::shared_ptr<spdlog::logger> logger_;
};

}  // namespace selfmotion::components

SELFMOTION_COMPONENT(selfmotion::components::LatencyProbe);
