// The executor: instantiates a validated graph's nodes for one host, binds their ports to DDS,
// and drives their lifecycle and activity.
//
// Threads: one per periodic node (absolute deadlines with clock_nanosleep TIMER_ABSTIME; a step
// that overruns its deadline counts a miss and the schedule skips ahead, never bursts); one per
// triggered node with dispatch: thread (woken by a semaphore from the DDS listener); triggered
// nodes with dispatch: inline step on the thread that delivered the sample (lowest latency).
// One service thread answers NodeRequests. stop() deactivates in reverse order, then cleans up.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "selfmotion/runtime/graph.hpp"
#include "selfmotion/runtime/status.hpp"

namespace selfmotion {

struct RunOptions {
  std::string host;                                // empty: every node, in this process
  std::optional<std::uint32_t> domain;             // overrides the graph's domain
  std::string default_log_level = "info";
  std::map<std::string, std::string> log_levels;   // per node, override the graph's
};

struct PortStats {
  std::string port;
  std::uint64_t count = 0;
};

struct NodeStats {
  std::string name;
  std::string plugin;
  std::uint64_t steps = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t holds = 0;
  double step_time_max_s = 0;
  std::vector<PortStats> received;
  std::vector<PortStats> sent;
};

class Runtime {
 public:
  // Builds the nodes of `opts.host` (all nodes when empty). Throws std::runtime_error when a
  // plugin cannot be instantiated or DDS cannot start.
  Runtime(const ResolvedGraph& graph, RunOptions opts);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // configure() then activate() every node, in file order; on the first failure everything
  // started so far is stopped again and the reason returned (Status::invalid() kept).
  Status start();
  // Stops activity, deactivates in reverse order, cleans up. Idempotent, returns within ~1 s.
  void stop();

  void request_stop();
  bool stop_requested() const;
  // The reason a node gave for a fault (empty when none).
  std::string fault() const;
  // True when that fault is a refusal of bad input (Context::refuse): the CLI exits 2, not 1.
  bool fault_is_invalid_input() const;

  std::vector<NodeStats> stats() const;
  // The values nodes contributed with Context::report (after stop()).
  std::map<std::string, ParamValue> summary() const;
  std::size_t node_count() const;

  struct Impl;  // implementation detail (runtime.cpp)

 private:
  std::unique_ptr<Impl> impl_;
};

// Applies the SCHED_FIFO priority and CPU affinity of `rt` to the calling thread; returns an
// empty string on success, else the warning to print (e.g. not permitted).
std::string apply_realtime(const RealtimeSpec& rt);

}  // namespace selfmotion
