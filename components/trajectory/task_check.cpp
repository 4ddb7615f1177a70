#include "task_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Cholesky>

#include "rest_to_rest.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace selfmotion::trajectory {

namespace {

// Millimetres, without "-0.000" for a rounding error's sign.
double tidy(double x) { return std::abs(x) < 5e-4 ? 0.0 : x; }

std::string fmt3(const Eigen::Vector3d& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.3f, %.3f, %.3f)", tidy(v.x()), tidy(v.y()), tidy(v.z()));
  return b;
}

std::string num(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string quat(const Eigen::Quaterniond& q) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.4g, %.4g, %.4g, %.4g)", q.w(), q.x(), q.y(), q.z());
  return b;
}

std::string out_of_reach(const arm::ReachResult& r, const arm::SrsReach& reach) {
  if (r.outside > 0) {
    return "its wrist centre " + fmt3(r.p_BW) + " m is " + num("%.3f", r.sw) + " m from the shoulder, " +
           num("%.3f", r.outside) + " m beyond the arm's reach of " + num("%.3f", reach.sw_max) + " m";
  }
  return "its wrist centre " + fmt3(r.p_BW) + " m is " + num("%.3f", r.sw) + " m from the shoulder, " +
         num("%.3f", -r.outside) + " m closer than the elbow's limits allow (" + num("%.3f", reach.sw_min) + " m)";
}

}  // namespace

TaskCheck::TaskCheck(std::shared_ptr<const arm::ArmModel> model)
    : model_(std::move(model)), reach_(arm::make_srs_reach(*model_)), data_(*model_) {
  for (int i = 0; i < arm::kDof; ++i) v_max_[i] = model_->joints()[static_cast<std::size_t>(i)].velocity;
}

std::string TaskCheck::check_reach(const CartesianPath& path, std::size_t segments) const {
  const auto& segs = path.segments();
  segments = std::min(segments, segs.size());
  for (std::size_t i = 0; i <= segments; ++i) {
    // Waypoint i is the start of segment i, or the end of the last one.
    const bool last = i == segments;
    const auto& seg = segs[last ? i - 1 : i];
    const Eigen::Vector3d p = last ? Eigen::Vector3d(seg.p_a + seg.dp) : seg.p_a;
    const Eigen::Quaterniond q =
        last ? seg.quat_a * Eigen::Quaterniond(Eigen::AngleAxisd(seg.angle, seg.axis_body)) : seg.quat_a;
    const arm::ReachResult r = arm::srs_reach(reach_, p, q.toRotationMatrix(), 1e-9);
    if (!r.reachable) {
      return "waypoint " + std::to_string(i) + " at " + fmt3(p) + " m with orientation (w x y z) " + quat(q) +
             " is out of reach: " + out_of_reach(r, reach_);
    }
  }
  for (std::size_t i = 0; i < segments; ++i) {
    const SegmentMiss miss = first_miss(segs[i]);
    if (miss.s >= 0) {
      return "segment " + std::to_string(i) + " (waypoint " + std::to_string(i) + " -> " + std::to_string(i + 1) +
             ") leaves the arm's reach " + num("%.0f", 100 * miss.s) + " % of the way, at " + fmt3(miss.p) + " m: " +
             out_of_reach(miss.reach, reach_);
    }
  }
  return {};
}

TaskCheck::SegmentMiss TaskCheck::first_miss(const CartesianPath::Segment& seg) const noexcept {
  constexpr int kSamples = 200;
  for (int k = 1; k < kSamples; ++k) {
    const double s = static_cast<double>(k) / kSamples;
    const Eigen::Vector3d p = seg.p_a + s * seg.dp;
    const Eigen::Quaterniond q = seg.quat_a * Eigen::Quaterniond(Eigen::AngleAxisd(seg.angle * s, seg.axis_body));
    const arm::ReachResult r = arm::srs_reach(reach_, p, q.toRotationMatrix(), 1e-9);
    if (!r.reachable) return SegmentMiss{s, p, r};
  }
  return {};
}

arm::ReachResult TaskCheck::reach(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) const noexcept {
  return arm::srs_reach(reach_, p, q.toRotationMatrix(), 1e-9);
}

std::string TaskCheck::goal_out_of_reach(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) const {
  const arm::ReachResult r = reach(p, q);
  if (r.reachable) return {};
  return "the goal at " + fmt3(p) + " m with orientation (w x y z) " + quat(q) + " is out of reach: " +
         out_of_reach(r, reach_);
}

std::string TaskCheck::check_goal_segment(const CartesianPath::Segment& seg) const {
  const SegmentMiss miss = first_miss(seg);
  if (miss.s < 0) return {};
  return "the straight line from the reference at " + fmt3(seg.p_a) + " m to the goal at " +
         fmt3(Eigen::Vector3d(seg.p_a + seg.dp)) + " m leaves the arm's reach " + num("%.0f", 100 * miss.s) +
         " % of the way, at " + fmt3(miss.p) + " m: " + out_of_reach(miss.reach, reach_);
}

std::string TaskCheck::check_start(const CartesianPath& path, const arm::Vector7& q, double tolerance_m,
                                   double tolerance_rad) {
  arm::forward_kinematics(*model_, data_, q);
  const auto& seg = path.segments().front();
  const Eigen::Vector3d p_tool = data_.X_BT.translation();
  const double d = (p_tool - seg.p_a).norm();
  if (d > tolerance_m) {
    return "the task starts " + num("%.3f", d) + " m from the measured tool position: waypoint 0 is " +
           fmt3(seg.p_a) + " m, the tool is at " + fmt3(p_tool) + " m (start_tolerance " + num("%.3g", tolerance_m) +
           " m); start the arm there or make waypoint 0 the tool's position";
  }
  const Eigen::Quaterniond q_tool(data_.X_BT.linear());
  const double angle = q_tool.angularDistance(seg.quat_a);
  if (angle > tolerance_rad) {
    return "the task starts " + num("%.1f", angle * 180.0 / M_PI) +
           " deg from the measured tool orientation: waypoint 0's is (w x y z) " + quat(seg.quat_a) +
           ", the tool's " + quat(q_tool) + " (start_orientation_tolerance_deg " +
           num("%.3g", tolerance_rad * 180.0 / M_PI) + ")";
  }
  return {};
}

