// Reads scene files (docs/SCENES.md) into Scene values, collecting every problem with its place.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "selfmotion/scene/scene.hpp"

namespace selfmotion::scene {
namespace {

namespace fs = std::filesystem;

constexpr double kQuaternionNormTolerance = 1e-3;

const std::map<std::string, Shape> kShapes = {{"box", Shape::kBox},
                                              {"sphere", Shape::kSphere},
                                              {"capsule", Shape::kCapsule},
                                              {"cylinder", Shape::kCylinder},
                                              {"plane", Shape::kPlane}};

const std::set<std::string> kPoseKeys = {"position", "rpy", "rpy_deg", "quaternion", "normal"};

std::string describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}

std::string seconds(double t) {
  std::ostringstream s;
  s << t << " s";
  return s.str();
}

std::string list_keys(const std::set<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

class Reader {
 public:
  Reader(std::string file, std::string base_dir) : file_(std::move(file)), base_dir_(std::move(base_dir)) {}

  Scene read(const YAML::Node& root, const std::string& default_name);
  void error_at(const YAML::Mark& m, const std::string& msg) {
    diags_.push_back(place(m).str() + ": error: " + msg);
  }
  const std::vector<std::string>& diagnostics() const { return diags_; }

 private:
  Location place(const YAML::Mark& m) const {
    if (m.line < 0) return {file_, 1, 1};
    return {file_, m.line + 1, m.column + 1};
  }
  Location at(const YAML::Node& n) const { return place(n.Mark()); }
  void error(const YAML::Node& n, const std::string& msg) { error_at(n.Mark(), msg); }

  bool number(const YAML::Node& n, const std::string& what, double& out);
  bool numbers(const YAML::Node& n, const std::string& what, std::size_t count, double* out);
  bool positive(const YAML::Node& n, const std::string& what, bool allow_zero, double& out);
  void check_keys(const YAML::Node& map, const std::string& what, const std::set<std::string>& allowed);
  void read_pose(const YAML::Node& map, const std::string& what, Eigen::Isometry3d& X);
  void read_robot(const YAML::Node& n, RobotMount& robot);
  bool read_obstacle(const YAML::Node& n, std::size_t index, Obstacle& o);
  void read_motion(const YAML::Node& n, const std::string& label, Obstacle& o);

  std::string file_;
  std::string base_dir_;
  std::vector<std::string> diags_;
};

bool Reader::number(const YAML::Node& n, const std::string& what, double& out) {
  if (n.IsScalar()) {
    try {
      out = n.as<double>();
      if (std::isfinite(out)) return true;
    } catch (const YAML::Exception&) {
    }
  }
  error(n, what + ": expected a finite number, got " + describe(n));
  return false;
}

bool Reader::numbers(const YAML::Node& n, const std::string& what, std::size_t count, double* out) {
  if (!n.IsSequence() || n.size() != count) {
    error(n, what + ": expected a list of " + std::to_string(count) + " numbers, got " +
                 (n.IsSequence() ? "a list of " + std::to_string(n.size()) : describe(n)));
    return false;
  }
  bool ok = true;
  for (std::size_t i = 0; i < count; ++i) ok = number(n[i], what + "[" + std::to_string(i) + "]", out[i]) && ok;
  return ok;
}

bool Reader::positive(const YAML::Node& n, const std::string& what, bool allow_zero, double& out) {
  if (!number(n, what, out)) return false;
  if (out > 0.0 || (allow_zero && out == 0.0)) return true;
  error(n, what + ": expected a " + (allow_zero ? "non-negative" : "positive") + " length in m, got " + n.Scalar());
  return false;
}

void Reader::check_keys(const YAML::Node& map, const std::string& what, const std::set<std::string>& allowed) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string("?");
    if (!allowed.count(key)) {
      error(it->first, "unknown key '" + key + "' in " + what + " (expected one of: " + list_keys(allowed) + ")");
    }
  }
}

