#include "mcap_recording.hpp"

#include "selfmotion/recording/cdr.hpp"
#include "selfmotion/recording/ros2_tf.hpp"
#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion_msgs_idl_text.hpp"  // kSelfmotionMsgsIdl, generated from the IDL at build time

namespace selfmotion::recorder {

McapRecording::McapRecording(std::shared_ptr<const arm::ArmModel> model) : model_(std::move(model)) {
  if (model_) {
    data_ = std::make_unique<arm::ArmData>(*model_);
    for (const arm::JointInfo& j : model_->joints()) joint_names_.push_back(j.name);
  }
}

McapRecording::~McapRecording() = default;

std::string McapRecording::open(const std::string& path) {
  path_ = path;
  return writer_.open(path);
}

std::uint16_t McapRecording::schema(const std::string& name, const std::string& encoding) {
  for (const auto& [n, id] : schemas_) {
    if (n == name) return id;
  }
  std::string_view text;
  if (encoding == "omgidl") text = kSelfmotionMsgsIdl;
  else if (name == "sensor_msgs/msg/JointState") text = kRosJointStateDefinition;
  else text = kRosTfMessageDefinition;
  const std::uint16_t id = writer_.add_schema(name, encoding, text);
  schemas_.emplace_back(name, id);
  return id;
}

void McapRecording::add_joint_state_channels(std::uint16_t (&channels)[3]) {
  if (!model_) return;
  channels[1] = writer_.add_channel(schema("sensor_msgs/msg/JointState", "ros2msg"), "/joint_states", "cdr");
  channels[2] = writer_.add_channel(schema("tf2_msgs/msg/TFMessage", "ros2msg"), "/tf", "cdr");
}

void McapRecording::write_joint_state(const std::uint16_t (&channels)[3], std::uint64_t t, const msg::JointState& m) {
  if (!model_) return;
  encode_ros_joint_state(buffer_, m, joint_names_);
  writer_.write_message(channels[1], t, t, buffer_.data(), buffer_.size());

  arm::Vector7 q;
  for (int i = 0; i < 7; ++i) q[i] = m.q[i];
  arm::forward_kinematics(*model_, *data_, q);
  CdrWriter w(buffer_);
  put_arm_tf_message(w, *model_, *data_, m.stamp.time_ns);
  writer_.write_message(channels[2], t, t, buffer_.data(), buffer_.size());
}

std::string McapRecording::close(bool& ok) {
  ok = true;
  if (!writer_.is_open()) return {};
  const std::uint64_t n = writer_.message_count();
  if (std::string e = writer_.close(); !e.empty()) {
    ok = false;
    return e;
  }
  return "recording.mcap: " + std::to_string(n) + " messages -> " + path_;
}

}  // namespace selfmotion::recorder
