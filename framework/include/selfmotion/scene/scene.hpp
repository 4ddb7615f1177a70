// Scenes: the world the arm works in, as a YAML file (format: docs/SCENES.md) read into plain
// values. Obstacles are primitives (box, sphere, capsule, cylinder, plane) with a name, an id
// and a pose in the world frame W; the robot's base frame B is mounted at X_WB, and the file may
// name the robot's URDF. The arm simulator and the depth sensor build their MuJoCo worlds from
// the same Scene, so what one simulates the other sees.
//
// Frames: each obstacle has its own frame O at its centre. A capsule's and a cylinder's axis is
// O's z axis, a plane's normal is O's z axis (the plane is the half-space z <= 0 of O), a box's
// edges run along O's x, y, z.
//
// Loading is not real-time (it allocates and throws). A Scene is a value: copy it freely.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace selfmotion::scene {

enum class Shape : std::uint8_t { kBox, kSphere, kCapsule, kCylinder, kPlane };

// "box", "sphere", "capsule", "cylinder", "plane": the spelling of the file's `type:` key.
const char* to_string(Shape shape);

// A place in a scene file, 1-based; line 0 when the place is the whole file.
struct Location {
  std::string file;
  int line = 0;
  int column = 0;
  std::string str() const;  // "file:line:col" (or "file")
};

// How an obstacle moves in time t (simulated time in lockstep runs, else the run's time), in
// seconds. Waypoints: timed poses in W, held before the first and after the last; between two,
// linear (constant speed) or smooth (minimum jerk: at rest at each waypoint) in position, and
// slerp in orientation on the same time law. Periodic: the obstacle's own pose moved along
// `axis` by amplitude * sin(2 pi (t - phase_s) / period_s). Either may come with a window
// [appear_s, disappear_s) outside which the obstacle is not in the world.
struct Motion {
  struct Waypoint {
    double t = 0.0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  };
  std::vector<Waypoint> waypoints;  // times strictly increasing
  bool smooth = true;
  bool periodic = false;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // unit
  double amplitude = 0.0, period_s = 1.0, phase_s = 0.0;
  double appear_s = -std::numeric_limits<double>::infinity();
  double disappear_s = std::numeric_limits<double>::infinity();

  bool moves() const { return !waypoints.empty() || periodic; }
  // Moves, appears or disappears: anything a static world cannot represent.
  bool changes() const { return moves() || std::isfinite(appear_s) || std::isfinite(disappear_s); }
};

struct Obstacle {
  std::string name;
  std::uint32_t id = 0;  // unique in the scene; what Witness.obstacle_id and SimTruth refer to
  Shape shape = Shape::kBox;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  // box: full edge lengths along O's x, y, z
  double radius = 0.0;  // sphere, capsule, cylinder [m]
  double length = 0.0;  // capsule (between the caps' centres), cylinder (end to end) [m]
  Motion motion;        // none: X_WO at all times
  Location where;       // the obstacle's entry in the file
};

// The obstacle's pose at time t [s] (X_WO when it does not move). Real-time safe.
Eigen::Isometry3d pose_at(const Obstacle& o, double t) noexcept;
// Whether the obstacle is in the world at time t. Real-time safe.
inline bool present_at(const Obstacle& o, double t) noexcept {
  return t >= o.motion.appear_s && t < o.motion.disappear_s;
}
// The fastest the obstacle's reference point moves [m/s] (0 for a fixed one).
double peak_speed(const Obstacle& o);

struct RobotMount {
  std::string urdf;  // resolved against the scene file's folder; empty when the file names none
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  Location where;
};

struct Scene {
  std::string name;
  std::string file;  // the file it came from, or the origin given to load_scene_string
  RobotMount robot;
  std::vector<Obstacle> obstacles;

  // nullptr when no obstacle has that name / id.
  const Obstacle* find(std::string_view name) const;
  const Obstacle* find_id(std::uint32_t id) const;
};

// Everything wrong with a scene file, one "FILE:LINE:COL: error: ..." line per problem.
class SceneError : public std::runtime_error {
 public:
  explicit SceneError(std::vector<std::string> diagnostics);
  const std::vector<std::string>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<std::string> diagnostics_;
};

// Reads and checks a scene file. Throws SceneError listing every problem at once.
Scene load_scene_file(const std::string& path);
// The same from text; `origin` names it in messages, relative paths resolve against `base_dir`.
Scene load_scene_string(const std::string& text, const std::string& origin = "<string>",
                        const std::string& base_dir = ".");

// Rotations the file format offers (docs/SCENES.md, "Poses").
// URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw);
// O's z axis along the unit vector n, O's y axis as close to the world's +z as n allows
// (the world's +y when n is vertical): an upright panel keeps its edges horizontal and vertical.
Eigen::Matrix3d rotation_from_normal(const Eigen::Vector3d& n);

}  // namespace selfmotion::scene
