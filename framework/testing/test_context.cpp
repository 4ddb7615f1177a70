#include "selfmotion/testing/test_context.hpp"

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <algorithm>
#include <chrono>
#include <thread>

namespace selfmotion::testing {

dds::Participant& participant(std::uint32_t domain) {
  static std::mutex m;
  static std::map<std::uint32_t, std::unique_ptr<dds::Participant>> participants;
  std::lock_guard<std::mutex> lock(m);
  auto& p = participants[domain];
  if (!p) p = std::make_unique<dds::Participant>(domain, dds::loopback_config_xml());
  return *p;
}

dds_qos_t* reliable_qos(int depth) {
  dds::Qos q;
  q.depth = depth;
  return dds::make_qos(q);
}

Parameters resolve_params(const PluginManifest& manifest, const std::map<std::string, ParamValue>& set) {
  std::map<std::string, ParamValue> values;
  for (const auto& spec : manifest.params) {
    if (auto it = set.find(spec.name); it != set.end()) {
      const std::string why = check_param(spec, it->second);
      if (!why.empty()) throw std::invalid_argument("parameter " + spec.name + ": " + why);
      values[spec.name] = it->second;
    } else if (spec.default_value) {
      values[spec.name] = *spec.default_value;
    } else {
      throw std::invalid_argument("parameter " + spec.name + ": required (" + to_string(spec.type) + ", " +
                                  spec.description + "), not set");
    }
  }
  for (const auto& [k, v] : set) {
    if (!manifest.find_param(k)) throw std::invalid_argument("no parameter " + k + " in " + manifest.name);
  }
  return Parameters(std::move(values));
}

bool wait_matched(dds_entity_t entity, bool writer, int count, int timeout_ms) {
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

namespace {
bool listed(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}
}  // namespace

TestContext::TestContext(const PluginManifest& manifest, const std::map<std::string, ParamValue>& params,
                         dds::Participant& participant, TestContextOptions options)
    : manifest_(manifest),
      options_(std::move(options)),
      output_prefix_(options_.output_prefix.empty() ? "sm/" + options_.node_name + "/" : options_.output_prefix),
      participant_(participant),
      params_(resolve_params(manifest_, params)),
      clock_(options_.clock) {
  for (const auto& name : options_.connected.value_or(std::vector<std::string>{})) {
    if (!manifest_.find_input(name)) throw std::invalid_argument("connected: no input " + name + " in " + manifest_.name);
  }
  for (const auto& name : options_.unwired) {
    if (!manifest_.find_output(name)) throw std::invalid_argument("unwired: no output " + name + " in " + manifest_.name);
  }
  if (options_.log_to == LogTo::kCapture) {
    log_text_ = std::make_shared<std::ostringstream>();
    logger_ = std::make_shared<spdlog::logger>(options_.node_name,
                                               std::make_shared<spdlog::sinks::ostream_sink_mt>(*log_text_));
  } else {
    static auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    logger_ = std::make_shared<spdlog::logger>(options_.node_name, sink);
  }
  logger_->set_level(options_.log_level);

  for (const auto& port : manifest_.inputs) {
    dds_entity_t reader = 0;
    if (!options_.connected || listed(*options_.connected, port.name)) {
      const dds_entity_t topic = participant_.topic(input_topic(port.name), port.type->descriptor);
      dds_qos_t* qos = reliable_qos(options_.port_depth);
      reader = dds_create_reader(participant_.get(), topic, qos, nullptr);
      dds_delete_qos(qos);
      if (reader <= 0) throw std::runtime_error("cannot create the reader of input " + port.name);
      entities_.emplace_back(reader);
    }
    inputs_.emplace_back(port.type->new_input(port, reader));
  }
  for (const auto& port : manifest_.outputs) {
    if (listed(options_.unwired, port.name)) {
      outputs_.emplace_back(port.type->new_output(port, 0));
      continue;
    }
    const dds_entity_t topic = participant_.topic(output_topic(port.name), port.type->descriptor);
    dds_qos_t* qos = reliable_qos(options_.port_depth);
    const dds_entity_t writer = dds_create_writer(participant_.get(), topic, qos, nullptr);
    dds_delete_qos(qos);
    if (writer <= 0) throw std::runtime_error("cannot create the writer of output " + port.name);
    entities_.emplace_back(writer);
    outputs_.emplace_back(port.type->new_output(port, writer));
    if (options_.observe_outputs) {
      qos = reliable_qos(options_.test_depth);
      const dds_entity_t reader = dds_create_reader(participant_.get(), topic, qos, nullptr);
      dds_delete_qos(qos);
      if (reader <= 0) throw std::runtime_error("cannot create the observer of output " + port.name);
      observers_.emplace(port.name, dds::Entity(reader));
    }
  }
}

// The ports go first, before the readers and writers they use.
TestContext::~TestContext() {
  inputs_.clear();
  outputs_.clear();
}

std::string TestContext::resolve_path(const std::string& path) const {
  if (path.empty() || path.front() == '/' || options_.base_dir.empty()) return path;
  return options_.base_dir + "/" + path;
}

std::vector<HostedPlugin> TestContext::hosted_laws() const {
  std::vector<HostedPlugin> out;
  for (const auto& law : laws_) out.push_back(HostedPlugin{law.library->manifest().name, law.library, &law.params});
  return out;
}

void TestContext::host_law(std::shared_ptr<PluginLibrary> library, const std::map<std::string, ParamValue>& params) {
  if (!library) throw std::invalid_argument("host_law: no library");
  if (library->manifest().kind != PluginKind::kControlLaw) {
    throw std::invalid_argument("host_law: " + library->manifest().name + " is not a control law");
  }
  Parameters p = resolve_params(library->manifest(), params);
  laws_.push_back(Law{std::move(library), std::move(p)});
}

void TestContext::report(const std::string& key, const ParamValue& value) {
  std::lock_guard<std::mutex> lock(mutex_);
  reported_[key] = value;
}

void TestContext::fault(const std::string& reason) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    faults_.push_back(reason);
  }
  request_stop();
}

