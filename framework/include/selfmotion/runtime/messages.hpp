// The message types components exchange: the C structs idlc generates from
// framework/msgs/selfmotion_msgs.idl, with a registry that maps each IDL type name to its DDS
// descriptor, so the graph validator can check port types and `selfmotion echo` can print any
// topic without knowing its type at compile time.
#pragma once

#include <cstddef>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <string_view>

#include <dds/dds.h>

#include "selfmotion_msgs.h"

namespace selfmotion {

// Short C++ names for the generated C types.
namespace msg {
using Stamp = selfmotion_msgs_Stamp;
using JointState = selfmotion_msgs_JointState;
using JointCommand = selfmotion_msgs_JointCommand;
using CartesianReference = selfmotion_msgs_CartesianReference;
using JointReference = selfmotion_msgs_JointReference;
using PointCloud = selfmotion_msgs_PointCloud;
using MapUpdate = selfmotion_msgs_MapUpdate;
using Witness = selfmotion_msgs_Witness;
using DistanceReport = selfmotion_msgs_DistanceReport;
using Diagnostic = selfmotion_msgs_Diagnostic;
using ControllerStatus = selfmotion_msgs_ControllerStatus;
using JointPath = selfmotion_msgs_JointPath;
using Health = selfmotion_msgs_Health;
using SimTruth = selfmotion_msgs_SimTruth;
using NodeRequest = selfmotion_msgs_NodeRequest;
using NodeReply = selfmotion_msgs_NodeReply;
inline constexpr int kJoints = 7;
}  // namespace msg

class InputPortBase;
class OutputPortBase;
struct PortSpec;

struct MessageType {
  const char* name;                          // IDL name, e.g. "selfmotion::msgs::JointState"
  const dds_topic_descriptor_t* descriptor;  // from idlc
  std::size_t size;                          // sizeof the C struct
  bool fixed_size;                           // no sequences or unbounded strings inside
  std::string (*to_json)(const void* sample);
  // Typed port objects for this message type (the runtime binds ports knowing only the name).
  InputPortBase* (*new_input)(const PortSpec& spec, dds_entity_t reader);
  OutputPortBase* (*new_output)(const PortSpec& spec, dds_entity_t writer);
};

// Every registered type, and lookup by IDL name (nullptr when unknown).
std::span<const MessageType> message_types();
const MessageType* find_message_type(std::string_view name);

// Compile-time link from a C struct to its registry entry.
template <class T>
struct MessageTraits;

#define SELFMOTION_DECLARE_MESSAGE(CType)                      \
  template <>                                                  \
  struct MessageTraits<CType> {                                \
    static const MessageType& type();                          \
  };
SELFMOTION_DECLARE_MESSAGE(msg::JointState)
SELFMOTION_DECLARE_MESSAGE(msg::JointCommand)
SELFMOTION_DECLARE_MESSAGE(msg::CartesianReference)
SELFMOTION_DECLARE_MESSAGE(msg::PointCloud)
SELFMOTION_DECLARE_MESSAGE(msg::MapUpdate)
SELFMOTION_DECLARE_MESSAGE(msg::DistanceReport)
SELFMOTION_DECLARE_MESSAGE(msg::ControllerStatus)
SELFMOTION_DECLARE_MESSAGE(msg::JointPath)
SELFMOTION_DECLARE_MESSAGE(msg::Health)
SELFMOTION_DECLARE_MESSAGE(msg::SimTruth)
SELFMOTION_DECLARE_MESSAGE(msg::NodeRequest)
SELFMOTION_DECLARE_MESSAGE(msg::NodeReply)
SELFMOTION_DECLARE_MESSAGE(msg::JointReference)
#undef SELFMOTION_DECLARE_MESSAGE

// The slot of a status's diagnostic `name` (psi, x_N, ...), or -1 when the status has none. A
// controller keeps its slots for a run: a reader looks a name up once and checks the slot's name
// after that (diagnostic_at). No allocation: fine on a real-time path.
inline int find_diagnostic(const msg::ControllerStatus& s, std::string_view name) noexcept {
  const std::uint32_t n = s.diagnostic_count < 8 ? s.diagnostic_count : 8;
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::string_view have(s.diagnostics[k].name, strnlen(s.diagnostics[k].name, sizeof(s.diagnostics[k].name)));
    if (have == name) return static_cast<int>(k);
  }
  return -1;
}
// The value of diagnostic `name`, NaN when the status has none (or the law left it unset).
inline double diagnostic_value(const msg::ControllerStatus& s, std::string_view name) noexcept {
  const int k = find_diagnostic(s, name);
  return k < 0 ? std::numeric_limits<double>::quiet_NaN() : s.diagnostics[k].value;
}

// Copies a bounded C string field (char[N]) from a string, truncating; always terminated.
template <std::size_t N>
void copy_bounded(char (&dst)[N], std::string_view src) {
  const std::size_t n = src.size() < N - 1 ? src.size() : N - 1;
  for (std::size_t i = 0; i < n; ++i) dst[i] = src[i];
  dst[n] = '\0';
}

}  // namespace selfmotion
