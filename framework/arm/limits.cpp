#include "selfmotion/arm/limits.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace selfmotion::arm {

namespace {

std::string format(const char* fmt, double a, double b, double c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

}  // namespace

std::string joint_limit_violation(const ArmModel& model, const Vector7& q, AngleUnit unit, double tolerance) {
  constexpr double kDeg = 180.0 / std::numbers::pi;
  for (int i = 0; i < kDof; ++i) {
    const JointInfo& j = model.joints()[static_cast<std::size_t>(i)];
    const double rad = unit == AngleUnit::kDegrees ? q[i] / kDeg : q[i];
    if (rad >= j.lower - tolerance && rad <= j.upper + tolerance) continue;
    std::string m = "joint " + std::to_string(i + 1) + " (" + j.name + ") at ";
    if (unit == AngleUnit::kDegrees) {
      m += format("%.4g deg (%.4g rad) is outside [%.4g, ", q[i], rad, j.lower * kDeg) +
           format("%.4g] deg ([%.4g, %.4g] rad)", j.upper * kDeg, j.lower, j.upper);
    } else {
      m += format("%.4g rad is outside [%.4g, %.4g] rad", rad, j.lower, j.upper);
      const double as_degrees = q[i] / kDeg;
      if (std::isfinite(q[i])) {
        const bool fits = as_degrees >= j.lower - tolerance && as_degrees <= j.upper + tolerance;
        m += format("; as degrees, %.4g deg (%.4g rad) would ", q[i], as_degrees, 0) +
             (fits ? "fit: was it given in degrees?" : "also be outside");
      }
    }
    return m;
  }
  return {};
}

}  // namespace selfmotion::arm
