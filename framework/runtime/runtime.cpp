#include "selfmotion/runtime/runtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "selfmotion/runtime/clock.hpp"
#include "selfmotion/runtime/component.hpp"
#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/wakeup.hpp"

namespace selfmotion {

namespace {

timespec to_timespec(std::int64_t ns) {
  return timespec{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
}

std::shared_ptr<spdlog::sinks::sink> shared_sink() {
  static auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  return sink;
}

// Writer QoS that satisfies every reader of an output: reliable unless all readers are best
// effort, the deepest history, the shortest requested deadline and liveliness.
dds::Qos offered_qos(const GraphSpec& g, const std::string& node, const std::string& port) {
  dds::Qos q;
  bool any = false;
  bool all_best_effort = true;
  for (const auto& c : g.connections) {
    if (c.from.node != node || c.from.port != port) continue;
    any = true;
    const auto& r = c.qos.qos;
    all_best_effort = all_best_effort && r.reliability == dds::Reliability::kBestEffort;
    q.depth = std::max(q.depth, r.depth);
    if (r.deadline_s) q.deadline_s = q.deadline_s ? std::min(*q.deadline_s, *r.deadline_s) : *r.deadline_s;
    if (r.liveliness_s) q.liveliness_s = q.liveliness_s ? std::min(*q.liveliness_s, *r.liveliness_s) : *r.liveliness_s;
    q.transient_local = q.transient_local || r.transient_local;
  }
  if (any && all_best_effort) q.reliability = dds::Reliability::kBestEffort;
  return q;
}

}  // namespace

std::string apply_realtime(const RealtimeSpec& rt) {
  std::string warning;
  if (rt.cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(*rt.cpu, &set);
    if (const int e = pthread_setaffinity_np(pthread_self(), sizeof(set), &set); e != 0) {
      warning += "cannot pin to CPU " + std::to_string(*rt.cpu) + ": " + std::strerror(e) + "; ";
    }
  }
  if (rt.priority) {
    sched_param sp{};
    sp.sched_priority = *rt.priority;
    if (const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); e != 0) {
      warning += "cannot set SCHED_FIFO priority " + std::to_string(*rt.priority) + ": " + std::strerror(e) +
                 " (needs root or CAP_SYS_NICE / an rtprio limit); running at normal priority; ";
    }
  }
  if (!warning.empty()) warning.resize(warning.size() - 2);
  return warning;
}

struct NodeRunner;

// The Context a node's configure() sees.
class NodeContext final : public Context {
 public:
  NodeContext(NodeRunner& runner) : runner_(runner) {}
  const std::string& node_name() const override;
  const std::string& graph_name() const override;
  const Parameters& params() const override;
  std::shared_ptr<spdlog::logger> logger() const override;
  std::int64_t now_ns() const override { return monotonic_ns(); }
  ClockMode clock_mode() const override;
  std::string resolve_path(const std::string& path) const override;
  std::vector<HostedPlugin> hosted_laws() const override;
  void report(const std::string& key, const ParamValue& value) override;
  void request_stop() override;
  bool stopping() const override;
  void fault(const std::string& reason) override;
  void refuse(const std::string& reason) override;
  std::string apply_realtime_to_calling_thread() const override;

 protected:
  InputPortBase* find_input(const std::string& name, const MessageType& type) override;
  OutputPortBase* find_output(const std::string& name, const MessageType& type) override;

 private:
  NodeRunner& runner_;
};

struct NodeRunner {
  const ResolvedNode* resolved = nullptr;
  Runtime::Impl* runtime = nullptr;
  PluginInstance<Component> instance;
  std::shared_ptr<spdlog::logger> logger;
  std::unique_ptr<NodeContext> context;

  std::vector<dds::Entity> readers, writers;
  std::vector<std::unique_ptr<InputPortBase>> inputs;
  std::vector<std::unique_ptr<OutputPortBase>> outputs;

