// RobotDescription: what the simulation stand-ins read about the robot besides the scene: the
// URDF text (for MuJoCo), the project's ArmModel of it (joint limits, frames), and the link
// capsules from the robot's geometry file when there is one (the same file the distance
// monitor reads, docs/PERCEPTION.md), else one capsule per link of a given radius.
//
// Loading allocates and throws std::runtime_error with the file and the reason. Not real-time.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "selfmotion/arm/model.hpp"
#include "selfmotion/sim/sim_model.hpp"

namespace selfmotion::sim {

struct JointLimits {
  double lower = -3.0, upper = 3.0;  // [rad]
  double velocity = 2.0;             // [rad/s]
  double effort = 100.0;             // [N m]
};

struct RobotDescription {
  std::string urdf_path;
  std::string urdf_xml;
  std::shared_ptr<const arm::ArmModel> arm;
  std::array<JointLimits, kArmJoints> limits{};
  std::string geometry_path;          // empty: no geometry file, capsules of link_radius
  std::vector<CapsuleSpec> capsules;  // from the geometry file
};

// The URDF is `urdf` when given, else the scene's robot.urdf. The geometry file is `geometry`
// when given ("none": never), else <urdf folder>/<robot name>.geometry.yaml when it exists.
RobotDescription load_robot(const std::string& urdf, const scene::Scene& scene, const std::string& geometry);

// A geometry file's capsules as segments fixed in one link each. A capsule between points of
// two bodies goes to the body in which both points stay put for every joint motion (an S-E
// segment is rigid in the upper arm although S and E sit on different bodies); throws when no
// such body exists.
std::vector<CapsuleSpec> capsules_from_geometry_file(const std::string& path, const arm::ArmModel& model);

// The simulated world of a robot and a scene; options.capsules comes from the description.
std::shared_ptr<const SimModel> build_model(const RobotDescription& robot, const scene::Scene& scene,
                                            ModelOptions options);

// The scene file at `path` (relative to the working folder); empty path: no obstacles, the base
// at the world origin. Throws scene::SceneError.
scene::Scene load_scene_or_empty(const std::string& path);

}  // namespace selfmotion::sim
