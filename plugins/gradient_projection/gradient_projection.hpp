// The pieces of the gradient_projection law (docs/CONTROL_LAWS.md, "gradient_projection (the
// peer law)") that are plain functions or small structs: the repulsion magnitude, the position
// Jacobian of a witness point, and the emergency ramp. Real-time safe: no allocation, no lock,
// no throw. Written against the public arm and geometry libraries only.
#pragma once

#include <algorithm>

#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/arm/model.hpp"
#include "selfmotion/control/control_law.hpp"
#include "selfmotion/geometry/primitives.hpp"

namespace selfmotion::plugins::gradient_projection {

// Repulsion magnitude (AVOIDANCE.md §5, eq. 19 corrected, the same as the arm-angle law's):
//   f = 0 (d >= d_safe),  K (1/d - 1/d_safe) (d_lim < d < d_safe),  f_max = f(d_lim) (d <= d_lim).
struct Repulsion {
  double K = 6.0;        // N m
  double d_safe = 0.05;  // m
  double d_lim = 0.01;   // m
  double f_max() const noexcept { return K * (d_safe - d_lim) / (d_safe * d_lim); }
  double operator()(double d) const noexcept {
    if (d >= d_safe) return 0.0;
    if (d <= d_lim) return f_max();
    return K * (1.0 / d - 1.0 / d_safe);
  }
};

// The S-R-S centres and the tip in B at the current q (after forward_kinematics).
struct ArmPoints {
  Eigen::Vector3d S, E, W, T;
};

inline ArmPoints arm_points(const arm::ArmModel& model, const arm::ArmData& d) noexcept {
  const auto& srs = model.srs();
  return {d.X_BL[arm::kBodyOfS] * srs.p_LS, d.X_BL[arm::kBodyOfE] * srs.p_LE, d.X_BL[arm::kBodyOfW] * srs.p_LW,
          d.X_BT.translation()};
}

// The body a witness point is carried by. A capsule is symmetric about its axis, and the joint
// that spins it about that axis (3 for S-E, 5 for E-W, 7 for W-tip) moves its surface only
// tangentially, so the choice among the bodies a capsule encloses does not change n^T J_p.
// Other parts: the body of the nearest segment of the chain base-S-E-W-tip.
inline int witness_body(control::ArmPart part, const Eigen::Vector3d& p, const ArmPoints& a) noexcept {
  switch (part) {
    case control::ArmPart::kUpperArm: return arm::kBodyOfE;  // S-E: body 3
    case control::ArmPart::kForearm: return arm::kBodyOfW;   // E-W: body 4
    case control::ArmPart::kWrist: return arm::kDof;         // W-tip: the last body
    default: break;
  }
  const geometry::Segment segments[4] = {{Eigen::Vector3d::Zero(), a.S}, {a.S, a.E}, {a.E, a.W}, {a.W, a.T}};
  const int bodies[4] = {1, arm::kBodyOfE, arm::kBodyOfW, arm::kDof};
  int best = 0;
  double best_d = geometry::segment_point(segments[0], p).distance;
  for (int i = 1; i < 4; ++i) {
    const double dist = geometry::segment_point(segments[i], p).distance;
    if (dist < best_d) best_d = dist, best = i;
  }
  return bodies[best];
}

// J_p (3x7) of the witness point p_B_arm: the point of the body carrying it, or, on the arm
// plane (the triangle S-E-W, no body), of the triangle point nearest to it, moving with the
// corners: p = a S + b E + c W gives J_p = b J_pE + c J_pW (S is fixed in the base). The
// witness lies off the triangle along the obstacle direction n by the plane's radius; the
// triangle point nearest to it is the one whose rate gives d_dot = n^T J_p q_dot.
inline void witness_jacobian(const arm::ArmModel& model, const arm::ArmData& d, const control::WitnessPair& w,
                             const ArmPoints& a, arm::Matrix3x7& J_p) noexcept {
  if (w.part != control::ArmPart::kArmPlane) {
    arm::point_jacobian(model, d, witness_body(w.part, w.p_B_arm, a), w.p_B_arm, J_p);
    return;
  }
  const geometry::Triangle tri{a.S, a.E, a.W};
  const Eigen::Vector3d p = geometry::triangle_point(tri, w.p_B_arm).p;
  // Barycentric coordinates of p (Ericson 3.4); a degenerate triangle gives no motion.
  const Eigen::Vector3d v0 = a.E - a.S, v1 = a.W - a.S, v2 = p - a.S;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  J_p.setZero();
  if (den <= 1e-12 * d00 * d11) return;
  const double b = (d11 * d20 - d01 * d21) / den, c = (d00 * d21 - d01 * d20) / den;
  arm::Matrix3x7 J_E, J_W;
  arm::point_jacobian(model, d, arm::kBodyOfE, a.E, J_E);
  arm::point_jacobian(model, d, arm::kBodyOfW, a.W, J_W);
  J_p = b * J_E + c * J_W;
}

// Emergency (AVOIDANCE.md §6, as nullspace_avoidance does it): entered when d_min < d_lim, left
// when d_min > d_lim + hysteresis; the task stiffness scale ramps to 0 and back by dt / ramp_s
// per cycle, down only while `yield` (no witness below d_lim that the null space cannot move:
// then the stiff task holds the tool where the trajectory's hold stops it).
struct EmergencyRamp {
  double d_lim = 0.01, hysteresis = 0.005, ramp_s = 0.03;
  bool emergency = false;
  double gain_scale = 1.0;

  void reset() noexcept {
    emergency = false;
    gain_scale = 1.0;
  }
  void step(double d_min, double dt, bool yield) noexcept {
    if (!emergency && d_min < d_lim) emergency = true;
    if (emergency && d_min > d_lim + hysteresis) emergency = false;
    const double ramp_step = dt / ramp_s;
    gain_scale = emergency && yield ? std::max(0.0, gain_scale - ramp_step) : std::min(1.0, gain_scale + ramp_step);
  }
};

// The arm-angle law's speed and acceleration bounds on self-motion, for a null-space command
// in joint space: the largest s in [0, 1] such that s a_N asks no joint to take its null-space
// velocity v_N past speed_ratio v_max (approached with time constant tau_s, as
// bound_self_motion_speed does along n_q) nor to accelerate by more than accel_ratio a_max.
// One scale for the whole vector keeps the command in the null space. A ratio of 0 is no bound.
inline double null_space_scale(const arm::Vector7& a_N, const arm::Vector7& v_N, const arm::Vector7& v_max,
                               double speed_ratio, double tau_s, double a_max, double accel_ratio) noexcept {
  double s = 1.0;
  for (int i = 0; i < arm::kDof; ++i) {
    const double a = a_N[i];
    if (a == 0.0) continue;
    if (speed_ratio > 0 && v_max[i] > 0) {
      // Allowed: (-speed_ratio v_max - v_N) / tau <= s a <= (speed_ratio v_max - v_N) / tau.
      const double hi = (speed_ratio * v_max[i] - v_N[i]) / tau_s, lo = (-speed_ratio * v_max[i] - v_N[i]) / tau_s;
      const double bound = a > 0 ? hi : lo;
      s = std::min(s, std::max(0.0, bound / a));
    }
    if (accel_ratio > 0 && a_max > 0) s = std::min(s, accel_ratio * a_max / std::abs(a));
  }
  return std::max(0.0, s);
}

}  // namespace selfmotion::plugins::gradient_projection
