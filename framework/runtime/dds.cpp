#include "selfmotion/runtime/dds.hpp"

#include <stdexcept>

namespace selfmotion::dds {

std::string loopback_config_xml(int max_participants) {
  // Loopback only: no traffic leaves the machine. Unicast discovery to 127.0.0.1 probes the
  // ports of participant indices 0..MaxAutoParticipantIndex, so every process on this host
  // finds every other without multicast.
  return "<CycloneDDS><Domain id=\"any\"><General>"
         "<Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>" +
         std::to_string(max_participants) +
         "</MaxAutoParticipantIndex>"
         "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
         "</Domain></CycloneDDS>";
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

Participant::~Participant() {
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
