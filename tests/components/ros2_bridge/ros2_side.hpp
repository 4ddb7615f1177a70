// The ROS 2 side of the bridge's tests: a plain Cyclone DDS participant of the test's own, with
// the runtime's loopback configuration and ROS 2's default QoS, as rmw_cyclonedds_cpp would be.
#pragma once

#include <gtest/gtest.h>

#include <dds/dds.h>

#include <string>
#include <vector>

#include "selfmotion/runtime/dds.hpp"

namespace ros2_test {

// ROS 2's default QoS (reliable, keep last `depth`, volatile), XCDR1 as rmw_cyclonedds_cpp sets.
inline dds_qos_t* ros2_qos(int depth = 10) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, xcdr1);
  return q;
}

struct Ros2Side {
  explicit Ros2Side(dds_domainid_t domain_id) {
    const std::string xml = selfmotion::dds::loopback_config_xml();
    domain = dds_create_domain(domain_id, xml.c_str());
    participant = dds_create_participant(domain_id, nullptr, nullptr);
  }
  ~Ros2Side() {
    if (participant > 0) dds_delete(participant);
    if (domain > 0) dds_delete(domain);
  }
  Ros2Side(const Ros2Side&) = delete;
  Ros2Side& operator=(const Ros2Side&) = delete;

  // A reader or writer of `name` with ROS 2's default QoS of `depth`.
  dds_entity_t endpoint(const dds_topic_descriptor_t* desc, const char* name, int depth, bool writer) const {
    const dds_entity_t topic = dds_create_topic(participant, desc, name, nullptr, nullptr);
    EXPECT_GT(topic, 0) << name << ": " << dds_strretcode(topic);
    dds_qos_t* q = ros2_qos(depth);
    const dds_entity_t e =
        writer ? dds_create_writer(participant, topic, q, nullptr) : dds_create_reader(participant, topic, q, nullptr);
    dds_delete_qos(q);
    EXPECT_GT(e, 0) << name << ": " << dds_strretcode(e);
    return e;
  }
  // Waits until one of `conditions` (an entity's enabled status, a read condition) triggers or
  // `timeout_s` passes; true when one did.
  bool wait(const std::vector<dds_entity_t>& conditions, double timeout_s) const {
    const dds_entity_t ws = dds_create_waitset(participant);
    for (auto c : conditions) dds_waitset_attach(ws, c, c);
    const dds_return_t n = dds_waitset_wait(ws, nullptr, 0, static_cast<dds_duration_t>(DDS_SECS(1) * timeout_s));
    dds_delete(ws);
    return n > 0;
  }

  dds_entity_t domain = 0;
  dds_entity_t participant = 0;
};

}  // namespace ros2_test
