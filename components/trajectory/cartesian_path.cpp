#include "cartesian_path.hpp"

#include <algorithm>
#include <cmath>

#include "rest_to_rest.hpp"

namespace selfmotion::trajectory {

namespace {

std::string plural(std::size_t n, const char* word) { return std::to_string(n) + " " + word + (n == 1 ? "" : "s"); }

bool all_finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace

std::string CartesianPath::build(const std::vector<double>& waypoints, const std::vector<double>& durations,
                                 const std::vector<double>& orientations_wxyz, double start_hold_s) {
  if (waypoints.size() % 3 != 0) {
    return "waypoints: expected x,y,z triples (a multiple of 3 values), got " + plural(waypoints.size(), "value");
  }
  const std::size_t n = waypoints.size() / 3;
  if (n < 2) return "waypoints: expected at least 2 points (6 values), got " + plural(n, "point");
  if (!all_finite(waypoints)) return "waypoints: expected finite numbers, got a NaN or infinity";
  if (durations.size() != n - 1) {
    return "durations: expected one duration per segment (" + std::to_string(n - 1) + " for " + std::to_string(n) +
           " waypoints), got " + plural(durations.size(), "value");
  }
  for (std::size_t i = 0; i < durations.size(); ++i) {
    if (!(durations[i] > 0) || !std::isfinite(durations[i])) {
      return "durations: expected every duration > 0 s, got " + std::to_string(durations[i]) + " for segment " +
             std::to_string(i);
    }
  }
  if (orientations_wxyz.size() != 4 && orientations_wxyz.size() != 4 * n) {
    return "orientation_wxyz: expected 4 values (one orientation for every waypoint) or " + std::to_string(4 * n) +
           " (one per waypoint), got " + plural(orientations_wxyz.size(), "value");
  }
  if (!(start_hold_s >= 0) || !std::isfinite(start_hold_s)) {
    return "start_hold_s: expected a time >= 0 s, got " + std::to_string(start_hold_s);
  }

  std::vector<Eigen::Quaterniond> quats(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = orientations_wxyz.size() == 4 ? 0 : 4 * i;
    Eigen::Quaterniond q(orientations_wxyz[k], orientations_wxyz[k + 1], orientations_wxyz[k + 2],
                         orientations_wxyz[k + 3]);
    const double norm = q.norm();
    if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-3) {
      return "orientation_wxyz: expected a unit quaternion (w, x, y, z) for waypoint " + std::to_string(i) +
             ", got norm " + std::to_string(norm);
    }
    q.normalize();
    // Same hemisphere as the previous one: the published quaternion never flips sign.
    if (i > 0 && q.dot(quats[i - 1]) < 0) q.coeffs() = -q.coeffs();
    quats[i] = q;
  }

  segments_.clear();
  start_hold_ = start_hold_s;
  double T = start_hold_s;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    Segment s;
    s.T_begin = T;
    s.duration = durations[i];
    s.p_a = Eigen::Vector3d(waypoints[3 * i], waypoints[3 * i + 1], waypoints[3 * i + 2]);
    s.dp = Eigen::Vector3d(waypoints[3 * i + 3], waypoints[3 * i + 4], waypoints[3 * i + 5]) - s.p_a;
    s.quat_a = quats[i];
    const Eigen::Quaterniond rel = quats[i].conjugate() * quats[i + 1];  // R_a^T R_b, w >= 0
    const double vnorm = rel.vec().norm();
    s.angle = 2.0 * std::atan2(vnorm, rel.w());
    s.axis_body = vnorm > 1e-15 ? Eigen::Vector3d(rel.vec() / vnorm) : Eigen::Vector3d::UnitX();
    s.axis_B = quats[i] * s.axis_body;
    segments_.push_back(s);
    T += durations[i];
  }
  end_ = T;
  return {};
}

void CartesianPath::evaluate(double T, double sigma, double sigma_dot, CartesianSample& out) const noexcept {
  // The segment containing T; before the first and after the last, the nearest end at rest.
  std::size_t i = 0;
  while (i + 1 < segments_.size() && T >= segments_[i + 1].T_begin) ++i;
  const Segment& seg = segments_[i];
  const Septic sp = septic((T - seg.T_begin) / seg.duration);
  // Chain rule through u = (T - T_begin) / D and T(t).
  const double D = seg.duration;
  const double s_dot = sp.ds / D * sigma;
  const double s_ddot = sp.dds / (D * D) * sigma * sigma + sp.ds / D * sigma_dot;
  out.p_B = seg.p_a + seg.dp * sp.s;
  out.v_B = seg.dp * s_dot;
  out.a_B = seg.dp * s_ddot;
  out.quat_B = seg.quat_a * Eigen::Quaterniond(Eigen::AngleAxisd(seg.angle * sp.s, seg.axis_body));
  out.w_B = seg.axis_B * (seg.angle * s_dot);
  out.alpha_B = seg.axis_B * (seg.angle * s_ddot);
  const double motion = end_ - start_hold_;
  out.progress = motion > 0 ? std::clamp((T - start_hold_) / motion, 0.0, 1.0) : 1.0;
}

}  // namespace selfmotion::trajectory