arm::Vector7 TaskCheck::rate(const arm::Vector7& q, const arm::Vector6& x_s) {
  arm::forward_kinematics(*model_, data_, q);
  arm::tip_jacobian(*model_, data_);
  const arm::Matrix6x7& J = data_.J_BT;
  const arm::Vector7 w = v_max_.cwiseProduct(v_max_);
  const Eigen::Matrix<double, 6, 6> A = J * w.asDiagonal() * J.transpose();
  return w.asDiagonal() * J.transpose() * A.ldlt().solve(x_s);
}

SegmentPeaks TaskCheck::peaks(const CartesianPath::Segment& seg, const arm::Vector7& q0) {
  SegmentPeaks out;
  arm::Vector6 x_s;
  x_s << seg.dp, seg.axis_B * seg.angle;
  // The same grid of u whatever the duration, so the peaks scale exactly with 1/T and 1/T^2.
  const int n = kSamplesPerSegment;
  const double du = 1.0 / n;
  std::vector<double> s(static_cast<std::size_t>(n) + 1);
  std::vector<Septic> sp(s.size());
  for (int j = 0; j <= n; ++j) {
    sp[static_cast<std::size_t>(j)] = septic(j * du);
    s[static_cast<std::size_t>(j)] = sp[static_cast<std::size_t>(j)].s;
  }
  // q along s (RK4 between the grid's s values), and q' = dq/ds at every grid point.
  std::vector<arm::Vector7> q(s.size()), qs(s.size());
  q[0] = q0;
  qs[0] = rate(q0, x_s);
  for (std::size_t j = 1; j < s.size(); ++j) {
    const double h = s[j] - s[j - 1];
    const arm::Vector7 k1 = qs[j - 1];
    const arm::Vector7 k2 = rate(q[j - 1] + 0.5 * h * k1, x_s);
    const arm::Vector7 k3 = rate(q[j - 1] + 0.5 * h * k2, x_s);
    const arm::Vector7 k4 = rate(q[j - 1] + h * k3, x_s);
    q[j] = q[j - 1] + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    qs[j] = rate(q[j], x_s);
    if (!q[j].allFinite() || !qs[j].allFinite()) {
      out.finite = false;
      return out;
    }
  }
  // q_u = q' s_u; q_uu = (d/du q') s_u + q' s_uu, d/du q' by central differences over u.
  for (std::size_t j = 0; j < s.size(); ++j) {
    const arm::Vector7 q_u = qs[j] * sp[j].ds;
    arm::Vector7 dqs_du = arm::Vector7::Zero();
    if (j > 0 && j + 1 < s.size()) dqs_du = (qs[j + 1] - qs[j - 1]) / (2 * du);
    const arm::Vector7 q_uu = dqs_du * sp[j].ds + qs[j] * sp[j].dds;
    out.q_u = out.q_u.cwiseMax(q_u.cwiseAbs());
    out.q_uu = out.q_uu.cwiseMax(q_uu.cwiseAbs());
  }
  out.q_end = q.back();
  return out;
}

double TaskCheck::shortest_duration(const SegmentPeaks& p, double margin, const arm::Vector7& a_max,
                                    int* joint) const {
  double t_min = 0.0;
  for (int i = 0; i < arm::kDof; ++i) {
    const double t = std::max(p.q_u[i] / (margin * v_max_[i]), std::sqrt(p.q_uu[i] / (margin * a_max[i])));
    if (t > t_min) {
      t_min = t;
      if (joint) *joint = i;
    }
  }
  return t_min;
}

std::string TaskCheck::check_feasibility(const CartesianPath& path, std::size_t segments, const arm::Vector7& q0,
                                         double margin, const arm::Vector7& a_max) {
  const auto& segs = path.segments();
  arm::Vector7 q = q0;
  for (std::size_t i = 0; i < std::min(segments, segs.size()); ++i) {
    const auto& seg = segs[i];
    const std::string name = "segment " + std::to_string(i) + " (waypoint " + std::to_string(i) + " -> " +
                             std::to_string(i + 1) + ", " + num("%.4g", seg.duration) + " s)";
    const SegmentPeaks p = peaks(seg, q);
    if (!p.finite) return name + " passes through a singularity of the arm (its joint motion is unbounded)";
    int j = 0;
    const double t_min = shortest_duration(p, margin, a_max, &j);
    if (seg.duration < t_min * (1.0 - 1e-12)) {
      const double T = seg.duration;
      return name + " is too fast for joint " + std::to_string(j + 1) + ": peak velocity " +
             num("%.4g", p.q_u[j] / T) + " rad/s against " + num("%.3g", margin) + " x " + num("%.4g", v_max_[j]) +
             " rad/s, peak acceleration " + num("%.4g", p.q_uu[j] / (T * T)) + " rad/s^2 against " +
             num("%.3g", margin) + " x " + num("%.4g", a_max[j]) + " rad/s^2; the shortest duration that would do is " +
             num("%.4g", t_min) + " s";
    }
    q = p.q_end;
  }
  return {};
}

}  // namespace selfmotion::trajectory
