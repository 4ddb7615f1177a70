#include "frames.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "selfmotion/arm/kinematics.hpp"

namespace selfmotion::viewer {

using nlohmann::json;

namespace {

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// Rounded to 0.1 mm: the page needs no more, and the frames stay short.
double mm(double v) { return std::round(v * 1e4) * 1e-4; }

}  // namespace

json number_or_null(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

ArmPoser::ArmPoser(const std::string& geometry_path, const std::string& urdf_path) {
  std::string urdf = urdf_path.empty() ? geometry::geometry_urdf_path(geometry_path) : urdf_path;
  if (urdf.empty()) throw std::runtime_error("'" + geometry_path + "' names no urdf: and none was given");
  model_ = std::make_unique<arm::ArmModel>(arm::ArmModel::from_urdf_file(urdf));
  geometry_ = geometry::load_arm_geometry(geometry_path, *model_);
  data_ = std::make_unique<arm::ArmData>(*model_);
}

std::optional<json> ArmPoser::pose(const double (&q)[7]) {
  arm::Vector7 qv;
  for (int i = 0; i < arm::kDof; ++i) qv[i] = q[i];
  if (!qv.allFinite()) return std::nullopt;
  arm::forward_kinematics(*model_, *data_, qv);
  geometry::pose_arm(geometry_, *data_, pose_);
  tip_ = data_->X_BT.translation();
  json caps = json::array();
  for (int i = 0; i < pose_.capsule_count; ++i) {
    const auto& c = pose_.capsules[i];
    caps.push_back({mm(c.axis.a.x()), mm(c.axis.a.y()), mm(c.axis.a.z()), mm(c.axis.b.x()), mm(c.axis.b.y()),
                    mm(c.axis.b.z()), c.radius});
  }
  json sew = nullptr;
  if (pose_.has_plane) sew = json::array({vec(pose_.plane.a), vec(pose_.plane.b), vec(pose_.plane.c)});
  return json{{"caps", caps}, {"sew", sew}, {"tip", vec(tip_)}};
}

json obstacles_json(const scene::Scene& scene) {
  const Eigen::Isometry3d X_BW = scene.robot.X_WB.inverse();
  json list = json::array();
  for (const scene::Obstacle& o : scene.obstacles) {
    const Eigen::Isometry3d X_BO = X_BW * o.X_WO;
    const Eigen::Quaterniond q(X_BO.rotation());
    json j = {{"name", o.name},
              {"id", o.id},
              {"shape", scene::to_string(o.shape)},
              {"p", vec(Eigen::Vector3d(X_BO.translation()))},
              {"q", json::array({q.w(), q.x(), q.y(), q.z()})}};
    if (o.shape == scene::Shape::kBox) j["size"] = vec(o.box_size);
    j["radius"] = o.radius;
    j["length"] = o.length;
    list.push_back(std::move(j));
  }
  return list;
}

json movers_json(const scene::Scene& scene, double t) {
  const Eigen::Isometry3d X_BW = scene.robot.X_WB.inverse();
  json list = json::array();
  for (const scene::Obstacle& o : scene.obstacles) {
    if (!o.motion.changes()) continue;
    const Eigen::Isometry3d X_BO = X_BW * scene::pose_at(o, t);
    const Eigen::Quaterniond q(X_BO.rotation());
    list.push_back({{"name", o.name},
                    {"present", scene::present_at(o, t)},
                    {"p", vec(Eigen::Vector3d(X_BO.translation()))},
                    {"q", json::array({q.w(), q.x(), q.y(), q.z()})}});
  }
  return list;
}

json witnesses_json(const msg::DistanceReport& r) {
  json list = json::array();
  const std::uint32_t n = std::min<std::uint32_t>(r.count, 8);
  for (std::uint32_t k = 0; k < n; ++k) {
    const msg::Witness& w = r.witnesses[k];
    list.push_back({mm(w.p_B_arm[0]), mm(w.p_B_arm[1]), mm(w.p_B_arm[2]), mm(w.p_B_obstacle[0]),
                    mm(w.p_B_obstacle[1]), mm(w.p_B_obstacle[2]), w.distance, w.arm_part, w.obstacle_id});
  }
  return list;
}

json status_json(const msg::ControllerStatus& s) {
  // The laws' diagnostics by name, in the controller's slot order (NaN, not computed: null).
  json diagnostics = json::array();
  for (std::uint32_t k = 0; k < s.diagnostic_count && k < 8; ++k) {
    const msg::Diagnostic& d = s.diagnostics[k];
    diagnostics.push_back({std::string(d.name, strnlen(d.name, sizeof(d.name))), number_or_null(d.value)});
  }
  return {{"mode", s.mode},
          {"law", std::string(s.law, strnlen(s.law, sizeof(s.law)))},
          {"diagnostics", diagnostics},
          {"d_min", number_or_null(s.d_min)},
          {"ee_error", s.ee_position_error},
          {"ee_orientation_error", s.ee_orientation_error},
          {"repulsion", s.repulsion}};
}

json history_json(const std::vector<HistoryPoint>& points) {
  json t = json::array(), d = json::array(), psi = json::array(), tip = json::array(), ref = json::array();
  for (const HistoryPoint& p : points) {
    t.push_back(std::round(p.t * 1e3) * 1e-3);
    d.push_back(number_or_null(p.d_min));
    psi.push_back(number_or_null(p.psi));
    for (int i = 0; i < 3; ++i) {
      tip.push_back(std::isfinite(p.tip[i]) ? json(mm(p.tip[i])) : json(nullptr));
      ref.push_back(std::isfinite(p.ref[i]) ? json(mm(p.ref[i])) : json(nullptr));
    }
  }
  return {{"type", "history"}, {"t", t}, {"d_min", d}, {"psi", psi}, {"tip", tip}, {"ref", ref}};
}

void ClosestApproach::add(const msg::DistanceReport& r, double t_s) {
  ++reports;
  if (std::isfinite(r.min_distance) && r.count > 0 && r.min_distance < d) {
    d = r.min_distance;
    t = t_s;
  }
}

json ClosestApproach::to_json() const {
  return {{"d", number_or_null(d)}, {"t", t}, {"reports", reports}};
}

}  // namespace selfmotion::viewer
