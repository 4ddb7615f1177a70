// ppseco_driver: the refused commands per reason, for the run summary (bad samples on DDS:
// NaN, infinity, torques above the effort limits, unknown modes are counted apart from commands
// built on a state the driver did not publish).
#include "ppseco_driver.hpp"

namespace selfmotion::components {

void PpsecoDriver::report_rejections() {
  using ppseco_driver::CommandVerdict;
  const std::pair<CommandVerdict, const char*> kinds[] = {
      {CommandVerdict::bad_mode, "bad_mode"},
      {CommandVerdict::non_finite, "non_finite"},
      {CommandVerdict::over_effort, "over_effort"},
      {CommandVerdict::outside_position, "outside_position"},
      {CommandVerdict::unknown_state, "unknown_state"},
      {CommandVerdict::out_of_order, "out_of_order"},
  };
  for (const auto& [verdict, name] : kinds) {
    ctx_->report(node_name_ + ".rejected_" + name,
                 static_cast<std::int64_t>(rejected_by_verdict_[static_cast<std::size_t>(verdict)]));
  }
}

}  // namespace selfmotion::components