void Reader::read_pose(const YAML::Node& map, const std::string& what, Eigen::Isometry3d& X) {
  X = Eigen::Isometry3d::Identity();
  if (const YAML::Node p = map["position"]) {
    double v[3];
    if (numbers(p, what + ".position", 3, v)) X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  std::vector<std::string> given;
  for (const char* key : {"rpy", "rpy_deg", "quaternion", "normal"}) {
    if (map[key]) given.push_back(key);
  }
  if (given.size() > 1) {
    error(map[given[1]], what + ": give one rotation, got both '" + given[0] + "' and '" + given[1] + "'");
    return;
  }
  if (given.empty()) return;
  const std::string& key = given.front();
  const YAML::Node r = map[key];
  if (key == "rpy" || key == "rpy_deg") {
    double v[3];
    if (!numbers(r, what + "." + key, 3, v)) return;
    const double k = key == "rpy" ? 1.0 : M_PI / 180.0;
    X.linear() = rotation_from_rpy(k * v[0], k * v[1], k * v[2]);
  } else if (key == "quaternion") {
    double v[4];
    if (!numbers(r, what + ".quaternion", 4, v)) return;
    Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
    if (std::abs(q.norm() - 1.0) > kQuaternionNormTolerance) {
      error(r, what + ".quaternion: expected a unit quaternion [w, x, y, z], got norm " + std::to_string(q.norm()));
      return;
    }
    X.linear() = q.normalized().toRotationMatrix();
  } else {
    double v[3];
    if (!numbers(r, what + ".normal", 3, v)) return;
    const Eigen::Vector3d n(v[0], v[1], v[2]);
    if (n.norm() < 1e-9) {
      error(r, what + ".normal: expected a non-zero direction, got [0, 0, 0]");
      return;
    }
    X.linear() = rotation_from_normal(n);
  }
}

void Reader::read_robot(const YAML::Node& n, RobotMount& robot) {
  robot.where = at(n);
  if (!n.IsMap()) {
    error(n, "robot: expected a map with 'urdf' and 'base', got " + describe(n));
    return;
  }
  check_keys(n, "robot", {"urdf", "base"});
  if (const YAML::Node u = n["urdf"]) {
    if (!u.IsScalar() || u.Scalar().empty()) {
      error(u, "robot.urdf: expected a file path, got " + describe(u));
    } else {
      const fs::path p(u.Scalar());
      robot.urdf = (p.is_absolute() ? p : fs::path(base_dir_) / p).lexically_normal().string();
    }
  }
  if (const YAML::Node b = n["base"]) {
    if (!b.IsMap()) {
      error(b, "robot.base: expected a pose map (position, rpy | rpy_deg | quaternion), got " + describe(b));
      return;
    }
    check_keys(b, "robot.base", kPoseKeys);
    read_pose(b, "robot.base", robot.X_WB);
  }
}

bool Reader::read_obstacle(const YAML::Node& n, std::size_t index, Obstacle& o) {
  const std::string what = "obstacles[" + std::to_string(index) + "]";
  o.where = at(n);
  if (!n.IsMap()) {
    error(n, what + ": expected a map with name, type and pose, got " + describe(n));
    return false;
  }
  std::set<std::string> allowed = kPoseKeys;
  allowed.insert({"name", "id", "type", "size", "radius", "length", "motion"});
  check_keys(n, what, allowed);

  o.name = "obstacle_" + std::to_string(index + 1);
  if (const YAML::Node name = n["name"]) {
    if (!name.IsScalar() || name.Scalar().empty()) {
      error(name, what + ".name: expected a non-empty string, got " + describe(name));
    } else {
      o.name = name.Scalar();
    }
  }
  const std::string label = "obstacle '" + o.name + "'";
  o.id = static_cast<std::uint32_t>(index + 1);
  if (const YAML::Node id = n["id"]) {
    double v = 0;
    if (number(id, label + ".id", v)) {
      if (v < 0 || v > 4294967295.0 || v != std::floor(v)) {
        error(id, label + ".id: expected an integer 0..4294967295, got " + id.Scalar());
      } else {
        o.id = static_cast<std::uint32_t>(v);
      }
    }
  }
  const YAML::Node type = n["type"];
  if (!type) {
    error(n, label + ": missing 'type' (expected one of: box, sphere, capsule, cylinder, plane)");
    return false;
  }
  const auto shape = type.IsScalar() ? kShapes.find(type.Scalar()) : kShapes.end();
  if (shape == kShapes.end()) {
    error(type, label + ".type: expected one of box, sphere, capsule, cylinder, plane, got " + describe(type));
    return false;
  }
  o.shape = shape->second;

  const bool wants_size = o.shape == Shape::kBox;
  const bool wants_radius = o.shape == Shape::kSphere || o.shape == Shape::kCapsule || o.shape == Shape::kCylinder;
  const bool wants_length = o.shape == Shape::kCapsule || o.shape == Shape::kCylinder;
  // The node of a dimension key when the shape takes it; a diagnostic when it is missing or
  // does not apply.
  const auto dimension = [&](const char* key, bool wanted, const char* expected) -> std::optional<YAML::Node> {
    const YAML::Node v = n[key];
    if (v && !wanted) error(v, label + ": '" + key + "' does not apply to a " + to_string(o.shape));
    if (!v && wanted) error(n, label + ": a " + std::string(to_string(o.shape)) + " needs '" + key + "' (" + expected + ")");
    if (!v || !wanted) return std::nullopt;
    return v;
  };
  if (const auto size = dimension("size", wants_size, "full edge lengths [x, y, z] in m")) {
    double v[3];
    if (numbers(*size, label + ".size", 3, v)) {
      for (int i = 0; i < 3; ++i) {
        if (!(v[i] > 0)) {
          error((*size)[i], label + ".size[" + std::to_string(i) + "]: expected a positive length in m, got " +
                                (*size)[i].Scalar());
        }
      }
      o.box_size = Eigen::Vector3d(v[0], v[1], v[2]);
    }
  }
  if (const auto r = dimension("radius", wants_radius, "m")) positive(*r, label + ".radius", false, o.radius);
  if (const auto l = dimension("length", wants_length, "m, along the obstacle's z axis")) {
    positive(*l, label + ".length", o.shape == Shape::kCapsule, o.length);
  }
  read_pose(n, label, o.X_WO);
  if (const YAML::Node m = n["motion"]) read_motion(m, label, o);
  return true;
}

void Reader::read_motion(const YAML::Node& n, const std::string& label, Obstacle& o) {
  const std::string what = label + ".motion";
  if (!n.IsMap()) {
    error(n, what + ": expected a map (waypoints, interpolation, periodic, appear_s, disappear_s), got " + describe(n));
    return;
  }
  check_keys(n, what, {"waypoints", "interpolation", "periodic", "appear_s", "disappear_s"});
  Motion& m = o.motion;
  if (const YAML::Node list = n["waypoints"]) {
    if (!list.IsSequence() || list.size() == 0) {
      error(list, what + ".waypoints: expected a list of {t, position} maps, got " +
                      (list.IsSequence() ? std::string("an empty list") : describe(list)));
    } else {
      for (std::size_t i = 0; i < list.size(); ++i) {
        const YAML::Node w = list[i];
        const std::string wi = what + ".waypoints[" + std::to_string(i) + "]";
        if (!w.IsMap()) {
          error(w, wi + ": expected a map with t and position, got " + describe(w));
          continue;
        }
        std::set<std::string> keys = kPoseKeys;
        keys.insert("t");
        check_keys(w, wi, keys);
        Motion::Waypoint p;
        if (!w["t"]) {
          error(w, wi + ": missing 't' (the waypoint's time in s)");
          continue;
        }
        if (!w["position"]) {
          error(w, wi + ": missing 'position' ([x, y, z] in m)");
          continue;
        }
        if (!number(w["t"], wi + ".t", p.t)) continue;
        if (!m.waypoints.empty() && !(p.t > m.waypoints.back().t)) {
          error(w["t"], wi + ".t: expected a time after the previous waypoint's " + seconds(m.waypoints.back().t) +
                            ", got " + w["t"].Scalar());
          continue;
        }
        Eigen::Isometry3d X = o.X_WO;
        const Eigen::Matrix3d own = X.linear();
        read_pose(w, wi, X);
        const bool rotated = w["rpy"] || w["rpy_deg"] || w["quaternion"] || w["normal"];
        p.position = X.translation();
        p.orientation = Eigen::Quaterniond(rotated ? X.linear() : own).normalized();
        m.waypoints.push_back(p);
      }
    }
  }
  if (const YAML::Node i = n["interpolation"]) {
    if (i.IsScalar() && (i.Scalar() == "smooth" || i.Scalar() == "linear")) {
      m.smooth = i.Scalar() == "smooth";
    } else {
      error(i, what + ".interpolation: expected smooth or linear, got " + describe(i));
    }
  }
  if (const YAML::Node p = n["periodic"]) {
    if (!p.IsMap()) {
      error(p, what + ".periodic: expected a map (axis, amplitude, period_s, phase_s), got " + describe(p));
    } else {
      check_keys(p, what + ".periodic", {"axis", "amplitude", "period_s", "phase_s"});
      m.periodic = true;
      double axis[3];
      if (!p["axis"]) error(p, what + ".periodic: missing 'axis' (a direction [x, y, z])");
      else if (numbers(p["axis"], what + ".periodic.axis", 3, axis)) {
        const Eigen::Vector3d a(axis[0], axis[1], axis[2]);
        if (a.norm() < 1e-9) error(p["axis"], what + ".periodic.axis: expected a non-zero direction, got [0, 0, 0]");
        else m.axis = a.normalized();
      }
      if (!p["amplitude"]) error(p, what + ".periodic: missing 'amplitude' (m)");
      else positive(p["amplitude"], what + ".periodic.amplitude", false, m.amplitude);
      if (!p["period_s"]) error(p, what + ".periodic: missing 'period_s' (s)");
      else if (number(p["period_s"], what + ".periodic.period_s", m.period_s) && !(m.period_s > 0))
        error(p["period_s"], what + ".periodic.period_s: expected a positive time in s, got " + p["period_s"].Scalar());
      if (p["phase_s"]) number(p["phase_s"], what + ".periodic.phase_s", m.phase_s);
    }
  }
  if (const YAML::Node a = n["appear_s"]) number(a, what + ".appear_s", m.appear_s);
  if (const YAML::Node d = n["disappear_s"]) {
    if (number(d, what + ".disappear_s", m.disappear_s) && !(m.disappear_s > m.appear_s))
      error(d, what + ".disappear_s: expected a time after appear_s (" + seconds(m.appear_s) + "), got " + d.Scalar());
  }
  if (!n["waypoints"] && !n["periodic"] && !n["appear_s"] && !n["disappear_s"])
    error(n, what + ": expected waypoints, periodic, appear_s or disappear_s, got none");
}

Scene Reader::read(const YAML::Node& root, const std::string& default_name) {
  Scene s;
  s.file = file_;
  s.name = default_name;
  if (!root || root.IsNull()) return s;
  if (!root.IsMap()) {
    error(root, "expected a map with keys scene, robot, obstacles, got " + describe(root));
    return s;
  }
  check_keys(root, "the scene", {"scene", "robot", "obstacles"});
  if (const YAML::Node name = root["scene"]) {
    if (!name.IsScalar()) {
      error(name, "scene: expected the scene's name, got " + describe(name));
    } else {
      s.name = name.Scalar();
    }
  }
  if (const YAML::Node robot = root["robot"]) read_robot(robot, s.robot);
  const YAML::Node list = root["obstacles"];
  if (!list || list.IsNull()) return s;
  if (!list.IsSequence()) {
    error(list, "obstacles: expected a list of obstacles, got " + describe(list));
    return s;
  }
  std::map<std::string, Location> names;
  std::map<std::uint32_t, Location> ids;
  for (std::size_t i = 0; i < list.size(); ++i) {
    Obstacle o;
    if (!read_obstacle(list[i], i, o)) continue;
    if (auto [it, fresh] = names.emplace(o.name, o.where); !fresh) {
      error(list[i], "obstacle name '" + o.name + "' already used at " + it->second.str());
    }
    if (auto [it, fresh] = ids.emplace(o.id, o.where); !fresh) {
      error(list[i], "obstacle '" + o.name + "': id " + std::to_string(o.id) + " already used at " + it->second.str());
    }
    s.obstacles.push_back(std::move(o));
  }
  return s;
}

Scene load(const std::string& text, const std::string& origin, const std::string& base_dir,
           const std::string& default_name) {
  Reader reader(origin, base_dir);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    reader.error_at(e.mark, "YAML syntax: " + e.msg);
    throw SceneError(reader.diagnostics());
  }
  Scene s = reader.read(root, default_name);
  if (!reader.diagnostics().empty()) throw SceneError(reader.diagnostics());
  return s;
}

}  // namespace

Scene load_scene_string(const std::string& text, const std::string& origin, const std::string& base_dir) {
  return load(text, origin, base_dir, "scene");
}

Scene load_scene_file(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw SceneError({path + ": error: cannot open scene file (no such file)"});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError({path + ": error: cannot open scene file"});
  std::stringstream text;
  text << in.rdbuf();
  const fs::path p(path);
  return load(text.str(), path, p.parent_path().empty() ? "." : p.parent_path().string(), p.stem().string());
}

}  // namespace selfmotion::scene
