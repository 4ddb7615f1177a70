#include "selfmotion/arm/reach.hpp"

#include <cmath>
#include <numbers>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace selfmotion::arm {

namespace {

// q in [lo, hi] modulo 2 pi (hi - lo may exceed 2 pi: then every angle is).
bool within(double q, double lo, double hi) {
  if (!(hi - lo < 2.0 * std::numbers::pi)) return true;
  const double k = std::ceil((lo - q) / (2.0 * std::numbers::pi));
  return q + k * 2.0 * std::numbers::pi <= hi;
}

}  // namespace

SrsReach make_srs_reach(const ArmModel& model) {
  require_srs(model);
  const SrsReport& srs = model.srs();
  ArmData data(model);
  SrsReach r;
  r.p_BS = srs.p_BS;
  // |W - S|^2 at q = (0, 0, 0, q4, 0, 0, 0): only q4 changes it.
  auto sw2 = [&](double q4) {
    Vector7 q = Vector7::Zero();
    q[3] = q4;
    forward_kinematics(model, data, q);
    return (data.X_BL[kBodyOfW] * srs.p_LW - srs.p_BS).squaredNorm();
  };
  forward_kinematics(model, data, Vector7::Zero());
  r.p_TW = data.X_BT.inverse() * (data.X_BL[kBodyOfW] * srs.p_LW);
  // sw2(q4) = a + b cos q4 + c sin q4.
  const double f0 = sw2(0.0), f1 = sw2(0.5 * std::numbers::pi), f2 = sw2(std::numbers::pi);
  const double a = 0.5 * (f0 + f2), b = 0.5 * (f0 - f2), c = f1 - a;
  const JointInfo& elbow = model.joints()[3];
  const double lo = std::isfinite(elbow.lower) ? elbow.lower : -std::numbers::pi;
  const double hi = std::isfinite(elbow.upper) ? elbow.upper : std::numbers::pi;
  auto f = [&](double q4) { return std::max(0.0, a + b * std::cos(q4) + c * std::sin(q4)); };
  double fmin = std::min(f(lo), f(hi)), fmax = std::max(f(lo), f(hi));
  const double q_max = std::atan2(c, b);  // b cos + c sin peaks here, and bottoms out half a turn on
  if (within(q_max, lo, hi)) fmax = a + std::hypot(b, c);
  if (within(q_max + std::numbers::pi, lo, hi)) fmin = std::max(0.0, a - std::hypot(b, c));
  r.sw_min = std::sqrt(fmin);
  r.sw_max = std::sqrt(fmax);
  return r;
}

ReachResult srs_reach(const SrsReach& reach, const Eigen::Vector3d& p_BT, const Eigen::Matrix3d& R_BT,
                      double tolerance) noexcept {
  ReachResult out;
  out.p_BW = p_BT + R_BT * reach.p_TW;
  out.sw = (out.p_BW - reach.p_BS).norm();
  if (out.sw > reach.sw_max) out.outside = out.sw - reach.sw_max;
  else if (out.sw < reach.sw_min) out.outside = out.sw - reach.sw_min;
  out.reachable = std::abs(out.outside) <= tolerance;
  return out;
}

}  // namespace selfmotion::arm
