// selfmotion::testing: a Context for unit tests of components, in process, without the runtime.
// Target selfmotion::testing (library libselfmotion_testing), installed with the package:
//
//   find_package(selfmotion REQUIRED)
//   target_link_libraries(my_test PRIVATE selfmotion::testing GTest::gtest_main)
//
// TestContext is what the runtime hands a component in configure(), built from a manifest:
//   - parameters from a map over the manifest's defaults, each value checked with check_param
//     as `selfmotion validate` does (a bad value, an unknown name or a missing required one
//     throws std::invalid_argument); rules() is the manifest's cross-parameter rules over them,
//     which TestNode::configure() checks before configure() as the runtime does;
//   - the manifest's ports on DDS topics of one participant: input `p` reads
//     `<input_prefix>p` (only the inputs in `connected`: the others are unconnected, as in a
//     graph), output `p` writes `<output_prefix>p` (but those in `unwired`, whose writes fail
//     and are counted). push() writes a sample into an input, published() / take_published()
//     read what an output wrote; sent(), failed(), received() are the ports' own counts;
//   - a settable clock (now_ns) and clock mode, resolve_path against a folder, hosted laws,
//     report() kept in reported(), request_stop / fault / refuse kept (each of the three
//     marks the graph asked to stop), stopping() as the test sets it, and a logger to stderr
//     or into a string the test reads (log()).
// TestNode is a plugin instance (loaded through the real loader, or a class of the test) with
// its TestContext: configure -> activate on start(), deactivate -> cleanup on stop().
//
// DDS: the test process needs no other process; samples go from writer to reader inside the
// participant. Run such tests inside a private network namespace or with the loopback-only
// configuration participant() uses.
#pragma once

#include <dds/dds.h>
#include <spdlog/logger.h>

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "selfmotion/runtime/component.hpp"
#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"

namespace selfmotion::testing {

// A participant on `domain` with the loopback-only configuration, one per domain and process,
// made on first use and kept until the process ends.
dds::Participant& participant(std::uint32_t domain);

// Reliable, KEEP_LAST `depth`; the caller owns it (dds_delete_qos).
dds_qos_t* reliable_qos(int depth);

// A node's parameters as the graph validator resolves them: the manifest's defaults with
// `set` over them, every value checked with check_param. Throws std::invalid_argument naming
// the parameter: a value the spec refuses, a name the manifest does not declare, a required
// parameter not set.
Parameters resolve_params(const PluginManifest& manifest, const std::map<std::string, ParamValue>& set);

// Waits until DDS has matched `count` readers to the writer (or writers to the reader); the
// limit only ends a wait that will never succeed.
bool wait_matched(dds_entity_t entity, bool writer, int count = 1, int timeout_ms = 30000);

enum class LogTo { kStderr, kCapture };

struct TestContextOptions {
  std::string node_name = "dut";
  std::string graph_name = "graph";
  ClockMode clock = ClockMode::kRealtime;
  // Input p reads <input_prefix>p; output p writes <output_prefix>p (empty: "sm/<node_name>/",
  // the runtime's topic of the node's output).
  std::string input_prefix = "sm/src/";
  std::string output_prefix;
  // The inputs that get a reader; nullopt: every input.
  std::optional<std::vector<std::string>> connected;
  // Outputs without a DDS writer: their writes fail and are counted in failed().
  std::vector<std::string> unwired;
  // KEEP_LAST depth of the node's own readers and writers.
  int port_depth = 100;
  // A reader of the test on every wired output, from the start (published() reads it); off, the
  // test reads the topics with its own Endpoint.
  bool observe_outputs = true;
  // KEEP_LAST depth of the test's side: the output observers and the writers of push().
  int test_depth = 10000;
  // resolve_path: relative paths are taken from this folder (empty: left as they are).
  std::string base_dir;
  // TestNode::configure(): check the manifest's rules first, as the runtime does.
  bool check_rules = true;
  LogTo log_to = LogTo::kStderr;
  spdlog::level::level_enum log_level = spdlog::level::info;
};

class TestContext final : public Context {
 public:
  TestContext(const PluginManifest& manifest, const std::map<std::string, ParamValue>& params,
              dds::Participant& participant, TestContextOptions options = {});
  ~TestContext() override;
  TestContext(const TestContext&) = delete;
  TestContext& operator=(const TestContext&) = delete;

