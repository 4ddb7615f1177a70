// A thin C++ layer over Cyclone DDS's C API: RAII entities, QoS mapping, the Cyclone domain
// configuration (loopback-only by default, or written from a graph host's network settings),
// and the topic naming scheme.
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

// DDS Security (Cyclone's authentication, access-control and cryptography plugins): file paths
// of the PEM certificates and key and of the signed (S/MIME) governance and permissions files.
struct SecurityConfig {
  std::string identity_ca;           // CA that signed every participant's identity certificate
  std::string identity_certificate;  // this host's certificate
  std::string private_key;           // this host's private key
  std::string permissions_ca;        // CA that signed governance and permissions
  std::string governance;            // signed governance document (.p7s)
  std::string permissions;           // signed permissions document (.p7s)
  std::string plugin_dir;            // where libdds_security_*.so live; empty: the default
};

// The directory of Debian's cyclonedds security plugins.
inline constexpr const char* kDefaultSecurityPluginDir = "/usr/lib/x86_64-linux-gnu/libddsc0debian";

// A host's network settings (graph `hosts:` section). The defaults are the loopback-only
// configuration: interface lo, no multicast, 127.0.0.1 as the only unicast peer.
struct NetworkConfig {
  std::string interface = "lo";                    // interface name; empty: chosen by `address`
  std::string address;                             // this host's address (selects the interface)
  std::vector<std::string> peers{"127.0.0.1"};     // unicast discovery peers
  bool multicast = false;                          // SPDP and data over multicast
  int max_participants = 40;                       // participant indices probed at each peer
  std::optional<double> lease_s;                   // participant lease (liveliness of a lost host)
  std::vector<std::string> partitions;             // DDS partitions of every reader and writer
  std::optional<SecurityConfig> security;
};

// The Cyclone configuration XML for `net`. Throws std::invalid_argument when a value cannot be
// put into XML (quotes, angle brackets) or security misses a file.
std::string config_xml(const NetworkConfig& net);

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
  // As above; readers and writers made under subscriber() / publisher() join `partitions`.
  Participant(std::uint32_t domain_id, const std::string& config_xml, const std::vector<std::string>& partitions);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t get() const { return participant_.get(); }
  std::uint32_t domain_id() const { return domain_id_; }
  // Parents for readers and writers: the host's partitions (the participant when it has none).
  dds_entity_t subscriber() const { return subscriber_ ? subscriber_.get() : participant_.get(); }
  dds_entity_t publisher() const { return publisher_ ? publisher_.get() : participant_.get(); }

  // Topics are created once per name and kept for the participant's lifetime.
  dds_entity_t topic(const std::string& name, const dds_topic_descriptor_t* descriptor);

 private:
  std::uint32_t domain_id_;
  Entity domain_;
  Entity participant_;
  Entity subscriber_, publisher_;
  struct NamedTopic {
    std::string name;
    Entity topic;
  };
  std::vector<NamedTopic> topics_;
};

// Cyclone's return code as text ("DDS_RETCODE_TIMEOUT: ...").
std::string error_text(dds_return_t rc);

}  // namespace selfmotion::dds