  std::thread thread;
  std::atomic<bool> active{false};       // steps may run
  std::atomic<int> inline_pending{0};    // inline dispatch: requests seen by the running step
  detail::Wakeup wake;  // thread dispatch: a trigger, or stop()
  bool configured = false;
  bool activated = false;

  std::atomic<std::uint64_t> steps{0}, misses{0}, holds{0};
  std::atomic<std::int64_t> step_time_max_ns{0};

  const NodeSpec& spec() const { return *resolved->spec; }
  bool periodic() const { return spec().rate_hz > 0; }
  void notify();
  void run_step(std::int64_t period_ns, bool timed_out = false);
  void periodic_loop();
  void triggered_loop();
};

struct Runtime::Impl {
  const ResolvedGraph& graph;
  RunOptions opts;
  std::unique_ptr<dds::Participant> participant;
  std::vector<std::unique_ptr<NodeRunner>> nodes;
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> running{false};
  bool stopped = true;
  mutable std::mutex fault_mutex;
  std::string fault;
  bool fault_invalid_input = false;           // guarded by fault_mutex
  std::map<std::string, ParamValue> summary;  // guarded by fault_mutex
  dds::Entity request_reader, reply_writer;
  dds_listener_t* trigger_listener = nullptr;
  dds_listener_t* request_listener = nullptr;

