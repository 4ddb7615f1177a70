// A thin C++ layer over Cyclone DDS's C API: RAII entities, QoS mapping, the loopback-only
// domain configuration, and the topic naming scheme.
//
// Topic names: the output port `port` of node `node` publishes on "sm/<node>/<port>"; runtime
// services use "sm/_<service>". Every reader of a connection subscribes to its source's topic.
//
// Thread safety: Cyclone's entity calls are thread-safe; one Participant per process.
#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace selfmotion::dds {

// The Cyclone configuration the runtime uses unless the graph's hosts: section says otherwise:
// loopback interface only, no multicast, 127.0.0.1 as the only peer, participant index auto.
std::string loopback_config_xml(int max_participants = 40);

// Owns one DDS entity handle; deleting it deletes its children.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { reset(); }
  Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t get() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }
  void reset();

 private:
  dds_entity_t handle_ = 0;
};

enum class Reliability { kReliable, kBestEffort };

struct Qos {
  Reliability reliability = Reliability::kReliable;
  int depth = 1;                           // KEEP_LAST depth
  std::optional<double> deadline_s;        // offered (writer) / requested (reader) deadline
  std::optional<double> liveliness_s;      // automatic liveliness lease
  bool transient_local = false;            // late joiners get the last sample
};

// Builds a dds_qos_t for q; the caller owns it (dds_delete_qos).
dds_qos_t* make_qos(const Qos& q);

std::string topic_name(std::string_view node, std::string_view port);

// Creates (once per process) the Cyclone domain `domain_id` with `config_xml`, then a
// participant in it. Throws std::runtime_error with Cyclone's message on failure.
class Participant {
 public:
  Participant(std::uint32_t domain_id, const std::string& config_xml);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t get() const { return participant_.get(); }
  std::uint32_t domain_id() const { return domain_id_; }

  // Topics are created once per name and kept for the participant's lifetime.
  dds_entity_t topic(const std::string& name, const dds_topic_descriptor_t* descriptor);

 private:
  std::uint32_t domain_id_;
  Entity domain_;
  Entity participant_;
  struct NamedTopic {
    std::string name;
    Entity topic;
  };
  std::vector<NamedTopic> topics_;
};

// Cyclone's return code as text ("DDS_RETCODE_TIMEOUT: ...").
std::string error_text(dds_return_t rc);

}  // namespace selfmotion::dds
