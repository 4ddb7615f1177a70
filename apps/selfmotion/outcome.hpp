// The outcome of a run: one word in the summary (`outcome`), from what the run command knows
// (the runtime's fault, a signal, --duration) and what the task monitor reported (task_done,
// stalled, timed_out). docs/EXPERIMENT.md, "Outcomes".
#pragma once

#include <map>
#include <string>

#include "selfmotion/runtime/parameters.hpp"

namespace selfmotion::cli {

enum class Outcome {
  kDone,      // the task monitor: the tool reached the final pose and rests there (task_done)
  kStalled,   // the task monitor: the task stopped making progress before it was done
  kFaulted,   // a node reported a fault (Context::fault: a joint fault, ...): whatever else
  kStopped,   // the user's signal or --duration ended the run before the task was done
  kTimedOut,  // the task monitor's max_duration_s ended the run before the task was done
  kRefused,   // a node refused the input while running (Context::refuse): bad input, exit 2
};

const char* outcome_name(Outcome outcome);

struct RunEnd {
  std::string fault;              // the runtime's fault ("": none)
  bool refused = false;           // that fault is a refusal of bad input
  bool signalled = false;         // SIGINT or SIGTERM
  bool duration_reached = false;  // --duration ran out
};

// First match wins: refused, faulted, done, stalled, timed_out, stopped (signal or duration);
// then, a run a node ended without a task monitor's word (no `task_done` in the summary) is
// done (the graph finished by itself), and one with a task monitor that is not done is stopped
// (another node ended it early).
Outcome decide_outcome(const RunEnd& end, const std::map<std::string, ParamValue>& summary);

}  // namespace selfmotion::cli
