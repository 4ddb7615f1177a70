#include "joint_path_spline.hpp"

#include <cmath>

namespace selfmotion::trajectory {

const char* to_string(PathError e) noexcept {
  switch (e) {
    case PathError::kOk: return "ok";
    case PathError::kTooFew: return "expected at least 2 waypoints";
    case PathError::kTooMany: return "more waypoints than the trajectory component holds (512)";
    case PathError::kNotIncreasing: return "expected strictly increasing time_from_start";
    case PathError::kNegativeTime: return "expected time_from_start >= 0";
    case PathError::kNotFinite: return "expected finite q, q_dot and time_from_start";
  }
  return "unknown path error";
}

PathError JointPathSpline::check(std::uint32_t n) const noexcept {
  for (std::uint32_t i = 0; i < n; ++i) {
    const JointWaypoint& w = staging_[i];
    if (!std::isfinite(w.time_from_start) || !w.q.allFinite() || !w.q_dot.allFinite()) return PathError::kNotFinite;
    if (w.time_from_start < 0) return PathError::kNegativeTime;
    if (i > 0 && !(w.time_from_start > staging_[i - 1].time_from_start)) return PathError::kNotIncreasing;
  }
  return PathError::kOk;
}

void JointPathSpline::evaluate(double t, JointSample& out) const noexcept {
  out.q_dot.setZero();
  out.q_ddot.setZero();
  out.done = false;
  if (n_ == 0) return;
  if (t < waypoints_[0].time_from_start) {
    out.q = waypoints_[0].q;
    return;
  }
  if (t >= waypoints_[n_ - 1].time_from_start) {
    out.q = waypoints_[n_ - 1].q;
    out.done = true;
    return;
  }
  // Binary search for the interval [t_k, t_k+1) holding t.
  std::uint32_t lo = 0, hi = n_ - 1;
  while (hi - lo > 1) {
    const std::uint32_t mid = (lo + hi) / 2;
    if (waypoints_[mid].time_from_start <= t) lo = mid;
    else hi = mid;
  }
  const JointWaypoint& a = waypoints_[lo];
  const JointWaypoint& b = waypoints_[hi];
  const double h = b.time_from_start - a.time_from_start;
  const double u = (t - a.time_from_start) / h;
  const double u2 = u * u, u3 = u2 * u;
  // Hermite basis h00, h10, h01, h11 and their derivatives with respect to u.
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
  const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1, d01 = -d00, d11 = 3 * u2 - 2 * u;
  const double e00 = 12 * u - 6, e10 = 6 * u - 4, e01 = -e00, e11 = 6 * u - 2;
  out.q = h00 * a.q + (h10 * h) * a.q_dot + h01 * b.q + (h11 * h) * b.q_dot;
  out.q_dot = (d00 * a.q + (d10 * h) * a.q_dot + d01 * b.q + (d11 * h) * b.q_dot) / h;
  out.q_ddot = (e00 * a.q + (e10 * h) * a.q_dot + e01 * b.q + (e11 * h) * b.q_dot) / (h * h);
}

}  // namespace selfmotion::trajectory
