// The outcome of a run (outcome.hpp).
#include "outcome.hpp"

namespace selfmotion::cli {

namespace {

// A boolean the task monitor reported; `missing` when it did not.
bool flag(const std::map<std::string, ParamValue>& summary, const char* key, bool missing = false) {
  const auto it = summary.find(key);
  if (it == summary.end()) return missing;
  const bool* b = std::get_if<bool>(&it->second);
  return b ? *b : missing;
}

}  // namespace

const char* outcome_name(Outcome outcome) {
  switch (outcome) {
    case Outcome::kDone: return "done";
    case Outcome::kStalled: return "stalled";
    case Outcome::kFaulted: return "faulted";
    case Outcome::kStopped: return "stopped";
    case Outcome::kTimedOut: return "timed_out";
    case Outcome::kRefused: return "refused";
  }
  return "unknown";
}

Outcome decide_outcome(const RunEnd& end, const std::map<std::string, ParamValue>& summary) {
  if (!end.fault.empty()) return end.refused ? Outcome::kRefused : Outcome::kFaulted;
  const bool has_task = summary.count("task_done") > 0;
  if (flag(summary, "task_done")) return Outcome::kDone;
  if (flag(summary, "stalled")) return Outcome::kStalled;
  if (flag(summary, "timed_out")) return Outcome::kTimedOut;
  if (end.signalled || end.duration_reached) return Outcome::kStopped;
  return has_task ? Outcome::kStopped : Outcome::kDone;
}

}  // namespace selfmotion::cli