  Impl(const ResolvedGraph& g, RunOptions o) : graph(g), opts(std::move(o)) {}
  void set_fault(const std::string& reason, bool invalid_input = false) {
    {
      std::lock_guard<std::mutex> lock(fault_mutex);
      if (fault.empty()) {
        fault = reason;
        fault_invalid_input = invalid_input;
      }
    }
    stop_requested = true;
  }
  void build_ports(NodeRunner& r);
  void handle_requests();
};

const std::string& NodeContext::node_name() const { return runner_.spec().name; }
const std::string& NodeContext::graph_name() const { return runner_.runtime->graph.spec->name; }
const Parameters& NodeContext::params() const { return runner_.resolved->params; }
std::shared_ptr<spdlog::logger> NodeContext::logger() const { return runner_.logger; }
void NodeContext::request_stop() { runner_.runtime->stop_requested = true; }
bool NodeContext::stopping() const {
  return runner_.runtime->stop_requested.load(std::memory_order_acquire) ||
         !runner_.runtime->running.load(std::memory_order_acquire);
}
void NodeContext::fault(const std::string& reason) {
  runner_.logger->error("fault: {}", reason);
  runner_.runtime->set_fault("node '" + runner_.spec().name + "': " + reason);
}
void NodeContext::refuse(const std::string& reason) {
  runner_.logger->error("refused: {}", reason);
  runner_.runtime->set_fault("node '" + runner_.spec().name + "': " + reason, true);
}
ClockMode NodeContext::clock_mode() const { return runner_.runtime->graph.spec->clock; }

std::string NodeContext::apply_realtime_to_calling_thread() const { return apply_realtime(runner_.spec().realtime); }

std::string NodeContext::resolve_path(const std::string& path) const {
  return resolve_graph_path(*runner_.runtime->graph.spec, path);
}

void NodeContext::report(const std::string& key, const ParamValue& value) {
  std::lock_guard<std::mutex> lock(runner_.runtime->fault_mutex);
  runner_.runtime->summary[key] = value;
}

std::vector<HostedPlugin> NodeContext::hosted_laws() const {
  std::vector<HostedPlugin> out;
  for (const auto& law : runner_.resolved->laws) out.push_back({law.name, law.library, &law.params});
  return out;
}

InputPortBase* NodeContext::find_input(const std::string& name, const MessageType& type) {
  for (auto& p : runner_.inputs) {
    if (p->spec().name != name) continue;
    if (p->spec().type != &type) {
      throw std::invalid_argument("input '" + name + "' carries " + p->spec().type->name + ", requested as " + type.name);
    }
    return p.get();
  }
  throw std::invalid_argument("plugin '" + runner_.spec().plugin + "' declares no input '" + name + "'");
}

OutputPortBase* NodeContext::find_output(const std::string& name, const MessageType& type) {
  for (auto& p : runner_.outputs) {
    if (p->spec().name != name) continue;
    if (p->spec().type != &type) {
      throw std::invalid_argument("output '" + name + "' carries " + p->spec().type->name + ", requested as " + type.name);
    }
    return p.get();
  }
  throw std::invalid_argument("plugin '" + runner_.spec().plugin + "' declares no output '" + name + "'");
}

void NodeRunner::run_step(std::int64_t period_ns, bool timed_out) {
  const std::int64_t t0 = monotonic_ns();
  StepInfo info{t0, steps.load(std::memory_order_relaxed), period_ns, timed_out};
  StepResult result;
  try {
    result = instance->step(info);
  } catch (const std::exception& e) {
    runtime->set_fault("node '" + spec().name + "' threw from step(): " + e.what());
    result = StepResult::kFault;
  }
  const std::int64_t dt = monotonic_ns() - t0;
  if (dt > step_time_max_ns.load(std::memory_order_relaxed)) step_time_max_ns.store(dt, std::memory_order_relaxed);
  steps.fetch_add(1, std::memory_order_relaxed);
  if (result == StepResult::kHold) holds.fetch_add(1, std::memory_order_relaxed);
  if (result == StepResult::kFault) {
    active = false;
    runtime->set_fault("node '" + spec().name + "' reported a fault");
  }
}

void NodeRunner::notify() {
  if (!active.load(std::memory_order_acquire)) return;
  if (spec().dispatch == Dispatch::kInline) {
    // Run-to-completion on the delivering thread; arrivals during a step cause one more step.
    if (inline_pending.fetch_add(1, std::memory_order_acq_rel) != 0) return;
    int seen;
    do {
      seen = inline_pending.load(std::memory_order_acquire);
      if (active.load(std::memory_order_acquire)) run_step(0);
    } while (inline_pending.fetch_sub(seen, std::memory_order_acq_rel) != seen);
  } else {
    wake.notify();
  }
}

void NodeRunner::periodic_loop() {
  if (auto w = apply_realtime(spec().realtime); !w.empty()) logger->warn("{}", w);
  const std::int64_t period = static_cast<std::int64_t>(1e9 / spec().rate_hz);
  std::int64_t next = monotonic_ns();
  while (runtime->running.load(std::memory_order_acquire)) {
    next += period;
    // A period longer than a millisecond waits on `wake` up to its last millisecond: stop()
    // notifies it and need not wait for the period to end (sleeping in 100 ms slices, a 1 Hz
    // node held every stop for up to 100 ms). The last millisecond sleeps to the exact release.
    constexpr std::int64_t kExactSleep = 1000000;
    for (std::int64_t left = next - monotonic_ns(); left > kExactSleep; left = next - monotonic_ns()) {
      (void)wake.wait_for(left - kExactSleep);
      if (!runtime->running.load(std::memory_order_acquire)) return;
    }
    const timespec deadline = to_timespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
    if (!runtime->running.load(std::memory_order_acquire) || !active.load(std::memory_order_acquire)) break;
    run_step(period);
    // Finished after the next release time: count the missed releases and skip them.
    const std::int64_t late = monotonic_ns() - next;
    if (late > period) {
      const std::int64_t missed = late / period;
      misses.fetch_add(static_cast<std::uint64_t>(missed), std::memory_order_relaxed);
      next += missed * period;
    }
  }
}

void NodeRunner::triggered_loop() {
  if (auto w = apply_realtime(spec().realtime); !w.empty()) logger->warn("{}", w);
  // Without timeout_ms the thread still wakes every 100 ms to notice stop().
  const std::int64_t wait_ns = std::llround(1e9 * (spec().timeout_s > 0 ? spec().timeout_s : 0.1));
  while (runtime->running.load(std::memory_order_acquire)) {
    const bool woken = wake.wait_for(wait_ns);
    if (!runtime->running.load(std::memory_order_acquire) || !active.load(std::memory_order_acquire)) break;
    if (woken) {
      run_step(0);
    } else if (spec().timeout_s > 0) {
      run_step(0, true);
    }
  }
}

namespace {
void on_trigger_data(dds_entity_t, void* arg) { static_cast<NodeRunner*>(arg)->notify(); }
void on_request_data(dds_entity_t, void* arg) { static_cast<Runtime::Impl*>(arg)->handle_requests(); }
}  // namespace

void Runtime::Impl::build_ports(NodeRunner& r) {
  const auto& m = r.resolved->library->manifest();
  const auto& spec = r.spec();
  for (const auto& port : m.inputs) {
    const ConnectionSpec* conn = nullptr;
    for (const auto& c : graph.spec->connections) {
      if (c.to.node == spec.name && c.to.port == port.name) conn = &c;
    }
    dds_entity_t reader = 0;
    if (conn) {
      const dds_entity_t topic =
          participant->topic(dds::topic_name(conn->from.node, conn->from.port), port.type->descriptor);
      dds_qos_t* qos = dds::make_qos(conn->qos.qos);
      const bool triggers = std::find(spec.trigger.begin(), spec.trigger.end(), port.name) != spec.trigger.end();
      dds_listener_t* listener = nullptr;
      if (triggers) {
        listener = dds_create_listener(&r);
        dds_lset_data_available(listener, on_trigger_data);
      }
      reader = dds_create_reader(participant->subscriber(), topic, qos, listener);
      dds_delete_qos(qos);
      if (listener) dds_delete_listener(listener);
      if (reader < 0) {
        throw std::runtime_error("node '" + spec.name + "' input '" + port.name + "': " + dds::error_text(reader));
      }
      r.readers.emplace_back(reader);
    }
    r.inputs.emplace_back(port.type->new_input(port, reader));
  }
  for (const auto& port : m.outputs) {
    const dds_entity_t topic = participant->topic(dds::topic_name(spec.name, port.name), port.type->descriptor);
    dds_qos_t* qos = dds::make_qos(offered_qos(*graph.spec, spec.name, port.name));
    const dds_entity_t writer = dds_create_writer(participant->publisher(), topic, qos, nullptr);
    dds_delete_qos(qos);
    if (writer < 0) {
      throw std::runtime_error("node '" + spec.name + "' output '" + port.name + "': " + dds::error_text(writer));
    }
    r.writers.emplace_back(writer);
    r.outputs.emplace_back(port.type->new_output(port, writer));
  }
}

void Runtime::Impl::handle_requests() {
  msg::NodeRequest req;
  void* ptr = &req;
  dds_sample_info_t info;
  while (dds_take(request_reader.get(), &ptr, &info, 1, 1) > 0) {
    if (!info.valid_data) continue;
    req.node[sizeof(req.node) - 1] = '\0';
    req.verb[sizeof(req.verb) - 1] = '\0';
    req.argument[sizeof(req.argument) - 1] = '\0';
    for (auto& n : nodes) {
      if (n->spec().name != req.node) continue;
      Status s = Status::Error("node is not active");
      if (n->active) {
        try {
          s = n->instance->on_request(req.verb, req.argument);
        } catch (const std::exception& e) {
          s = Status::Error(e.what());
        }
      }
      n->logger->info("request '{} {}': {}", req.verb, req.argument, s.ok() ? "ok" : s.reason());
      msg::NodeReply reply{};
      reply.id = req.id;
      copy_bounded(reply.node, req.node);
      reply.ok = s.ok();
      copy_bounded(reply.message, s.ok() ? "ok" : s.reason());
      dds_write(reply_writer.get(), &reply);
    }
  }
}

Runtime::Runtime(const ResolvedGraph& graph, RunOptions opts) : impl_(std::make_unique<Impl>(graph, std::move(opts))) {
  auto& I = *impl_;
  const GraphSpec& g = *graph.spec;
  if (!I.opts.host.empty() && !g.find_host(I.opts.host) && !(g.hosts.empty() && I.opts.host == "local")) {
    throw std::runtime_error("unknown host '" + I.opts.host + "' in graph '" + g.name + "'");
  }
  // The host's network settings (graph hosts: section); loopback-only when it has none.
  const dds::NetworkConfig net = host_network(g, I.opts.host);
  const HostSpec* host = I.opts.host.empty() ? nullptr : g.find_host(I.opts.host);
  std::uint32_t domain = static_cast<std::uint32_t>(host && host->domain ? *host->domain : g.domain);
  if (const char* env = std::getenv("SELFMOTION_DOMAIN")) domain = static_cast<std::uint32_t>(std::atoi(env));
  if (I.opts.domain) domain = *I.opts.domain;
  I.participant = std::make_unique<dds::Participant>(domain, dds::config_xml(net), net.partitions);
  if (g.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    spdlog::warn("lock_memory: mlockall failed ({}); memory may page out", std::strerror(errno));
  }

  for (const auto& rn : graph.nodes) {
    if (!I.opts.host.empty() && g.host_of(*rn.spec) != I.opts.host) continue;
    auto r = std::make_unique<NodeRunner>();
    r->resolved = &rn;
    r->runtime = impl_.get();
    r->logger = std::make_shared<spdlog::logger>(rn.spec->name, shared_sink());
    std::string level = I.opts.default_log_level;
    if (!rn.spec->log_level.empty()) level = rn.spec->log_level;
    if (auto it = I.opts.log_levels.find(rn.spec->name); it != I.opts.log_levels.end()) level = it->second;
    r->logger->set_level(spdlog::level::from_str(level));
    r->context = std::make_unique<NodeContext>(*r);
    r->instance = PluginInstance<Component>(rn.library, static_cast<Component*>(rn.library->create()));
    I.build_ports(*r);
    I.nodes.push_back(std::move(r));
  }

  const dds_entity_t req_topic = I.participant->topic("sm/_request", &selfmotion_msgs_NodeRequest_desc);
  const dds_entity_t rep_topic = I.participant->topic("sm/_reply", &selfmotion_msgs_NodeReply_desc);
  dds::Qos service_qos;
  service_qos.depth = 16;
  dds_qos_t* qos = dds::make_qos(service_qos);
  I.request_listener = dds_create_listener(impl_.get());
  dds_lset_data_available(I.request_listener, on_request_data);
  I.request_reader = dds::Entity(dds_create_reader(I.participant->get(), req_topic, qos, I.request_listener));
  I.reply_writer = dds::Entity(dds_create_writer(I.participant->get(), rep_topic, qos, nullptr));
  dds_delete_qos(qos);
}

Runtime::~Runtime() {
  stop();
  auto& I = *impl_;
  I.request_reader.reset();
  for (auto& n : I.nodes) n->readers.clear();  // no listener runs after this
  if (I.request_listener) dds_delete_listener(I.request_listener);
  I.nodes.clear();
  I.participant.reset();
}

Status Runtime::start() {
  auto& I = *impl_;
  I.stopped = false;
  // The manifests' rules, as `selfmotion validate` checks them (graph_validator.cpp), for every
  // node before any is configured: a graph built without validation, or a file that changed
  // since, is refused here as bad input with the parameter's place.
  Diagnostics rules;
  for (auto& n : I.nodes) check_node_rules(*I.graph.spec, *n->resolved, rules);
  if (!rules.empty()) {
    std::string reason;
    for (const auto& d : rules.list()) {
      if (!reason.empty()) reason += '\n';
      reason += d.str();
    }
    return Status::Invalid(reason);
  }
  for (auto& n : I.nodes) {
    Status s = Status::Error("unknown");
    try {
      s = n->instance->configure(*n->context);
    } catch (const std::exception& e) {
      s = Status::Error(e.what());
    }
    if (!s) {
      stop();
      const std::string reason = "node '" + n->spec().name + "' failed to configure: " + s.reason();
      return s.invalid() ? Status::Invalid(reason) : Status::Error(reason);
    }
    n->configured = true;
    n->logger->debug("configured");
  }
  for (auto& n : I.nodes) {
    Status s = Status::Error("unknown");
    try {
      s = n->instance->activate();
    } catch (const std::exception& e) {
      s = Status::Error(e.what());
    }
    if (!s) {
      stop();
      const std::string reason = "node '" + n->spec().name + "' failed to activate: " + s.reason();
      return s.invalid() ? Status::Invalid(reason) : Status::Error(reason);
    }
    n->activated = true;
  }
  I.running = true;
  for (auto& n : I.nodes) {
    n->active.store(true, std::memory_order_release);
    if (n->periodic()) {
      n->thread = std::thread([r = n.get()] { r->periodic_loop(); });
    } else if (n->spec().dispatch == Dispatch::kThread) {
      n->thread = std::thread([r = n.get()] { r->triggered_loop(); });
    }
    // Samples that arrived before activation wait in the reader: give every triggered node a
    // first look.
    if (!n->periodic()) n->notify();
  }
  return Status::Ok();
}

void Runtime::stop() {
  auto& I = *impl_;
  if (I.stopped) return;
  I.stopped = true;
  I.running = false;
  for (auto& n : I.nodes) n->active.store(false, std::memory_order_release);
  for (auto it = I.nodes.rbegin(); it != I.nodes.rend(); ++it) {
    auto& n = **it;
    n.wake.notify();
    if (n.thread.joinable()) n.thread.join();
    // An inline step may still be running on a DDS thread: let it finish.
    while (n.inline_pending.load(std::memory_order_acquire) != 0) std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  for (auto it = I.nodes.rbegin(); it != I.nodes.rend(); ++it) {
    auto& n = **it;
    if (!n.activated) continue;
    try {
      if (Status s = n.instance->deactivate(); !s) n.logger->error("deactivate: {}", s.reason());
    } catch (const std::exception& e) {
      n.logger->error("deactivate threw: {}", e.what());
    }
    n.activated = false;
  }
  for (auto it = I.nodes.rbegin(); it != I.nodes.rend(); ++it) {
    auto& n = **it;
    if (!n.configured) continue;
    try {
      if (Status s = n.instance->cleanup(); !s) n.logger->error("cleanup: {}", s.reason());
    } catch (const std::exception& e) {
      n.logger->error("cleanup threw: {}", e.what());
    }
    n.configured = false;
  }
}

void Runtime::request_stop() { impl_->stop_requested = true; }
bool Runtime::stop_requested() const { return impl_->stop_requested.load(); }
std::size_t Runtime::node_count() const { return impl_->nodes.size(); }

std::string Runtime::fault() const {
  std::lock_guard<std::mutex> lock(impl_->fault_mutex);
  return impl_->fault;
}

bool Runtime::fault_is_invalid_input() const {
  std::lock_guard<std::mutex> lock(impl_->fault_mutex);
  return impl_->fault_invalid_input;
}

std::map<std::string, ParamValue> Runtime::summary() const {
  std::lock_guard<std::mutex> lock(impl_->fault_mutex);
  return impl_->summary;
}

std::vector<NodeStats> Runtime::stats() const {
  std::vector<NodeStats> out;
  for (const auto& n : impl_->nodes) {
    NodeStats s;
    s.name = n->spec().name;
    s.plugin = n->spec().plugin;
    s.steps = n->steps.load();
    s.deadline_misses = n->misses.load();
    s.holds = n->holds.load();
    s.step_time_max_s = static_cast<double>(n->step_time_max_ns.load()) * 1e-9;
    for (const auto& p : n->inputs) s.received.push_back({p->spec().name, p->received()});
    for (const auto& p : n->outputs) s.sent.push_back({p->spec().name, p->sent()});
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace selfmotion
