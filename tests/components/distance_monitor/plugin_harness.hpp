// Drives one perception plugin in-process as the runtime would: loaded through the real plugin
// registry, parameters from its manifest's defaults plus overrides (checked with check_param),
// ports on real DDS topics (inputs read "sm/src/<port>", outputs write "sm/dut/<port>"), and the
// test's own readers and writers on the same participant. Shared by the octomap_fusion and
// distance_monitor tests.
#pragma once

#include <gtest/gtest.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <chrono>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "selfmotion/runtime/component.hpp"
#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"

namespace perception_test {

using namespace selfmotion;

inline dds_qos_t* reliable_qos(int depth) {
  dds::Qos q;
  q.depth = depth;
  return dds::make_qos(q);
}

class HarnessContext final : public Context {
 public:
  // Outputs listed in `unwired` get no DDS writer (their writes fail and are counted).
  HarnessContext(const PluginManifest& manifest, const std::map<std::string, ParamValue>& set, dds::Participant& p,
                 const std::vector<std::string>& connected, ClockMode clock, const std::vector<std::string>& unwired = {})
      : clock_(clock) {
    std::map<std::string, ParamValue> values;
    for (const auto& spec : manifest.params) {
      if (auto it = set.find(spec.name); it != set.end()) {
        const std::string why = check_param(spec, it->second);
        if (!why.empty()) throw std::invalid_argument("parameter " + spec.name + ": " + why);
        values[spec.name] = it->second;
      } else if (spec.default_value) {
        values[spec.name] = *spec.default_value;
      }
    }
    for (const auto& [k, v] : set)
      if (!manifest.find_param(k)) throw std::invalid_argument("no parameter " + k);
    params_ = Parameters(values);
    static auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    logger_ = std::make_shared<spdlog::logger>("dut", sink);
    for (const auto& port : manifest.inputs) {
      dds_entity_t reader = 0;
      if (std::find(connected.begin(), connected.end(), port.name) != connected.end()) {
        dds_qos_t* qos = reliable_qos(64);
        reader = dds_create_reader(p.get(), p.topic("sm/src/" + port.name, port.type->descriptor), qos, nullptr);
        dds_delete_qos(qos);
        entities_.emplace_back(reader);
      }
      inputs_.emplace_back(port.type->new_input(port, reader));
    }
    for (const auto& port : manifest.outputs) {
      if (std::find(unwired.begin(), unwired.end(), port.name) != unwired.end()) {
        outputs_.emplace_back(port.type->new_output(port, 0));
        continue;
      }
      dds_qos_t* qos = reliable_qos(64);
      const dds_entity_t writer = dds_create_writer(p.get(), p.topic("sm/dut/" + port.name, port.type->descriptor), qos, nullptr);
      dds_delete_qos(qos);
      entities_.emplace_back(writer);
      outputs_.emplace_back(port.type->new_output(port, writer));
    }
  }

  const std::string& node_name() const override { return name_; }
  const Parameters& params() const override { return params_; }
  std::shared_ptr<spdlog::logger> logger() const override { return logger_; }
  std::int64_t now_ns() const override { return 0; }
  ClockMode clock_mode() const override { return clock_; }
  std::string resolve_path(const std::string& path) const override {
    return path.empty() || path[0] == '/' ? path : std::string(SELFMOTION_SOURCE_DIR) + "/" + path;
  }
  std::vector<HostedPlugin> hosted_laws() const override { return {}; }
  void report(const std::string&, const ParamValue&) override {}
  void request_stop() override {}
  bool stopping() const override { return stopping_.load(); }
  void fault(const std::string& reason) override {
    std::lock_guard<std::mutex> lock(faults_mutex_);
    faults_.push_back(reason);
  }

  // The graph's stop, as a lockstep step that waits sees it.
  void set_stopping(bool s) { stopping_.store(s); }
  std::vector<std::string> faults() const {
    std::lock_guard<std::mutex> lock(faults_mutex_);
    return faults_;
  }

