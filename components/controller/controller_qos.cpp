// controller: the inputs' deadline and liveliness QoS, the safe-hold bookkeeping and its report
// (see controller.hpp). input_writer_lost() and note_hold_entry() run in step(): DDS status
// reads only, no allocation; the hold-entry log line is once per hold, not per cycle.
#include <time.h>

#include <algorithm>

#include "controller.hpp"
#include "selfmotion/runtime/clock.hpp"

namespace selfmotion::components {

namespace {

// The reader's requested deadline in seconds; 0 when it has none.
double requested_deadline_s(dds_entity_t reader) {
  if (reader <= 0) return 0.0;
  dds_qos_t* qos = dds_create_qos();
  dds_duration_t d = DDS_INFINITY;
  const bool got = dds_get_qos(reader, qos) == DDS_RETCODE_OK && dds_qget_deadline(qos, &d);
  dds_delete_qos(qos);
  return got && d != DDS_INFINITY ? static_cast<double>(d) * 1e-9 : 0.0;
}

}  // namespace

void Controller::read_input_qos() {
  // The graph's deadline on an input is a promise of its writer: older than that is stale.
  auto tighten = [](const InputPortBase* port, double& limit) {
    const double d = requested_deadline_s(port->reader());
    if (d > 0 && d < limit) limit = d;
  };
  tighten(joint_state_in_, stale_state_s_);
  tighten(reference_in_, stale_reference_s_);
  tighten(distance_in_, stale_distance_s_);
}

bool Controller::input_writer_lost() const {
  const InputPortBase* ports[3] = {joint_state_in_, reference_in_, distance_in_};
  bool lost = false;
  for (int i = 0; i < 3; ++i) {
    if (!ports[i]->connected()) continue;
    dds_liveliness_changed_status_t st;
    if (dds_get_liveliness_changed_status(ports[i]->reader(), &st) != DDS_RETCODE_OK) continue;
    if (st.alive_count > 0) seen_alive_[i] = true;
    else if (seen_alive_[i]) lost = true;
  }
  return lost;
}

void Controller::note_hold_entry() {
  if (holding_) return;
  holding_ = true;
  ++holds_entered_;
  const std::int64_t now = monotonic_ns();
  if (lockstep_) {
    // Lockstep: the deadline is lockstep_wait_ms after the joint state that found no matching inputs.
    if (waiting_since_ == 0) return;
    detection_last_ms_ = (static_cast<double>(now - waiting_since_) * 1e-9 - lockstep_wait_s_) * 1e3;
    detection_max_ms_ = std::max(detection_max_ms_, detection_last_ms_);
    log_->warn("safe hold: cycle {} waited {:.1f} ms past lockstep_wait_ms for its inputs", state_.stamp.cycle,
               detection_last_ms_);
    return;
  }
  // How long after the stale input's deadline the hold came (negative: liveliness was faster).
  double after_ms = -1e9;
  const char* input = "none";
  auto consider = [&](const char* name, bool connected, bool have, std::int64_t at, double limit) {
    if (!connected || !have_state_) return;
    if (!have) at = first_state_at_;  // never arrived: stale counted from the first state
    const double ms = (static_cast<double>(now - at) * 1e-9 - limit) * 1e3;
    if (ms > after_ms) {
      after_ms = ms;
      input = name;
    }
  };
  consider("joint_state", true, have_state_, state_at_, stale_state_s_);
  consider("reference", reference_in_->connected(), have_reference_, reference_at_, stale_reference_s_);
  consider("distance", distance_in_->connected(), have_distance_, distance_at_, stale_distance_s_);
  if (after_ms <= -1e9) return;
  detection_last_ms_ = after_ms;
  detection_max_ms_ = std::max(detection_max_ms_, after_ms);
  log_->warn("safe hold: input '{}' {:.1f} ms past its deadline", input, after_ms);
}

Status Controller::deactivate() {
  report_input_faults();
  return Status::Ok();
}

void Controller::report_input_faults() {
  if (!ctx_) return;
  auto report = [&](const std::string& key, std::int64_t v) { ctx_->report(node_name_ + "." + key, v); };
  report("rejected_samples", static_cast<std::int64_t>(rejected_));
  report("rejected_state", static_cast<std::int64_t>(rejected_state_));
  report("rejected_reference", static_cast<std::int64_t>(rejected_reference_));
  report("rejected_distance", static_cast<std::int64_t>(rejected_distance_));
  report("safe_holds", static_cast<std::int64_t>(holds_entered_));
  if (frame_latency_.count() > 0) {
    report("frames_used", static_cast<std::int64_t>(frame_latency_.count()));
    const auto ms = [](std::int64_t ns) { return static_cast<double>(ns) / 1e6; };
    ctx_->report(node_name_ + ".frame_latency_p50_ms", ms(frame_latency_.quantile_ns(0.5)));
    ctx_->report(node_name_ + ".frame_latency_p99_ms", ms(frame_latency_.quantile_ns(0.99)));
    ctx_->report(node_name_ + ".frame_latency_max_ms", ms(frame_latency_.max_ns()));
  }
  if (holds_entered_ > 0 && detection_max_ms_ > -1e9) {
    ctx_->report(node_name_ + ".hold_detection_max_ms", detection_max_ms_);
    ctx_->report(node_name_ + ".hold_detection_last_ms", detection_last_ms_);
  }
  const InputPortBase* ports[3] = {joint_state_in_, reference_in_, distance_in_};
  const char* names[3] = {"joint_state", "reference", "distance"};
  for (int i = 0; i < 3; ++i) {
    dds_requested_deadline_missed_status_t st;
    if (!ports[i]->connected() || dds_get_requested_deadline_missed_status(ports[i]->reader(), &st) != DDS_RETCODE_OK) {
      continue;
    }
    report(std::string("deadline_missed_") + names[i], static_cast<std::int64_t>(st.total_count));
  }
}

}  // namespace selfmotion::components
