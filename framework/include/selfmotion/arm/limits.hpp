// Joint positions against the model's limits, in words (a pre-flight check: a start outside the
// limits is refused before the first torque).
//
// joint_limit_violation says which joint is out first, with its value and its limits, e.g.
//   joint 1 (joint_a1) at 3.491 rad is outside [-2.967, 2.967] rad; as degrees, 3.491 deg would fit
// The degrees hint is for values given in radians: a number written in degrees where radians
// were expected (200 for 200 deg) is out of range far more often than a true start.
// Not real-time (it builds a string); the test itself allocates nothing until it fails.
#pragma once

#include <string>

#include "selfmotion/arm/model.hpp"
#include "selfmotion/arm/types.hpp"

namespace selfmotion::arm {

enum class AngleUnit { kRadians, kDegrees };

// Empty when every joint of q (7 values in `unit`) is within [lower, upper] (+ tolerance, rad),
// else the first violation in words. NaN counts as outside.
std::string joint_limit_violation(const ArmModel& model, const Vector7& q, AngleUnit unit, double tolerance = 1e-9);

}  // namespace selfmotion::arm