  // Waits until the plugin's input `name` holds at least `count` samples, read (not taken: the
  // plugin takes them); the event a test waits on before a step that needs them. The limit only
  // ends a wait that will never succeed.
  bool wait_for_input(const std::string& name, int count = 1, int timeout_ms = 30000) const {
    for (const auto& p : inputs_) {
      if (p->spec().name != name || !p->connected()) continue;
      for (int i = 0; i < timeout_ms; ++i) {
        void* samples[64] = {};
        dds_sample_info_t info[64];
        const dds_return_t n = dds_read(p->reader(), samples, info, 64, 64);
        if (n > 0) dds_return_loan(p->reader(), samples, n);
        if (n >= count) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      return false;
    }
    throw std::invalid_argument("no connected input " + name);
  }

  // The plugin's output port `name` (its sent and failed counts: events a test can wait on).
  const OutputPortBase& output_port(const std::string& name) const {
    for (const auto& p : outputs_)
      if (p->spec().name == name) return *p;
    throw std::invalid_argument("no output " + name);
  }

 protected:
  InputPortBase* find_input(const std::string& name, const MessageType& type) override {
    for (auto& p : inputs_)
      if (p->spec().name == name && p->spec().type == &type) return p.get();
    throw std::invalid_argument("no input " + name + " of that type");
  }
  OutputPortBase* find_output(const std::string& name, const MessageType& type) override {
    for (auto& p : outputs_)
      if (p->spec().name == name && p->spec().type == &type) return p.get();
    throw std::invalid_argument("no output " + name + " of that type");
  }

 private:
  std::string name_ = "dut";
  ClockMode clock_;
  Parameters params_;
  std::shared_ptr<spdlog::logger> logger_;
  std::vector<dds::Entity> entities_;
  std::vector<std::unique_ptr<InputPortBase>> inputs_;
  std::vector<std::unique_ptr<OutputPortBase>> outputs_;
  std::atomic<bool> stopping_{false};
  mutable std::mutex faults_mutex_;
  std::vector<std::string> faults_;
};

inline const PluginRegistry& registry() {
  static PluginRegistry r({std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins"});
  return r;
}

// A plugin instance with its context; configure() + activate() on start, the reverse at the end.
class Dut {
 public:
  Dut(const std::string& plugin, const std::map<std::string, ParamValue>& set, dds::Participant& p,
      const std::vector<std::string>& connected, ClockMode clock = ClockMode::kRealtime,
      const std::vector<std::string>& unwired = {})
      : library_(registry().find(plugin, PluginKind::kComponent)),
        instance_(library_, static_cast<Component*>(library_->create())),
        ctx_(library_->manifest(), set, p, connected, clock, unwired) {}
  ~Dut() { stop(); }
  Status start() {
    Status s = instance_->configure(ctx_);
    if (!s) return s;
    configured_ = true;
    return instance_->activate();
  }
  void stop() {
    if (!configured_) return;
    configured_ = false;
    instance_->deactivate();
    instance_->cleanup();
  }
  StepResult step(std::uint64_t cycle, std::int64_t time_ns = 0) {
    return instance_->step(StepInfo{time_ns, cycle, 0, false});
  }
  Component& component() { return *instance_.get(); }
  const HarnessContext& context() const { return ctx_; }
  HarnessContext& context() { return ctx_; }
  bool wait_for_input(const std::string& name, int count = 1) const { return ctx_.wait_for_input(name, count); }

 private:
  std::shared_ptr<PluginLibrary> library_;
  PluginInstance<Component> instance_;
  HarnessContext ctx_;
  bool configured_ = false;
};

// The test's writer or reader on a topic, reliable and deep.
template <class T>
class Endpoint {
 public:
  Endpoint(dds::Participant& p, const std::string& topic, bool writer) {
    const dds_entity_t t = p.topic(topic, MessageTraits<T>::type().descriptor);
    dds_qos_t* qos = reliable_qos(1000);
    entity_ = dds::Entity(writer ? dds_create_writer(p.get(), t, qos, nullptr) : dds_create_reader(p.get(), t, qos, nullptr));
    dds_delete_qos(qos);
  }
  bool write(const T& sample) { return dds_write(entity_.get(), &sample) >= 0; }
  // Calls f(const T&) for every waiting sample, oldest first; the sample's sequences are only
  // valid inside f.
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

// Waits until DDS has matched `count` readers to the writer (or the other way round); the
// limit only ends a wait that will never succeed, so it is generous (a loaded machine).
inline bool wait_matched(dds_entity_t entity, bool writer, int count = 1, int timeout_ms = 30000) {
  for (int i = 0; i < timeout_ms; ++i) {
    if (writer) {
      dds_publication_matched_status_t s;
      if (dds_get_publication_matched_status(entity, &s) == 0 && static_cast<int>(s.current_count) >= count) return true;
    } else {
      dds_subscription_matched_status_t s;
      if (dds_get_subscription_matched_status(entity, &s) == 0 && static_cast<int>(s.current_count) >= count) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

}  // namespace perception_test
