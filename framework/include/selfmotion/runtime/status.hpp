// Result types of the runtime's hooks.
//
// Lifecycle hooks (configure, activate, deactivate, cleanup) run outside the real-time path and
// return a Status: success, or a reason in words. The periodic step returns a StepResult, a tiny
// enum, so the real-time path never builds a string.
//
// Two kinds of failure: Error (something went wrong while running: the CLI exits 1) and Invalid
// (the input is wrong: a parameter, a referenced file, a start or a task that cannot be done;
// the CLI exits 2, as for a bad graph). Invalid reasons name what is wrong and where.
#pragma once

#include <string>
#include <utility>

namespace selfmotion {

class Status {
 public:
  static Status Ok() { return Status(); }
  static Status Error(std::string reason) { return Status(std::move(reason)); }
  static Status Invalid(std::string reason) {
    Status s(std::move(reason));
    s.invalid_ = true;
    return s;
  }

  bool ok() const { return ok_; }
  // True for a failure of the input (exit code 2), false for a runtime failure (exit code 1).
  bool invalid() const { return invalid_; }
  explicit operator bool() const { return ok_; }
  const std::string& reason() const { return reason_; }

 private:
  Status() = default;
  explicit Status(std::string reason) : ok_(false), reason_(std::move(reason)) {}
  bool ok_ = true;
  bool invalid_ = false;
  std::string reason_;
};

// What a step reports to the executor.
enum class StepResult {
  kOk,     // cycle done
  kHold,   // the node put its outputs into a safe hold this cycle (counted, the node keeps running)
  kFault,  // unrecoverable: the executor stops the graph
};

}  // namespace selfmotion
