#include "mcap_recording.hpp"

#include "selfmotion/recording/cdr.hpp"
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
  const auto& frames = model_->frames();
  CdrWriter w(buffer_);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(frames.size() - 1));
  for (std::size_t k = 1; k < frames.size(); ++k) {  // frames[0] is the base
    const arm::FrameInfo& f = frames[k];
    const Eigen::Isometry3d X_BF = data_->X_BL[static_cast<std::size_t>(f.body)] * f.X_LF;
    const Eigen::Vector3d p = X_BF.translation();
    const Eigen::Quaterniond r(X_BF.rotation());
    const double p_B[3] = {p.x(), p.y(), p.z()};
    const double quat_xyzw[4] = {r.x(), r.y(), r.z(), r.w()};
    put_transform_stamped(w, m.stamp.time_ns, frames[0].name, f.name, p_B, quat_xyzw);
  }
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