  // --- Context ---
  const std::string& node_name() const override { return options_.node_name; }
  const std::string& graph_name() const override { return options_.graph_name; }
  const Parameters& params() const override { return params_; }
  std::shared_ptr<spdlog::logger> logger() const override { return logger_; }
  std::int64_t now_ns() const override { return now_ns_.load(); }
  ClockMode clock_mode() const override { return clock_.load(); }
  std::string resolve_path(const std::string& path) const override;
  std::vector<HostedPlugin> hosted_laws() const override;
  void report(const std::string& key, const ParamValue& value) override;
  void request_stop() override { stop_requested_.store(true); }
  bool stopping() const override { return stopping_.load(); }
  void fault(const std::string& reason) override;
  void refuse(const std::string& reason) override;
  std::string apply_realtime_to_calling_thread() const override { return {}; }

  // --- what the test sets ---
  void set_now_ns(std::int64_t t) { now_ns_.store(t); }
  void advance_ns(std::int64_t dt) { now_ns_.fetch_add(dt); }
  void set_clock_mode(ClockMode mode) { clock_.store(mode); }
  // The graph's stop as a waiting step sees it; request_stop() and fault() do not set it.
  void set_stopping(bool s) { stopping_.store(s); }
  // A law for the node's `laws:` section, its parameters resolved against its manifest as the
  // node's are (throws std::invalid_argument alike).
  void host_law(std::shared_ptr<PluginLibrary> library, const std::map<std::string, ParamValue>& params = {});

  // --- what the test reads ---
  const PluginManifest& manifest() const { return manifest_; }
  const TestContextOptions& options() const { return options_; }
  // The manifest's rules over params() (resolve_path for the files they open): Ok or Invalid.
  Status rules() const;
  std::map<std::string, ParamValue> reported() const;
  bool stop_requested() const { return stop_requested_.load(); }
  std::vector<std::string> faults() const;
  std::vector<std::string> refusals() const;
  // Everything logged (LogTo::kCapture; empty otherwise).
  std::string log() const;

  // --- ports ---
  const InputPortBase& input_port(const std::string& name) const;
  const OutputPortBase& output_port(const std::string& name) const;
  std::uint64_t received(const std::string& input) const { return input_port(input).received(); }
  std::uint64_t sent(const std::string& output) const { return output_port(output).sent(); }
  std::uint64_t failed(const std::string& output) const { return output_port(output).failed(); }
  std::string input_topic(const std::string& input) const { return options_.input_prefix + input; }
  std::string output_topic(const std::string& output) const { return output_prefix_ + output; }

  // Writes `sample` into connected input `input` (throws std::invalid_argument for an
  // unconnected or unknown input, or another type); false when DDS refused it.
  template <class T>
  bool push(const std::string& input, const T& sample) {
    return dds_write(push_writer(input, MessageTraits<T>::type()), &sample) >= 0;
  }
  // Every sample output `output` wrote since the last call, oldest first (observe_outputs).
  // For types with sequences use take_published: their buffers are reused from one to the next.
  template <class T>
  std::vector<T> published(const std::string& output) {
    std::vector<T> out;
    take_published<T>(output, [&out](const T& s) { out.push_back(s); });
    return out;
  }
  // Calls f(const T&) for every sample output `output` wrote since the last call, oldest first;
  // the sample's sequences are valid inside f only. Returns how many.
  template <class T, class F>
  int take_published(const std::string& output, F&& f) {
    const dds_entity_t reader = observer(output, MessageTraits<T>::type());
    T sample{};
    void* ptr = &sample;
    dds_sample_info_t info;
    int n = 0;
    while (dds_take(reader, &ptr, &info, 1, 1) > 0) {
      if (!info.valid_data) continue;
      f(static_cast<const T&>(sample));
      ++n;
    }
    dds_sample_free(&sample, MessageTraits<T>::type().descriptor, DDS_FREE_CONTENTS);
    return n;
  }
  // Waits until connected input `input` holds at least `count` samples, read and not taken
  // (the component takes them): the event to wait on before a step that needs them. The limit
  // only ends a wait that will never succeed.
  bool wait_for_input(const std::string& input, int count = 1, int timeout_ms = 30000) const;

 protected:
  InputPortBase* find_input(const std::string& name, const MessageType& type) override;
  OutputPortBase* find_output(const std::string& name, const MessageType& type) override;

 private:
  dds_entity_t push_writer(const std::string& input, const MessageType& type);
  dds_entity_t observer(const std::string& output, const MessageType& type);

