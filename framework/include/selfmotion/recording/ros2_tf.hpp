// tf2_msgs/msg/TFMessage of an arm's frames in ROS 2's CDR: every frame of the model but the base,
// each as its pose in the base frame (parent: the base frame's name). The recorder's MCAP /tf
// channel and the viewer's Foxglove /tf channel carry it. Header-only, so that the recording
// library itself needs no arm library; its users link selfmotion::arm.
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <cstddef>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/recording/cdr.hpp"

namespace selfmotion::recording {

// `data` holds the forward kinematics of the pose to send (arm::forward_kinematics); writes the
// message body after `w`'s encapsulation header. Allocates nothing beyond `w`'s buffer growth.
inline void put_arm_tf_message(CdrWriter& w, const arm::ArmModel& model, const arm::ArmData& data,
                               std::int64_t stamp_ns) {
  const auto& frames = model.frames();
  w.put<std::uint32_t>(static_cast<std::uint32_t>(frames.size() - 1));
  for (std::size_t k = 1; k < frames.size(); ++k) {  // frames[0] is the base
    const arm::FrameInfo& f = frames[k];
    const Eigen::Isometry3d X_BF = data.X_BL[static_cast<std::size_t>(f.body)] * f.X_LF;
    const Eigen::Vector3d p = X_BF.translation();
    const Eigen::Quaterniond r(X_BF.rotation());
    const double p_B[3] = {p.x(), p.y(), p.z()};
    const double quat_xyzw[4] = {r.x(), r.y(), r.z(), r.w()};
    put_transform_stamped(w, stamp_ns, frames[0].name, f.name, p_B, quat_xyzw);
  }
}

}  // namespace selfmotion::recording
