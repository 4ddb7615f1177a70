// A Context for driving one plugin instance in-process, as the runtime would: parameters from the
// manifest's defaults plus overrides (checked with the validator's own check_param), ports on
// real DDS topics. Inputs listed as connected read "sm/src/<port>"; the others are unconnected.
// Outputs publish on "sm/dut/<port>". Tests write and read those topics with their own
// endpoints on the same Participant.
#pragma once

#include <gtest/gtest.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "selfmotion/runtime/component.hpp"
#include "selfmotion/runtime/dds.hpp"

namespace selfmotion::testing {

inline dds_qos_t* deep_reliable_qos(int depth) {
  dds::Qos q;
  q.depth = depth;
  return dds::make_qos(q);
}

class TestContext final : public Context {
 public:
  TestContext(const PluginManifest& manifest, const std::map<std::string, ParamValue>& set, ClockMode clock,
              dds::Participant& participant, const std::vector<std::string>& connected = {})
      : name_("dut"), clock_(clock) {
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
    for (const auto& [k, v] : set) {
      if (!manifest.find_param(k)) throw std::invalid_argument("no parameter " + k);
    }
    params_ = Parameters(values);
    static auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    logger_ = std::make_shared<spdlog::logger>("dut", sink);
    for (const auto& port : manifest.inputs) {
      dds_entity_t reader = 0;
      if (std::find(connected.begin(), connected.end(), port.name) != connected.end()) {
        const dds_entity_t topic = participant.topic("sm/src/" + port.name, port.type->descriptor);
        dds_qos_t* qos = deep_reliable_qos(100);
        reader = dds_create_reader(participant.get(), topic, qos, nullptr);
        dds_delete_qos(qos);
        entities_.emplace_back(reader);
      }
      inputs_.emplace_back(port.type->new_input(port, reader));
    }
    for (const auto& port : manifest.outputs) {
      const dds_entity_t topic = participant.topic("sm/dut/" + port.name, port.type->descriptor);
      dds_qos_t* qos = deep_reliable_qos(100);
      const dds_entity_t writer = dds_create_writer(participant.get(), topic, qos, nullptr);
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
  std::string resolve_path(const std::string& path) const override { return path; }
  std::vector<HostedPlugin> hosted_laws() const override { return {}; }
  // Summary values, kept for inspection.
  void report(const std::string& key, const ParamValue& value) override { reported[key] = value; }
  std::map<std::string, ParamValue> reported;
  void request_stop() override { stop_requested = true; }
  bool stop_requested = false;

 protected:
  InputPortBase* find_input(const std::string& name, const MessageType& type) override {
    for (auto& p : inputs_) {
      if (p->spec().name == name && p->spec().type == &type) return p.get();
    }
    throw std::invalid_argument("no input " + name + " of that type");
  }
  OutputPortBase* find_output(const std::string& name, const MessageType& type) override {
    for (auto& p : outputs_) {
      if (p->spec().name == name && p->spec().type == &type) return p.get();
    }
    throw std::invalid_argument("no output " + name + " of that type");
  }

 private:
  std::string name_;
  ClockMode clock_;
  Parameters params_;
  std::shared_ptr<spdlog::logger> logger_;
  std::vector<dds::Entity> entities_;
  std::vector<std::unique_ptr<InputPortBase>> inputs_;
  std::vector<std::unique_ptr<OutputPortBase>> outputs_;
};

// A reader or writer of type T on `topic`, owned by the test.
template <class T>
class Endpoint {
 public:
  Endpoint(dds::Participant& p, const std::string& topic, bool writer) {
    const dds_entity_t t = p.topic(topic, MessageTraits<T>::type().descriptor);
    dds_qos_t* qos = deep_reliable_qos(10000);
    entity_ = dds::Entity(writer ? dds_create_writer(p.get(), t, qos, nullptr) : dds_create_reader(p.get(), t, qos, nullptr));
    dds_delete_qos(qos);
  }
  bool write(const T& sample) { return dds_write(entity_.get(), &sample) >= 0; }
  // Every waiting sample, oldest first.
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

 private:
  dds::Entity entity_;
};

}  // namespace selfmotion::testing