  PluginManifest manifest_;
  TestContextOptions options_;
  std::string output_prefix_;
  dds::Participant& participant_;
  Parameters params_;
  std::shared_ptr<std::ostringstream> log_text_;
  std::shared_ptr<spdlog::logger> logger_;
  std::atomic<std::int64_t> now_ns_{0};
  std::atomic<ClockMode> clock_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> stopping_{false};
  mutable std::mutex mutex_;  // reported_, faults_, refusals_
  std::map<std::string, ParamValue> reported_;
  std::vector<std::string> faults_, refusals_;
  struct Law {
    std::shared_ptr<PluginLibrary> library;
    Parameters params;
  };
  std::deque<Law> laws_;  // stable addresses: HostedPlugin points at the parameters
  std::vector<dds::Entity> entities_;
  std::vector<std::unique_ptr<InputPortBase>> inputs_;
  std::vector<std::unique_ptr<OutputPortBase>> outputs_;
  std::map<std::string, dds::Entity> push_writers_, observers_;
};

// A component instance with its TestContext.
class TestNode {
 public:
  // The plugin `library` (e.g. PluginRegistry::find(name, PluginKind::kComponent)).
  TestNode(std::shared_ptr<PluginLibrary> library, const std::map<std::string, ParamValue>& params,
           dds::Participant& participant, TestContextOptions options = {});
  // A component class of the test itself, with its manifest.
  TestNode(std::unique_ptr<Component> component, const PluginManifest& manifest,
           const std::map<std::string, ParamValue>& params, dds::Participant& participant,
           TestContextOptions options = {});
  ~TestNode() { stop(); }
  TestNode(const TestNode&) = delete;
  TestNode& operator=(const TestNode&) = delete;

  // The manifest's rules (options.check_rules), then the component's configure().
  Status configure();
  // configure(), then activate().
  Status start();
  // deactivate() and cleanup(), once, if configured.
  void stop();
  StepResult step(std::uint64_t cycle, std::int64_t time_ns = 0, std::int64_t period_ns = 0, bool timed_out = false) {
    return component_->step(StepInfo{time_ns, cycle, period_ns, timed_out});
  }
  bool configured() const { return configured_; }
  Component& component() { return *component_; }
  TestContext& context() { return ctx_; }
  const TestContext& context() const { return ctx_; }
  bool wait_for_input(const std::string& name, int count = 1) const { return ctx_.wait_for_input(name, count); }

 private:
  std::shared_ptr<PluginLibrary> library_;
  TestContext ctx_;  // outlives the component
  PluginInstance<Component> instance_;
  std::unique_ptr<Component> owned_;
  Component* component_ = nullptr;
  bool configured_ = false;
};

// A reader or writer of the test's own on `topic`, reliable, KEEP_LAST `depth`.
template <class T>
class Endpoint {
 public:
  Endpoint(dds::Participant& p, const std::string& topic, bool writer, int depth = 10000) {
    const dds_entity_t t = p.topic(topic, MessageTraits<T>::type().descriptor);
    dds_qos_t* qos = reliable_qos(depth);
    entity_ = dds::Entity(writer ? dds_create_writer(p.get(), t, qos, nullptr) : dds_create_reader(p.get(), t, qos, nullptr));
    dds_delete_qos(qos);
    if (!entity_) throw std::runtime_error("cannot create a DDS " + std::string(writer ? "writer" : "reader") + " on " + topic);
  }
  bool write(const T& sample) { return dds_write(entity_.get(), &sample) >= 0; }
  // Every waiting sample, oldest first (for types without sequences: see take_each).
  std::vector<T> take_all() {
    std::vector<T> out;
    T sample{};
    void* ptr = &sample;
    dds_sample_info_t info;
    while (dds_take(entity_.get(), &ptr, &info, 1, 1) > 0) {
      if (info.valid_data) out.push_back(sample);
    }
    return out;
  }
  // Calls f(const T&) for every waiting sample, oldest first; the sample's sequences are only
  // valid inside f. Returns how many.
  template <class F>
  int take_each(F&& f) {
    T sample{};
    void* ptr = &sample;
    dds_sample_info_t info;
    int n = 0;
    while (dds_take(entity_.get(), &ptr, &info, 1, 1) > 0) {
      if (!info.valid_data) continue;
      f(static_cast<const T&>(sample));
      ++n;
    }
    dds_sample_free(&sample, MessageTraits<T>::type().descriptor, DDS_FREE_CONTENTS);
    return n;
  }
  dds_entity_t get() const { return entity_.get(); }

 private:
  dds::Entity entity_;
};

}  // namespace selfmotion::testing
