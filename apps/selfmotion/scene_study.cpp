// Scene studies: drawing the scenes and judging the runs (scene_study.hpp).
#include "scene_study.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/geometry/arm_geometry.hpp"
#include "selfmotion/geometry/distance_query.hpp"
#include "selfmotion/recording/csv_reader.hpp"

namespace selfmotion::cli {

namespace {

constexpr double kPi = 3.14159265358979323846;

// splitmix64: a small, fully specified generator, so the same seed draws the same scenes with
// any compiler and standard library (std's distributions are implementation-defined).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double in(const Range& r) { return r.lo + (r.hi - r.lo) * unit(); }
  double in(double lo, double hi) { return lo + (hi - lo) * unit(); }
  Eigen::Vector3d on_sphere() {
    const double z = in(-1.0, 1.0), phi = in(0.0, 2.0 * kPi), s = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {s * std::cos(phi), s * std::sin(phi), z};
  }

 private:
  std::uint64_t state_;
};

// FNV-1a over the family's name: part of each scene's seed.
std::uint64_t name_hash(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", std::abs(v) < 1e-12 ? 0.0 : v);
  return b;
}

std::string vec(const Eigen::Vector3d& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

std::string quat(const Eigen::Quaterniond& q0) {
  Eigen::Quaterniond q = q0.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return "[" + num(q.w()) + ", " + num(q.x()) + ", " + num(q.y()) + ", " + num(q.z()) + "]";
}

std::string obstacle_yaml(const scene::Obstacle& o) {
  std::ostringstream s;
  s << "  - name: " << o.name << "\n    id: " << o.id << "\n    type: " << scene::to_string(o.shape) << "\n";
  switch (o.shape) {
    case scene::Shape::kBox: s << "    size: " << vec(o.box_size) << "\n"; break;
    case scene::Shape::kSphere: s << "    radius: " << num(o.radius) << "\n"; break;
    case scene::Shape::kCapsule:
    case scene::Shape::kCylinder: s << "    radius: " << num(o.radius) << "\n    length: " << num(o.length) << "\n"; break;
    case scene::Shape::kPlane: break;
  }
  s << "    position: " << vec(o.X_WO.translation()) << "\n    quaternion: " << quat(Eigen::Quaterniond(o.X_WO.rotation()))
    << "\n";
  if (!o.motion.waypoints.empty()) {
    s << "    motion:\n      interpolation: " << (o.motion.smooth ? "smooth" : "linear") << "\n      waypoints:\n";
    for (const auto& w : o.motion.waypoints) {
      s << "        - {t: " << num(w.t) << ", position: " << vec(w.position) << ", quaternion: " << quat(w.orientation)
        << "}\n";
    }
  }
  return s.str();
}

geometry::KnownObstacle known_at(const scene::Obstacle& o, double t, const Eigen::Isometry3d& X_BW) {
  geometry::KnownObstacle k;
  switch (o.shape) {
    case scene::Shape::kBox: k.shape = geometry::KnownObstacle::Shape::kBox; break;
    case scene::Shape::kSphere: k.shape = geometry::KnownObstacle::Shape::kSphere; break;
    case scene::Shape::kCapsule: k.shape = geometry::KnownObstacle::Shape::kCapsule; break;
    case scene::Shape::kCylinder: k.shape = geometry::KnownObstacle::Shape::kCylinder; break;
    case scene::Shape::kPlane: k.shape = geometry::KnownObstacle::Shape::kPlane; break;
  }
  k.id = o.id;
  k.name = o.name;
  k.X_BO = X_BW * scene::pose_at(o, t);
  k.half_size = 0.5 * o.box_size;
  k.radius = o.radius;
  k.length = o.length;
  return k;
}

}  // namespace

const char* to_string(FamilyKind kind) {
  switch (kind) {
    case FamilyKind::kPanel: return "panel";
    case FamilyKind::kSphere: return "sphere";
    case FamilyKind::kCapsule: return "capsule";
  }
  return "?";
}

ArmPath read_arm_path(const std::string& file) {
  if (!std::ifstream(file)) throw std::runtime_error(file + ": cannot read the reference run's joint states");
  // The recording format's own reader: the recorder's columns, every value as it was written.
  ArmPath path;
  double t0 = NAN;
  for (const msg::JointState& s : recording::read_csv_file<msg::JointState>(file)) {
    const double t = 1e-9 * static_cast<double>(s.stamp.time_ns);
    if (std::isnan(t0)) t0 = t;
    std::array<double, 7> q{};
    for (std::size_t j = 0; j < 7; ++j) q[j] = s.q[j];
    path.t.push_back(t - t0);
    path.q.push_back(q);
  }
  if (path.t.size() < 2) throw std::runtime_error(file + ": fewer than two joint states");
  return path;
}

struct ArmSweep::Impl {
  arm::ArmModel model;
  geometry::ArmGeometry geometry;
  ArmPath path;
  Eigen::Isometry3d X_WB, X_BW;
  std::vector<geometry::ArmPose> poses, wrists;
  std::vector<Eigen::Vector3d> elbows;  // world frame
  double elbow_radius = 0.0;
  Impl(arm::ArmModel m) : model(std::move(m)) {}
};

ArmSweep::ArmSweep(const std::string& urdf, const std::string& geometry_file, ArmPath path, const Eigen::Isometry3d& X_WB)
    : impl_(std::make_unique<Impl>(arm::ArmModel::from_urdf_file(urdf))) {
  Impl& m = *impl_;
  m.geometry = geometry::load_arm_geometry(geometry_file, m.model);
  m.path = std::move(path);
  m.X_WB = X_WB;
  m.X_BW = X_WB.inverse();
  arm::ArmData data(m.model);
  for (const auto& c : m.geometry.capsules) {
    if (c.part == geometry::ArmPart::kUpperArm || c.part == geometry::ArmPart::kForearm)
      m.elbow_radius = std::max(m.elbow_radius, c.radius);
  }
  for (const auto& qa : m.path.q) {
    arm::Vector7 q;
    for (int j = 0; j < 7; ++j) q[j] = qa[static_cast<std::size_t>(j)];
    arm::forward_kinematics(m.model, data, q);
    geometry::ArmPose pose;
    geometry::pose_arm(m.geometry, data, pose);
    geometry::ArmPose wrist;
    for (int i = 0; i < pose.capsule_count; ++i) {
      if (pose.capsules[static_cast<std::size_t>(i)].part == geometry::ArmPart::kWrist)
        wrist.capsules[static_cast<std::size_t>(wrist.capsule_count++)] = pose.capsules[static_cast<std::size_t>(i)];
    }
    m.poses.push_back(pose);
    m.wrists.push_back(wrist);
    const auto& e = m.geometry.e;
    m.elbows.push_back(X_WB * (data.X_BL[static_cast<std::size_t>(e.body)] * e.p_L));
  }
}

ArmSweep::~ArmSweep() = default;

const ArmPath& ArmSweep::path() const { return impl_->path; }
double ArmSweep::elbow_radius() const { return impl_->elbow_radius; }
const geometry::ArmPose& ArmSweep::pose(std::size_t i) const { return impl_->poses[i]; }

void ArmSweep::elbow(double t, Eigen::Vector3d& position, Eigen::Vector3d& velocity) const {
  const auto& ts = impl_->path.t;
  const auto& e = impl_->elbows;
  std::size_t i = static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin());
  i = std::clamp<std::size_t>(i, 1, ts.size() - 1);
  const double a = std::clamp((t - ts[i - 1]) / (ts[i] - ts[i - 1]), 0.0, 1.0);
  position = (1 - a) * e[i - 1] + a * e[i];
  const std::size_t lo = i >= 2 ? i - 2 : 0, hi = std::min(ts.size() - 1, i + 1);
  velocity = (e[hi] - e[lo]) / (ts[hi] - ts[lo]);
}

