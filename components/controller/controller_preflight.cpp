// The controller's pre-flight: what it refuses to start from (before the first torque).
#include <cstdio>

#include "controller.hpp"
#include "selfmotion/arm/limits.hpp"

namespace selfmotion::components {

namespace {

const char* part_name(std::uint8_t part) {
  switch (part) {
    case selfmotion_msgs_kArmPartUpperArm: return "upper arm";
    case selfmotion_msgs_kArmPartForearm: return "forearm";
    case selfmotion_msgs_kArmPartArmPlane: return "arm plane (S-E-W)";
    case selfmotion_msgs_kArmPartWrist: return "wrist";
    default: return "arm (other part)";
  }
}

// Scene obstacles report their scene id; map obstacles 0x80000000 + their component number.
std::string obstacle_name(std::uint32_t id) {
  constexpr std::uint32_t kVoxelObstacleId = 0x80000000u;  // geometry::kVoxelObstacleId
  if (id >= kVoxelObstacleId) return "map obstacle " + std::to_string(id - kVoxelObstacleId);
  return "known obstacle id " + std::to_string(id);
}

}  // namespace

std::string Controller::preflight() const {
  arm::Vector7 q;
  for (int i = 0; i < arm::kDof; ++i) q[i] = state_.q[i];
  if (const std::string e = arm::joint_limit_violation(*model_, q, arm::AngleUnit::kRadians); !e.empty()) {
    return "the first measured joint state (cycle " + std::to_string(state_.stamp.cycle) + "): " + e;
  }
  if (!have_distance_) return {};
  // The nearest offending witness.
  int worst = -1;
  for (std::uint32_t i = 0; i < distance_.count; ++i) {
    const msg::Witness& w = distance_.witnesses[i];
    if ((w.distance < d_lim_ || w.distance <= 0.0) && (worst < 0 || w.distance < distance_.witnesses[worst].distance)) {
      worst = static_cast<int>(i);
    }
  }
  if (worst < 0) return {};
  const msg::Witness& w = distance_.witnesses[worst];
  char buf[320];
  if (w.distance <= 0.0) {
    std::snprintf(buf, sizeof buf,
                  "the arm starts touching or inside an obstacle: the %s reaches %s at (%.3f, %.3f, %.3f) m "
                  "(distance 0: the monitor reports no depth), d_lim = %.1f mm",
                  part_name(w.arm_part), obstacle_name(w.obstacle_id).c_str(), w.p_B_obstacle[0], w.p_B_obstacle[1],
                  w.p_B_obstacle[2], d_lim_ * 1e3);
  } else {
    std::snprintf(buf, sizeof buf,
                  "the arm starts within d_lim = %.1f mm of an obstacle: the %s is %.1f mm from %s at (%.3f, %.3f, "
                  "%.3f) m, %.1f mm inside d_lim",
                  d_lim_ * 1e3, part_name(w.arm_part), w.distance * 1e3, obstacle_name(w.obstacle_id).c_str(),
                  w.p_B_obstacle[0], w.p_B_obstacle[1], w.p_B_obstacle[2], (d_lim_ - w.distance) * 1e3);
  }
  return std::string("the first distance report (cycle ") + std::to_string(distance_.state_cycle) + "): " + buf;
}

}  // namespace selfmotion::components
