#include "selfmotion/runtime/dds.hpp"

#include <cmath>
#include <stdexcept>

namespace selfmotion::dds {

namespace {

// Values go into attributes and elements verbatim: refuse what would break the XML.
const std::string& xml_safe(const std::string& value, const char* what) {
  if (value.find_first_of("<>&\"'") != std::string::npos) {
    throw std::invalid_argument(std::string(what) + ": expected no <, >, &, or quotes, got '" + value + "'");
  }
  return value;
}

std::string file_uri(const std::string& path, const char* what) {
  if (path.empty()) throw std::invalid_argument(std::string("security: ") + what + " is required");
  return "file:" + xml_safe(path, what);
}

std::string security_xml(const SecurityConfig& s) {
  const std::string dir = s.plugin_dir.empty() ? std::string(kDefaultSecurityPluginDir) : xml_safe(s.plugin_dir, "plugin_dir");
  auto library = [&](const char* name, const char* init, const char* fini) {
    return "<Library path=\"" + dir + "/libdds_security_" + name + ".so\" initFunction=\"" + init +
           "\" finalizeFunction=\"" + fini + "\"/>";
  };
  return "<Security><Authentication>" + library("auth", "init_authentication", "finalize_authentication") +
         "<IdentityCA>" + file_uri(s.identity_ca, "identity_ca") + "</IdentityCA>"
         "<IdentityCertificate>" + file_uri(s.identity_certificate, "certificate") + "</IdentityCertificate>"
         "<PrivateKey>" + file_uri(s.private_key, "private_key") + "</PrivateKey></Authentication>"
         "<AccessControl>" + library("ac", "init_access_control", "finalize_access_control") +
         "<PermissionsCA>" + file_uri(s.permissions_ca, "permissions_ca") + "</PermissionsCA>"
         "<Governance>" + file_uri(s.governance, "governance") + "</Governance>"
         "<Permissions>" + file_uri(s.permissions, "permissions") + "</Permissions></AccessControl>"
         "<Cryptographic>" + library("crypto", "init_crypto", "finalize_crypto") + "</Cryptographic></Security>";
}

}  // namespace

std::string config_xml(const NetworkConfig& net) {
  std::string xml = "<CycloneDDS><Domain id=\"any\"><General>";
  if (!net.interface.empty()) {
    xml += "<Interfaces><NetworkInterface name=\"" + xml_safe(net.interface, "interface") + "\"/></Interfaces>";
  } else if (!net.address.empty()) {
    xml += "<Interfaces><NetworkInterface address=\"" + xml_safe(net.address, "address") + "\"/></Interfaces>";
  }
  xml += std::string("<AllowMulticast>") + (net.multicast ? "true" : "false") + "</AllowMulticast></General>";
  // Unicast discovery probes the ports of participant indices 0..MaxAutoParticipantIndex at
  // every peer, so every process of every host finds every other without multicast.
  xml += "<Discovery>";
  if (net.lease_s) {
    // Announcing four times per lease finds a host again soon after a cut longer than its lease.
    xml += "<LeaseDuration>" + std::to_string(std::llround(*net.lease_s * 1e3)) + "ms</LeaseDuration>"
           "<SPDPInterval>" + std::to_string(std::llround(*net.lease_s * 250)) + "ms</SPDPInterval>";
  }
  xml += "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>" + std::to_string(net.max_participants) +
         "</MaxAutoParticipantIndex>";
  if (!net.peers.empty()) {
    xml += "<Peers>";
    for (const auto& p : net.peers) xml += "<Peer address=\"" + xml_safe(p, "peer") + "\"/>";
    xml += "</Peers>";
  }
  xml += "</Discovery>";
  if (net.security) xml += security_xml(*net.security);
  return xml + "</Domain></CycloneDDS>";
}

std::string loopback_config_xml(int max_participants) {
  NetworkConfig net;
  net.max_participants = max_participants;
  return config_xml(net);
}

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    reset();
    handle_ = other.handle_;
    other.handle_ = 0;
  }
  return *this;
}

void Entity::reset() {
  if (handle_ > 0) dds_delete(handle_);
  handle_ = 0;
}

dds_qos_t* make_qos(const Qos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, q.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                                    : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.depth);
  if (q.deadline_s) dds_qset_deadline(qos, static_cast<dds_duration_t>(*q.deadline_s * 1e9));
  if (q.liveliness_s) {
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, static_cast<dds_duration_t>(*q.liveliness_s * 1e9));
  }
  dds_qset_durability(qos, q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  return qos;
}

std::string topic_name(std::string_view node, std::string_view port) {
  return "sm/" + std::string(node) + "/" + std::string(port);
}

std::string error_text(dds_return_t rc) {
  return std::string(dds_strretcode(rc)) + " (" + std::to_string(rc) + ")";
}

Participant::Participant(std::uint32_t domain_id, const std::string& config_xml) : domain_id_(domain_id) {
  const dds_entity_t domain = dds_create_domain(domain_id, config_xml.c_str());
  // An existing domain of this id in the process is reused (it was made with our config).
  if (domain < 0 && domain != DDS_RETCODE_PRECONDITION_NOT_MET) {
    throw std::runtime_error("DDS: cannot create domain " + std::to_string(domain_id) + ": " + error_text(domain));
  }
  if (domain > 0) domain_ = Entity(domain);
  const dds_entity_t participant = dds_create_participant(domain_id, nullptr, nullptr);
  if (participant < 0) {
    throw std::runtime_error("DDS: cannot create participant in domain " + std::to_string(domain_id) + ": " +
                             error_text(participant));
  }
  participant_ = Entity(participant);
}

Participant::Participant(std::uint32_t domain_id, const std::string& config_xml,
                         const std::vector<std::string>& partitions)
    : Participant(domain_id, config_xml) {
  if (partitions.empty()) return;
  std::vector<const char*> names;
  for (const auto& p : partitions) names.push_back(p.c_str());
  dds_qos_t* qos = dds_create_qos();
  dds_qset_partition(qos, static_cast<uint32_t>(names.size()), names.data());
  const dds_entity_t sub = dds_create_subscriber(participant_.get(), qos, nullptr);
  const dds_entity_t pub = dds_create_publisher(participant_.get(), qos, nullptr);
  dds_delete_qos(qos);
  if (sub < 0 || pub < 0) throw std::runtime_error("DDS: cannot join partitions: " + error_text(sub < 0 ? sub : pub));
  subscriber_ = Entity(sub);
  publisher_ = Entity(pub);
}

Participant::~Participant() {
  subscriber_.reset();
  publisher_.reset();
  topics_.clear();
  participant_.reset();
  domain_.reset();
}

dds_entity_t Participant::topic(const std::string& name, const dds_topic_descriptor_t* descriptor) {
  for (const auto& t : topics_) {
    if (t.name == name) return t.topic.get();
  }
  const dds_entity_t topic = dds_create_topic(participant_.get(), descriptor, name.c_str(), nullptr, nullptr);
  if (topic < 0) throw std::runtime_error("DDS: cannot create topic '" + name + "': " + error_text(topic));
  topics_.push_back({name, Entity(topic)});
  return topic;
}

}  // namespace selfmotion::dds