double ArmSweep::distance(std::size_t i, const scene::Obstacle& o, bool wrist_only) const {
  const Impl& m = *impl_;
  geometry::DistanceQuery query(nullptr, {known_at(o, m.path.t[i], m.X_BW)});
  geometry::DistanceOptions options;
  options.d_max = 10.0;
  options.max_witnesses = 1;
  geometry::DistanceResult result;
  query.run(wrist_only ? m.wrists[i] : m.poses[i], options, result);
  return result.min_distance;
}

std::string scene_yaml(const scene::Scene& base, const std::string& name, const scene::Obstacle& obstacle) {
  std::ostringstream s;
  s << "# Drawn by `selfmotion experiment` from " << base.file << " (docs/BENCHMARK.md).\n";
  s << "scene: " << name << "\nrobot:\n";
  if (!base.robot.urdf.empty()) s << "  urdf: " << base.robot.urdf << "\n";
  s << "  base:\n    position: " << vec(base.robot.X_WB.translation())
    << "\n    quaternion: " << quat(Eigen::Quaterniond(base.robot.X_WB.rotation())) << "\nobstacles:\n";
  for (const auto& o : base.obstacles) s << obstacle_yaml(o);
  s << obstacle_yaml(obstacle);
  return s.str();
}

std::vector<DrawnScene> draw_scenes(const SceneStudy& study, const scene::Scene& base, const ArmSweep& sweep) {
  for (const auto& o : base.obstacles) {
    if (o.motion.changes())
      throw std::runtime_error(o.where.str() + ": error: a study's base scene holds only fixed obstacles ('" + o.name +
                               "' moves, appears or disappears)");
  }
  std::uint32_t id = 1;
  for (const auto& o : base.obstacles) id = std::max(id, o.id + 1);
  const auto& path = sweep.path();
  std::vector<DrawnScene> scenes;
  int number = 0;
  for (const SceneFamily& fam : study.families) {
    for (int k = 0; k < fam.count; ++k) {
      Draw draw(study.seed ^ (name_hash(fam.name) + 0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(k + 1)));
      DrawnScene s;
      s.family = fam.name;
      s.index = k;
      s.kind = fam.kind;
      s.moving = fam.moving;
      char idbuf[16];
      std::snprintf(idbuf, sizeof idbuf, "%03d-", ++number);
      s.id = idbuf + fam.name;
      bool placed = false;
      for (int attempt = 0; attempt < 200 && !placed; ++attempt) {
        scene::Obstacle o;
        o.name = "obstacle";
        o.id = id;
        if (fam.kind == FamilyKind::kPanel) {
          o.shape = scene::Shape::kBox;
          const double turn = draw.in(-fam.turn_deg, fam.turn_deg) * kPi / 180;
          const double tilt = draw.in(-fam.tilt_deg, fam.tilt_deg) * kPi / 180;
          const Eigen::Matrix3d R = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                    scene::rotation_from_normal(fam.normal.normalized()) *
                                    Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
          const Eigen::Vector3d offset = draw.on_sphere() * fam.offset_m * std::cbrt(draw.unit());
          o.box_size = {draw.in(fam.edge_m), draw.in(fam.edge_m), fam.thickness_m};
          o.X_WO.linear() = R;
          o.X_WO.translation() = fam.position + offset;
        } else {
          s.t_cross = draw.in(fam.time_s);
          Eigen::Vector3d e, v;
          sweep.elbow(s.t_cross, e, v);
          Eigen::Vector3d tau = v.norm() > 1e-4 ? v.normalized() : Eigen::Vector3d::UnitX();
          const Eigen::Vector3d a = tau.unitOrthogonal(), b = tau.cross(a);
          const double phi = draw.in(0.0, 2 * kPi);
          const Eigen::Vector3d n = std::cos(phi) * a + std::sin(phi) * b;
          o.radius = draw.in(fam.radius_m);
          s.clearance = draw.in(fam.clearance_m);
          const Eigen::Vector3d centre = e + n * (o.radius + sweep.elbow_radius() + s.clearance);
          if (fam.kind == FamilyKind::kCapsule) {
            o.shape = scene::Shape::kCapsule;
            o.length = draw.in(fam.length_m);
            const double theta = draw.in(0.0, kPi);
            const Eigen::Vector3d axis = std::cos(theta) * tau + std::sin(theta) * n.cross(tau);
            o.X_WO.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
          } else {
            o.shape = scene::Shape::kSphere;
          }
          o.X_WO.translation() = centre;
          if (fam.moving) {
            s.speed = draw.in(fam.speed_m_s);
            const double dwell = draw.in(fam.dwell_s);
            Eigen::Vector3d u = draw.on_sphere();
            for (int i = 0; i < 64 && u.dot(n) < 0.5; ++i) u = draw.on_sphere();
            if (u.dot(n) < 0.5) u = n;
            const double travel = std::min(fam.travel_m, s.speed * (s.t_cross - 0.5));
            if (travel < 0.05) continue;
            const double T = travel / s.speed;
            const Eigen::Vector3d start = centre + u * travel;
            const Eigen::Quaterniond q(o.X_WO.rotation());
            o.motion.smooth = false;
            o.motion.waypoints = {{s.t_cross - T, start, q},
                                  {s.t_cross, centre, q},
                                  {s.t_cross + dwell, centre, q},
                                  {s.t_cross + dwell + T, start, q}};
            o.X_WO.translation() = start;
          }
        }
        // The obstacle is the elbow's: never within wrist_clear_m of the wrist, which
        // self-motion cannot move (an obstacle in the tool's way is the planner's case).
        bool clear = true;
        for (std::size_t i = 0; i < path.t.size() && clear; i += 5) {
          clear = sweep.distance(i, o, true) >= study.wrist_clear_m;
        }
        if (!clear) continue;
        s.obstacle = o;
        placed = true;
      }
      if (!placed) {
        throw std::runtime_error(fam.where.str() + ": error: family '" + fam.name + "', scene " + std::to_string(k) +
                                 ": no draw in 200 kept the obstacle " + num(study.wrist_clear_m) +
                                 " m from the reference run's wrist");
      }
      s.start_distance = sweep.distance(0, s.obstacle, false);
      s.invalid = s.start_distance < study.d_safe;
      s.yaml = scene_yaml(base, s.id, s.obstacle);
      scenes.push_back(std::move(s));
    }
  }
  return scenes;
}

