// The component contract: what a node of the graph implements.
//
// Lifecycle, driven by the runtime, each hook on one thread at a time:
//   configure(ctx) -> activate() -> step()* -> deactivate() -> cleanup()
// configure() reads parameters and binds ports; activate() starts the work (the first step
// follows it); deactivate() stops it (no step after it returns); cleanup() releases what
// configure() took. Hooks return Status::Ok() or Status::Error(reason); an exception thrown by a
// hook is caught and becomes its reason.
//
// step() is the node's activity: called at the node's `rate` (absolute deadlines) or when an
// input listed in its `trigger` receives a sample (coalesced: at most one step runs at a time,
// and arrivals during a step cause exactly one more). It must not throw; a periodic step at
// 1 kHz should also not allocate, lock or log unthrottled.
//
// on_request() answers runtime requests (`selfmotion switch NODE LAW` sends verb "switch").
// It runs on the runtime's service thread, concurrently with step(): hand the request over to
// the step through an atomic or a lock-free slot.
#pragma once

#include <spdlog/logger.h>

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "selfmotion/runtime/manifest.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"
#include "selfmotion/runtime/ports.hpp"
#include "selfmotion/runtime/status.hpp"

namespace selfmotion {

struct StepInfo {
  std::int64_t time_ns = 0;    // CLOCK_MONOTONIC at this step
  std::uint64_t cycle = 0;     // step counter of this node, from 0
  std::int64_t period_ns = 0;  // periodic nodes: the period; triggered nodes: 0
  bool timed_out = false;      // triggered nodes with timeout_ms: no trigger arrived in time
};

// How the graph keeps time (graph key `clock:`). In lockstep the arm simulator owns time: the
// loop sim -> driver -> controller -> driver -> sim advances one cycle when every stage has
// answered, and components take time from the samples' stamps, not from the wall clock.
enum class ClockMode { kRealtime, kLockstep };

// A plugin a node hosts (graph key `laws:`), with its validated parameters.
struct HostedPlugin {
  std::string name;
  std::shared_ptr<PluginLibrary> library;
  const Parameters* params = nullptr;
};

// What the runtime hands a component in configure(). Port getters check the requested C++ type
// against the manifest and throw std::invalid_argument on a mismatch or an unknown name.
class Context {
 public:
  virtual ~Context() = default;
  virtual const std::string& node_name() const = 0;
  // The graph's name (its graph: key, or the file's stem).
  virtual const std::string& graph_name() const {
    static const std::string kUnnamed = "graph";
    return kUnnamed;
  }
  virtual const Parameters& params() const = 0;
  virtual std::shared_ptr<spdlog::logger> logger() const = 0;
  virtual std::int64_t now_ns() const = 0;
  virtual ClockMode clock_mode() const = 0;
  // A path parameter made usable: absolute paths stay, relative ones are taken from the folder
  // of the graph file that the node comes from.
  virtual std::string resolve_path(const std::string& path) const = 0;
  // The plugins listed in the node's `laws:` section, in order.
  virtual std::vector<HostedPlugin> hosted_laws() const = 0;
  // Contributes a value to the run's summary (`selfmotion run --summary FILE` writes it at the
  // top level). Thread-safe, not for the real-time path: call it from deactivate or cleanup.
  virtual void report(const std::string& key, const ParamValue& value) = 0;
  // Asks the runtime to stop the whole graph (e.g. a finished task); returns at once.
  virtual void request_stop() = 0;
  // True once the graph is asked to stop (or is stopping): a step that waits for an input in
  // lockstep gives up then instead of holding the stop back.
  virtual bool stopping() const { return false; }
  // Marks the run faulted (the first reason is kept: the run's summary `fault`, exit code 1) and
  // stops the graph. For a component that detects a fault of the robot or its own (a joint
  // fault, a stale input it cannot ride out). Thread-safe; it builds strings, so call it once
  // per fault from a step, not every cycle.
  virtual void fault(const std::string& reason) {
    logger()->error("fault: {}", reason);
    request_stop();
  }
  // A pre-flight refusal found while running, before the first torque (a start outside the
  // joint limits or inside an obstacle, a task the arm cannot do): like fault(), but the run
  // ends as bad input (exit code 2). From configure or activate, return Status::Invalid instead.
  virtual void refuse(const std::string& reason) {
    logger()->error("refused: {}", reason);
    request_stop();
  }
  // For a component that runs a thread of its own (the simulated arm's bus): applies the node's
  // `realtime:` priority and CPU to the calling thread, as the runtime does for the node's step
  // thread. Returns an empty string when done or when the node asks for nothing, else the
  // warning to log (e.g. not permitted). Call it at the thread's start, not in its loop.
  virtual std::string apply_realtime_to_calling_thread() const { return {}; }

  template <class T>
  InputPort<T>* input(const std::string& name) {
    return static_cast<InputPort<T>*>(find_input(name, MessageTraits<T>::type()));
  }
  template <class T>
  OutputPort<T>* output(const std::string& name) {
    return static_cast<OutputPort<T>*>(find_output(name, MessageTraits<T>::type()));
  }

 protected:
  virtual InputPortBase* find_input(const std::string& name, const MessageType& type) = 0;
  virtual OutputPortBase* find_output(const std::string& name, const MessageType& type) = 0;
};

class Component {
 public:
  virtual ~Component() = default;
  virtual Status configure(Context& ctx) = 0;
  virtual Status activate() { return Status::Ok(); }
  virtual StepResult step(const StepInfo& info) = 0;
  virtual Status deactivate() { return Status::Ok(); }
  virtual Status cleanup() { return Status::Ok(); }
  virtual Status on_request(const std::string& verb, const std::string& argument) {
    return Status::Error("this node takes no request '" + verb + "'");
  }
};

}  // namespace selfmotion

// In exactly one source file of a component plugin:  SELFMOTION_COMPONENT(MyComponent);
#define SELFMOTION_COMPONENT(Class) SELFMOTION_PLUGIN_ENTRY_POINTS(selfmotion::Component, Class)
