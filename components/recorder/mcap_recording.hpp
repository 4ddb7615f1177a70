// The recorder's MCAP file, <output_dir>/recording.mcap, beside the CSVs (parameter mcap: true).
//
// Channels (one schema per type):
//  - /joint_states  sensor_msgs/msg/JointState (cdr, ros2msg) from the joint_state input: stamp,
//    frame_id "", the URDF's joint names, position q, velocity q_dot, effort tau_measured;
//  - /tf            tf2_msgs/msg/TFMessage (cdr, ros2msg) from the joint_state input: every URDF
//    link in the base frame (forward kinematics of q), child_frame_id = link, frame_id = base;
//  - /selfmotion/<port>  for every recorded input, joint_state included (it has the status bits):
//    the selfmotion message itself (cdr as Cyclone writes it, omgidl: the text of
//    selfmotion_msgs.idl, schema name e.g. selfmotion::msgs::ControllerStatus).
// log_time = publish_time = the sample's stamp (simulated time in lockstep). The recorder writes a
// message for exactly the samples it writes a CSV row for, so the counts agree per port.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "selfmotion/recording/cyclone_cdr.hpp"
#include "selfmotion/recording/mcap_writer.hpp"
#include "selfmotion/runtime/messages.hpp"

namespace selfmotion::arm {
class ArmModel;
struct ArmData;
}  // namespace selfmotion::arm

namespace selfmotion::recorder {

// The MCAP file, CDR and Cyclone's serialisation are the framework's recording format.
using namespace selfmotion::recording;

class McapRecording {
 public:
  // `model`: the arm, for the joint names and /tf; nullptr when no joint_state is recorded.
  explicit McapRecording(std::shared_ptr<const arm::ArmModel> model);
  ~McapRecording();

  std::string open(const std::string& path);

  // The channels of one input port; call for every port before the first write.
  template <class T>
  void add_port(const std::string& port, std::uint16_t (&channels)[3]) {
    const MessageType& type = MessageTraits<T>::type();
    channels[0] = writer_.add_channel(schema(type.name, "omgidl"), "/selfmotion/" + port, "cdr");
    if constexpr (std::is_same_v<T, msg::JointState>) add_joint_state_channels(channels);
  }

  template <class T>
  void write(const std::uint16_t (&channels)[3], const T& m) {
    const std::uint64_t t = m.stamp.time_ns < 0 ? 0 : static_cast<std::uint64_t>(m.stamp.time_ns);
    cyclone_cdr(buffer_, *MessageTraits<T>::type().descriptor, &m);
    writer_.write_message(channels[0], t, t, buffer_.data(), buffer_.size());
    if constexpr (std::is_same_v<T, msg::JointState>) write_joint_state(channels, t, m);
  }

  // Summary for the log ("recording.mcap: N messages on C channels -> path"), or the error.
  std::string close(bool& ok);

 private:
  std::uint16_t schema(const std::string& name, const std::string& encoding);
  void add_joint_state_channels(std::uint16_t (&channels)[3]);
  void write_joint_state(const std::uint16_t (&channels)[3], std::uint64_t t, const msg::JointState& m);

  McapWriter writer_;
  std::string path_;
  std::shared_ptr<const arm::ArmModel> model_;
  std::unique_ptr<arm::ArmData> data_;
  std::vector<std::string> joint_names_;
  std::vector<std::pair<std::string, std::uint16_t>> schemas_;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace selfmotion::recorder