std::string judge_run(const SceneStudy& study, int status, const nlohmann::json* summary, std::vector<std::string>& all,
                      std::string& why) {
  all.clear();
  why.clear();
  auto add = [&](const char* category, const std::string& detail) {
    all.push_back(category);
    why += (why.empty() ? "" : "; ") + detail;
  };
  auto number = [&](const char* key, double fallback) {
    return summary && summary->contains(key) && (*summary)[key].is_number() ? (*summary)[key].get<double>() : fallback;
  };
  auto word = [&](const char* key) {
    return summary && summary->contains(key) && (*summary)[key].is_string() ? (*summary)[key].get<std::string>()
                                                                            : std::string();
  };
  const std::string outcome = word("outcome"), fault = word("fault");
  std::string exit;
  if (status == -1) exit = "not started";
  else if (WIFSIGNALED(status)) exit = "killed by signal " + std::to_string(WTERMSIG(status));
  else if (WEXITSTATUS(status) != 0) exit = "exit " + std::to_string(WEXITSTATUS(status));
  if (!summary) {
    add("faulted", (exit.empty() ? std::string("exit 0") : exit) + ", no summary");
    return all.front();
  }
  if (outcome == "faulted" || outcome == "refused" || !fault.empty()) {
    add("faulted", "outcome " + outcome + (fault.empty() ? "" : ": " + fault));
  }
  if (summary->contains("collided") && (*summary)["collided"].is_boolean() && (*summary)["collided"].get<bool>()) {
    add("collided", "collided");
  }
  const double d = number("min_distance_m", NAN);
  if (!(d >= study.d_lim)) add("below_d_lim", "min distance " + num(1e3 * d) + " mm < d_lim " + num(1e3 * study.d_lim) + " mm");
  if (outcome == "stalled") add("stalled", "stalled");
  if (outcome == "timed_out") add("timed_out", "timed out");
  const double e_moving = number("max_ee_error_moving_m", number("max_ee_error_m", NAN));
  const double e_rest = number("final_ee_error_m", NAN);
  if (!(e_moving <= study.tool_error_moving_m) || !(e_rest <= study.tool_error_rest_m)) {
    add("tool_error", "tool error " + num(1e3 * e_moving) + " mm moving, " + num(1e3 * e_rest) + " mm at rest");
  }
  if (all.empty() && outcome != "done") add("not_done", "outcome " + (outcome.empty() ? std::string("missing") : outcome));
  if (all.empty() && !exit.empty()) add("faulted", exit);
  return all.empty() ? std::string() : all.front();
}

}  // namespace selfmotion::cli
