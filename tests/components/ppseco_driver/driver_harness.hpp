// Driving the ppseco_driver plugin in-process as the runtime would: the library found by the real
// PluginRegistry in the build's plugin folder, a Context with validated parameters and ports on
// real DDS topics (input "command" reads "sm/ctl/command"; outputs publish on "sm/dut/<port>"),
// a log the test can read, and the test's own DDS endpoints on the same participant.
#pragma once

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "selfmotion/runtime/component.hpp"
#include "selfmotion/runtime/dds.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"

#include "../../support/udp_port.hpp"

namespace selfmotion::testing {

inline dds::Participant& participant(std::uint32_t domain) {
  static dds::Participant p(domain, dds::loopback_config_xml());
  return p;
}

inline const PluginRegistry& registry() {
  static PluginRegistry r({std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins"});
  return r;
}

inline dds_qos_t* reliable_qos(int depth) {
  dds::Qos q;
  q.depth = depth;
  return dds::make_qos(q);
}

class TestContext final : public Context {
 public:
  TestContext(const PluginManifest& manifest, const std::map<std::string, ParamValue>& set, ClockMode clock,
              dds::Participant& participant)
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
    for (const auto& [k, v] : set) {
      if (!manifest.find_param(k)) throw std::invalid_argument("no parameter " + k);
    }
    params_ = Parameters(values);
    logger_ = std::make_shared<spdlog::logger>("dut", std::make_shared<spdlog::sinks::ostream_sink_mt>(log_));
    logger_->set_level(spdlog::level::debug);
    for (const auto& port : manifest.inputs) {
      const dds_entity_t topic = participant.topic("sm/ctl/" + port.name, port.type->descriptor);
      dds_qos_t* qos = reliable_qos(100);
      const dds_entity_t reader = dds_create_reader(participant.get(), topic, qos, nullptr);
      dds_delete_qos(qos);
      entities_.emplace_back(reader);
      inputs_.emplace_back(port.type->new_input(port, reader));
    }
    for (const auto& port : manifest.outputs) {
      const dds_entity_t topic = participant.topic("sm/dut/" + port.name, port.type->descriptor);
      dds_qos_t* qos = reliable_qos(100);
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
  std::string resolve_path(const std::string& path) const override {
    if (path.empty() || path.front() == '/') return path;
    return std::string(SELFMOTION_SOURCE_DIR) + "/" + path;
  }
  std::vector<HostedPlugin> hosted_laws() const override { return {}; }
  void report(const std::string& key, const ParamValue& value) override { reported[key] = value; }
  void request_stop() override {}
  // What the driver reported with Context::fault, in order.
  void fault(const std::string& reason) override { faults.push_back(reason); }
  std::map<std::string, ParamValue> reported;
  std::vector<std::string> faults;

  std::string log() {
    logger_->flush();
    return log_.str();
  }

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
  std::string name_ = "dut";
  ClockMode clock_;
  Parameters params_;
  std::ostringstream log_;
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
    dds_qos_t* qos = reliable_qos(100000);
    entity_ = dds::Entity(writer ? dds_create_writer(p.get(), t, qos, nullptr) : dds_create_reader(p.get(), t, qos, nullptr));
    dds_delete_qos(qos);
  }
  bool write(const T& sample) { return dds_write(entity_.get(), &sample) >= 0; }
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
