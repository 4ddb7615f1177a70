// Scene values and the rotations the file format offers.
#include <cmath>

#include "selfmotion/scene/scene.hpp"

namespace selfmotion::scene {

const char* to_string(Shape shape) {
  switch (shape) {
    case Shape::kBox: return "box";
    case Shape::kSphere: return "sphere";
    case Shape::kCapsule: return "capsule";
    case Shape::kCylinder: return "cylinder";
    case Shape::kPlane: return "plane";
  }
  return "unknown";
}

std::string Location::str() const {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

const Obstacle* Scene::find(std::string_view n) const {
  for (const auto& o : obstacles) {
    if (o.name == n) return &o;
  }
  return nullptr;
}

const Obstacle* Scene::find_id(std::uint32_t id) const {
  for (const auto& o : obstacles) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

namespace {
std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : "\n") + l;
  return out;
}
}  // namespace

SceneError::SceneError(std::vector<std::string> diagnostics)
    : std::runtime_error(join_lines(diagnostics)), diagnostics_(std::move(diagnostics)) {}

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d rotation_from_normal(const Eigen::Vector3d& n) {
  const Eigen::Vector3d z = n.normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // Within ~0.06 deg of vertical the projection of +z is too short to give a stable direction.
  if ((up - up.dot(z) * z).norm() < 1e-3) up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d y = (up - up.dot(z) * z).normalized();
  Eigen::Matrix3d R;
  R.col(0) = y.cross(z);
  R.col(1) = y;
  R.col(2) = z;
  return R;
}

}  // namespace selfmotion::scene
