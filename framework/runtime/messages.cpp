#include "selfmotion/runtime/messages.hpp"

#include "selfmotion/runtime/ports.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstring>

namespace selfmotion {
namespace {

using nlohmann::json;

template <class T, std::size_t N>
json arr(const T (&a)[N]) {
  json j = json::array();
  for (const auto& v : a) j.push_back(v);
  return j;
}

json stamp(const msg::Stamp& s) { return {{"time_ns", s.time_ns}, {"cycle", s.cycle}}; }

json witness(const msg::Witness& w) {
  return {{"p_B_arm", arr(w.p_B_arm)}, {"p_B_obstacle", arr(w.p_B_obstacle)}, {"distance", w.distance},
          {"arm_part", w.arm_part}, {"obstacle_id", w.obstacle_id}};
}

json to_j(const msg::JointState& m) {
  return {{"stamp", stamp(m.stamp)}, {"q", arr(m.q)}, {"q_dot", arr(m.q_dot)},
          {"tau_measured", arr(m.tau_measured)}, {"status", arr(m.status)}, {"driver_state", m.driver_state}};
}
json to_j(const msg::JointCommand& m) {
  return {{"stamp", stamp(m.stamp)}, {"state_cycle", m.state_cycle}, {"mode", m.mode},
          {"tau", arr(m.tau)}, {"q", arr(m.q)}};
}
json to_j(const msg::CartesianReference& m) {
  return {{"stamp", stamp(m.stamp)}, {"p_B", arr(m.p_B)}, {"quat_B", arr(m.quat_B)}, {"v_B", arr(m.v_B)},
          {"w_B", arr(m.w_B)}, {"a_B", arr(m.a_B)}, {"alpha_B", arr(m.alpha_B)},
          {"progress", m.progress}, {"phase", m.phase}};
}
json to_j(const msg::JointReference& m) {
  return {{"stamp", stamp(m.stamp)}, {"q", arr(m.q)}, {"q_dot", arr(m.q_dot)}, {"q_ddot", arr(m.q_ddot)},
          {"phase", m.phase}};
}
json to_j(const msg::PointCloud& m) {
  return {{"stamp", stamp(m.stamp)}, {"p_B_sensor", arr(m.p_B_sensor)},
          {"quat_B_sensor", arr(m.quat_B_sensor)}, {"points", m.xyz._length / 3},
          {"serial", m.serial}, {"watermark_ns", m.watermark_ns}};
}
json to_j(const msg::MapUpdate& m) {
  return {{"stamp", stamp(m.stamp)}, {"resolution", m.resolution}, {"full", m.full},
          {"octree_bytes", m.octree._length}, {"watermark_ns", m.watermark_ns}};
}
json to_j(const msg::DistanceReport& m) {
  json w = json::array();
  for (std::uint32_t i = 0; i < m.count && i < 8; ++i) w.push_back(witness(m.witnesses[i]));
  return {{"stamp", stamp(m.stamp)}, {"state_cycle", m.state_cycle}, {"min_distance", m.min_distance},
          {"witnesses", w}};
}
json to_j(const msg::ControllerStatus& m) {
  json diagnostics = json::object();  // NaN (not computed) as null
  for (std::uint32_t k = 0; k < m.diagnostic_count && k < 8; ++k) {
    const double v = m.diagnostics[k].value;
    diagnostics[m.diagnostics[k].name] = std::isfinite(v) ? json(v) : json(nullptr);
  }
  return {{"stamp", stamp(m.stamp)}, {"mode", m.mode}, {"law", m.law}, {"repulsion", m.repulsion}, {"d_min", m.d_min},
          {"ee_position_error", m.ee_position_error}, {"ee_orientation_error", m.ee_orientation_error},
          {"errors", m.errors}, {"diagnostics", diagnostics}};
}
json to_j(const msg::JointPath& m) {
  json w = json::array();
  for (std::uint32_t i = 0; i < m.waypoints._length; ++i) {
    const auto& p = m.waypoints._buffer[i];
    w.push_back({{"t", p.time_from_start}, {"q", arr(p.q)}, {"q_dot", arr(p.q_dot)}});
  }
  return {{"stamp", stamp(m.stamp)}, {"id", m.id}, {"due_ns", m.due_ns}, {"watermark_ns", m.watermark_ns}, {"waypoints", w}};
}
json to_j(const msg::Health& m) {
  return {{"stamp", stamp(m.stamp)}, {"node", m.node}, {"state", m.state}, {"steps", m.steps},
          {"deadline_misses", m.deadline_misses}, {"dropped", m.dropped}, {"rejected", m.rejected},
          {"crc_errors", m.crc_errors}, {"timeouts", m.timeouts}, {"step_time_p99_s", m.step_time_p99_s}};
}
json to_j(const msg::SimTruth& m) {
  json d = json::array();
  for (std::uint32_t i = 0; i < m.count && i < 16; ++i) d.push_back(m.obstacle_distance[i]);
  return {{"stamp", stamp(m.stamp)}, {"min_distance", m.min_distance}, {"obstacle_distance", d},
          {"in_contact", m.in_contact}};
}
json to_j(const msg::NodeRequest& m) {
  return {{"id", m.id}, {"node", m.node}, {"verb", m.verb}, {"argument", m.argument}};
}
json to_j(const msg::NodeReply& m) {
  return {{"id", m.id}, {"node", m.node}, {"ok", m.ok}, {"message", m.message}};
}

template <class T>
std::string print(const void* sample) {
  return to_j(*static_cast<const T*>(sample)).dump();
}

template <class T>
InputPortBase* new_input(const PortSpec& spec, dds_entity_t reader) {
  return new InputPort<T>(spec, reader);
}

template <class T>
OutputPortBase* new_output(const PortSpec& spec, dds_entity_t writer) {
  return new OutputPort<T>(spec, writer);
}

template <class T>
MessageType entry(const dds_topic_descriptor_t& desc) {
  return MessageType{desc.m_typename, &desc,         sizeof(T),         (desc.m_flagset & DDS_TOPIC_FIXED_SIZE) != 0,
                     &print<T>,       &new_input<T>, &new_output<T>};
}

const std::array<MessageType, 13>& types() {
  static const std::array<MessageType, 13> kTypes = {
    entry<msg::JointState>(selfmotion_msgs_JointState_desc),
    entry<msg::JointCommand>(selfmotion_msgs_JointCommand_desc),
    entry<msg::CartesianReference>(selfmotion_msgs_CartesianReference_desc),
    entry<msg::PointCloud>(selfmotion_msgs_PointCloud_desc),
    entry<msg::MapUpdate>(selfmotion_msgs_MapUpdate_desc),
    entry<msg::DistanceReport>(selfmotion_msgs_DistanceReport_desc),
    entry<msg::ControllerStatus>(selfmotion_msgs_ControllerStatus_desc),
    entry<msg::JointPath>(selfmotion_msgs_JointPath_desc),
    entry<msg::Health>(selfmotion_msgs_Health_desc),
    entry<msg::SimTruth>(selfmotion_msgs_SimTruth_desc),
    entry<msg::NodeRequest>(selfmotion_msgs_NodeRequest_desc),
    entry<msg::NodeReply>(selfmotion_msgs_NodeReply_desc),
    entry<msg::JointReference>(selfmotion_msgs_JointReference_desc),
  };
  return kTypes;
}

}  // namespace

std::span<const MessageType> message_types() { return types(); }

const MessageType* find_message_type(std::string_view name) {
  for (const auto& t : types()) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

#define SELFMOTION_DEFINE_MESSAGE(CType, index) \
  const MessageType& MessageTraits<CType>::type() { return types()[index]; }
SELFMOTION_DEFINE_MESSAGE(msg::JointState, 0)
SELFMOTION_DEFINE_MESSAGE(msg::JointCommand, 1)
SELFMOTION_DEFINE_MESSAGE(msg::CartesianReference, 2)
SELFMOTION_DEFINE_MESSAGE(msg::PointCloud, 3)
SELFMOTION_DEFINE_MESSAGE(msg::MapUpdate, 4)
SELFMOTION_DEFINE_MESSAGE(msg::DistanceReport, 5)
SELFMOTION_DEFINE_MESSAGE(msg::ControllerStatus, 6)
SELFMOTION_DEFINE_MESSAGE(msg::JointPath, 7)
SELFMOTION_DEFINE_MESSAGE(msg::Health, 8)
SELFMOTION_DEFINE_MESSAGE(msg::SimTruth, 9)
SELFMOTION_DEFINE_MESSAGE(msg::NodeRequest, 10)
SELFMOTION_DEFINE_MESSAGE(msg::NodeReply, 11)
SELFMOTION_DEFINE_MESSAGE(msg::JointReference, 12)
#undef SELFMOTION_DEFINE_MESSAGE

}  // namespace selfmotion
