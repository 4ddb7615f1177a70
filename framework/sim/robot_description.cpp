#include "selfmotion/sim/robot_description.hpp"

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/geometry/arm_geometry.hpp"

namespace selfmotion::sim {
namespace {

namespace fs = std::filesystem;

std::string read_text(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(what + " '" + path + "': cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string link_of_body(const arm::ArmModel& model, int body) {
  return body == 0 ? model.base().name : model.joints()[body - 1].child_link;
}

// Poses of every body at a few joint states: q = 0 first, then random ones within the limits.
std::vector<std::array<Eigen::Isometry3d, arm::kDof + 1>> sample_poses(const arm::ArmModel& model) {
  arm::ArmData data(model);
  std::mt19937 rng(7);
  std::vector<std::array<Eigen::Isometry3d, arm::kDof + 1>> out;
  for (int s = 0; s < 9; ++s) {
    arm::Vector7 q = arm::Vector7::Zero();
    for (int j = 0; s > 0 && j < arm::kDof; ++j) {
      const auto& joint = model.joints()[j];
      const double lo = std::isfinite(joint.lower) ? joint.lower : -M_PI;
      const double hi = std::isfinite(joint.upper) ? joint.upper : M_PI;
      q[j] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    arm::forward_kinematics(model, data, q);
    out.push_back(data.X_BL);
  }
  return out;
}

}  // namespace

std::vector<CapsuleSpec> capsules_from_geometry_file(const std::string& path, const arm::ArmModel& model) {
  geometry::ArmGeometry g;
  try {
    g = geometry::load_arm_geometry(path, model);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("geometry file: ") + e.what());
  }
  const auto poses = sample_poses(model);
  std::vector<CapsuleSpec> out;
  for (const auto& c : g.capsules) {
    const int lo = std::min(c.from.body, c.to.body), hi = std::max(c.from.body, c.to.body);
    bool placed = false;
    for (int k = lo; k <= hi && !placed; ++k) {
      if (k > 0 && model.bodies()[k].mass <= 0.0) continue;  // MuJoCo merges massless moving links away
      const auto in_k = [&](const geometry::BodyPoint& p, const auto& X) { return X[k].inverse() * (X[p.body] * p.p_L); };
      const Eigen::Vector3d from0 = in_k(c.from, poses[0]), to0 = in_k(c.to, poses[0]);
      bool rigid = true;
      for (const auto& X : poses) {
        rigid = rigid && (in_k(c.from, X) - from0).norm() < 1e-9 && (in_k(c.to, X) - to0).norm() < 1e-9;
      }
      if (!rigid) continue;
      out.push_back({link_of_body(model, k), from0, to0, c.radius});
      placed = true;
    }
    if (!placed) {
      throw std::runtime_error("geometry file '" + path + "': capsule '" + c.name +
                               "' is not rigid in any one link, the simulator cannot attach it");
    }
  }
  return out;
}

RobotDescription load_robot(const std::string& urdf, const scene::Scene& scene, const std::string& geometry) {
  RobotDescription r;
  r.urdf_path = urdf.empty() ? scene.robot.urdf : urdf;
  if (r.urdf_path.empty()) {
    throw std::runtime_error("no robot: set the urdf parameter or name one in the scene's robot.urdf");
  }
  r.urdf_xml = read_text(r.urdf_path, "urdf");
  try {
    r.arm = std::make_shared<const arm::ArmModel>(arm::ArmModel::from_urdf_string(r.urdf_xml));
  } catch (const std::exception& e) {
    throw std::runtime_error("urdf '" + r.urdf_path + "': " + e.what());
  }
  if (r.arm->dof() != kArmJoints) {
    throw std::runtime_error("urdf '" + r.urdf_path + "': expected 7 moving joints (PPSeCo has 7), got " +
                             std::to_string(r.arm->dof()));
  }
  for (int j = 0; j < kArmJoints; ++j) {
    const auto& joint = r.arm->joints()[j];
    r.limits[j] = {joint.lower, joint.upper, joint.velocity, joint.effort};
  }
  if (geometry == "none") return r;
  if (!geometry.empty()) {
    r.geometry_path = geometry;
  } else {
    const fs::path candidate = fs::path(r.urdf_path).parent_path() / (r.arm->name() + ".geometry.yaml");
    if (fs::exists(candidate)) r.geometry_path = candidate.string();
  }
  if (!r.geometry_path.empty()) r.capsules = capsules_from_geometry_file(r.geometry_path, *r.arm);
  return r;
}

std::shared_ptr<const SimModel> build_model(const RobotDescription& robot, const scene::Scene& scene,
                                            ModelOptions options) {
  options.capsules = robot.capsules;
  return SimModel::build(robot.urdf_xml, scene, options);
}

scene::Scene load_scene_or_empty(const std::string& path) {
  if (path.empty()) {
    scene::Scene s;
    s.name = "none";
    return s;
  }
  return scene::load_scene_file(path);
}

}  // namespace selfmotion::sim
