// Scene values and the rotations the file format offers.
#include <algorithm>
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

namespace {
// Position and slerp fraction along one waypoint segment, s in [0, 1].
double time_law(double s, bool smooth) noexcept {
  return smooth ? s * s * s * (10.0 + s * (-15.0 + 6.0 * s)) : s;
}
}  // namespace

Eigen::Isometry3d pose_at(const Obstacle& o, double t) noexcept {
  const Motion& m = o.motion;
  Eigen::Isometry3d X = o.X_WO;
  if (!m.waypoints.empty()) {
    const auto& w = m.waypoints;
    std::size_t i = 0;  // the segment [w[i], w[i + 1]] holding t (few waypoints: a linear search)
    while (i + 1 < w.size() && t >= w[i + 1].t) ++i;
    if (i + 1 == w.size() || t <= w[i].t) {
      const Motion::Waypoint& end = t <= w.front().t ? w.front() : w[i];
      X.translation() = end.position;
      X.linear() = end.orientation.toRotationMatrix();
    } else {
      const double s = time_law((t - w[i].t) / (w[i + 1].t - w[i].t), m.smooth);
      X.translation() = w[i].position + s * (w[i + 1].position - w[i].position);
      X.linear() = w[i].orientation.slerp(s, w[i + 1].orientation).toRotationMatrix();
    }
  }
  if (m.periodic) {
    X.translation() += m.amplitude * std::sin(2.0 * M_PI * (t - m.phase_s) / m.period_s) * m.axis;
  }
  return X;
}

double peak_speed(const Obstacle& o) {
  const Motion& m = o.motion;
  double v = 0.0;  // along the waypoints
  for (std::size_t i = 0; i + 1 < m.waypoints.size(); ++i) {
    const double mean = (m.waypoints[i + 1].position - m.waypoints[i].position).norm() /
                        (m.waypoints[i + 1].t - m.waypoints[i].t);
    v = std::max(v, (m.smooth ? 1.875 : 1.0) * mean);  // minimum jerk peaks at 15/8 of the mean
  }
  return v + (m.periodic ? 2.0 * M_PI * std::abs(m.amplitude) / m.period_s : 0.0);
}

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