void TestContext::refuse(const std::string& reason) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    refusals_.push_back(reason);
  }
  request_stop();
}

Status TestContext::rules() const {
  return check_param_rules(manifest_, params_, [this](const std::string& p) { return resolve_path(p); });
}

std::map<std::string, ParamValue> TestContext::reported() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return reported_;
}

std::vector<std::string> TestContext::faults() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return faults_;
}

std::vector<std::string> TestContext::refusals() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return refusals_;
}

std::string TestContext::log() const {
  if (!log_text_) return {};
  logger_->flush();
  return log_text_->str();
}

const InputPortBase& TestContext::input_port(const std::string& name) const {
  for (const auto& p : inputs_) {
    if (p->spec().name == name) return *p;
  }
  throw std::invalid_argument("no input " + name + " in " + manifest_.name);
}

const OutputPortBase& TestContext::output_port(const std::string& name) const {
  for (const auto& p : outputs_) {
    if (p->spec().name == name) return *p;
  }
  throw std::invalid_argument("no output " + name + " in " + manifest_.name);
}

InputPortBase* TestContext::find_input(const std::string& name, const MessageType& type) {
  for (auto& p : inputs_) {
    if (p->spec().name == name && p->spec().type == &type) return p.get();
  }
  throw std::invalid_argument("no input " + name + " of type " + type.name);
}

OutputPortBase* TestContext::find_output(const std::string& name, const MessageType& type) {
  for (auto& p : outputs_) {
    if (p->spec().name == name && p->spec().type == &type) return p.get();
  }
  throw std::invalid_argument("no output " + name + " of type " + type.name);
}

dds_entity_t TestContext::push_writer(const std::string& input, const MessageType& type) {
  const InputPortBase& port = input_port(input);
  if (port.spec().type != &type) {
    throw std::invalid_argument("input " + input + " is of type " + port.spec().type->name + ", not " + type.name);
  }
  if (!port.connected()) throw std::invalid_argument("input " + input + " is not connected");
  auto it = push_writers_.find(input);
  if (it == push_writers_.end()) {
    const dds_entity_t topic = participant_.topic(input_topic(input), type.descriptor);
    dds_qos_t* qos = reliable_qos(options_.test_depth);
    const dds_entity_t writer = dds_create_writer(participant_.get(), topic, qos, nullptr);
    dds_delete_qos(qos);
    if (writer <= 0) throw std::runtime_error("cannot create a writer on " + input_topic(input));
    it = push_writers_.emplace(input, dds::Entity(writer)).first;
  }
  return it->second.get();
}

dds_entity_t TestContext::observer(const std::string& output, const MessageType& type) {
  const OutputPortBase& port = output_port(output);
  if (port.spec().type != &type) {
    throw std::invalid_argument("output " + output + " is of type " + port.spec().type->name + ", not " + type.name);
  }
  auto it = observers_.find(output);
  if (it == observers_.end()) {
    throw std::invalid_argument("output " + output + " is not observed (unwired, or observe_outputs is off)");
  }
  return it->second.get();
}

bool TestContext::wait_for_input(const std::string& name, int count, int timeout_ms) const {
  const InputPortBase& p = input_port(name);
  if (!p.connected()) throw std::invalid_argument("no connected input " + name);
  for (int i = 0; i < timeout_ms; ++i) {
    void* samples[64] = {};
    dds_sample_info_t info[64];
    const dds_return_t n = dds_read(p.reader(), samples, info, 64, 64);
    if (n > 0) dds_return_loan(p.reader(), samples, n);
    if (n >= count) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

TestNode::TestNode(std::shared_ptr<PluginLibrary> library, const std::map<std::string, ParamValue>& params,
                   dds::Participant& participant, TestContextOptions options)
    : library_(std::move(library)), ctx_(library_->manifest(), params, participant, std::move(options)) {
  if (library_->manifest().kind != PluginKind::kComponent) {
    throw std::invalid_argument(library_->manifest().name + " is not a component");
  }
  instance_ = PluginInstance<Component>(library_, static_cast<Component*>(library_->create()));
  component_ = instance_.get();
}

TestNode::TestNode(std::unique_ptr<Component> component, const PluginManifest& manifest,
                   const std::map<std::string, ParamValue>& params, dds::Participant& participant,
                   TestContextOptions options)
    : ctx_(manifest, params, participant, std::move(options)), owned_(std::move(component)), component_(owned_.get()) {}

Status TestNode::configure() {
  if (ctx_.options().check_rules) {
    if (Status s = ctx_.rules(); !s) return s;
  }
  Status s = component_->configure(ctx_);
  configured_ = s.ok();
  return s;
}

Status TestNode::start() {
  Status s = configure();
  if (!s) return s;
  return component_->activate();
}

void TestNode::stop() {
  if (!configured_) return;
  configured_ = false;
  component_->deactivate();
  component_->cleanup();
}

}  // namespace selfmotion::testing
