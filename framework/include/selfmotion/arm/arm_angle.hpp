// The arm angle psi of an S-R-S arm and its null-space quantities (AVOIDANCE.md §2-3,
// the paper's eqs. 7-8 and 13-17 made continuous).
//
// With e = E - S, w = W - S, u = w/|w|, e_perp = e - (e.u) u, rho = |e_perp|,
// n = u x e_perp / rho, psi = atan2(u . (v x e_perp), v . e_perp) measured from a reference v:
// - transported (default): on activation v = e_perp / rho (psi = 0); every update rotates v by
//   the minimal rotation taking the previous u to the new one, then re-orthonormalises it. v has
//   no twist about u, so psi_dot = J_N q_dot with
//       J_N = (1/rho) n^T (J_pE - ((e.u)/|w|) J_pW).
//   psi depends on the path taken, not on q alone, and stays continuous wherever rho, |w| > 0.
// - fixed: v is the part of a fixed vector f (default: the joint-1 axis) normal to u. psi is a
//   function of q, undefined where u is parallel to f (jumps by pi across it); its rate adds
//   (f.u)/(|f_perp| |w|) (u x v)^T J_pW to the J_N above.
// k spans ker J (J the 6x7 tip Jacobian) and n_q = k / (J_N k), so J n_q = 0 and J_N n_q = 1.
// Degenerate cases are flagged in ArmAngleData::status (ArmAngleFlag), never divided by.
//
// make_arm_angle_reference runs at configuration time (allocates nothing, may throw);
// activate_arm_angle, update_arm_angle and arm_angle_bias are real-time safe.
#pragma once

#include "selfmotion/arm/data.hpp"

namespace selfmotion::arm {

enum class ArmAngleReferenceKind { kTransported, kFixed };

struct ArmAngleOptions {
  ArmAngleReferenceKind kind = ArmAngleReferenceKind::kTransported;
  Eigen::Vector3d fixed_B = Eigen::Vector3d::Zero();  // f for kFixed; zero: the joint-1 axis
  double min_rho = 1e-4;               // [m]
  double min_w = 1e-4;                 // [m]
  double min_jn_k = 1e-6;              // [rad] |J_N k| with |k| = 1
  double min_manipulability = 1e-10;   // sqrt(det(J J^T))
  double min_f_perp = 1e-6;            // sine of the angle between u and the fixed reference f
};

// The state an arm angle carries from one cycle to the next.
struct ArmAngleReference {
  ArmAngleOptions options;
  Eigen::Vector3d v_B = Eigen::Vector3d::Zero();  // transported reference, unit, normal to u_B
  Eigen::Vector3d u_B = Eigen::Vector3d::Zero();  // shoulder-wrist axis at the last update
  bool active = false;
};

// Throws ModelError unless the model is S-R-S (require_srs) and the options are valid.
ArmAngleReference make_arm_angle_reference(const ArmModel& model, ArmAngleOptions options = {});

// Starts the transported reference at the current arm plane (psi = 0). Returns false, and stays
// inactive, where there is no arm plane (rho or |w| too small). After forward_kinematics.
bool activate_arm_angle(const ArmModel& model, ArmData& data, ArmAngleReference& reference) noexcept;

// One cycle: transports the reference (activating it first if needed) and writes
// data.arm_angle (psi, rho, J_N, k, n_q, status). After forward_kinematics and tip_jacobian.
void update_arm_angle(const ArmModel& model, ArmData& data, ArmAngleReference& reference) noexcept;

// data.arm_angle.h_N = J_N_dot q_dot for the reference's kind (zero where J_N is not defined).
// After update_arm_angle and tip_bias_acceleration with the same q_dot.
void arm_angle_bias(const ArmModel& model, ArmData& data, const ArmAngleReference& reference,
                    const Vector7& q_dot) noexcept;

}  // namespace selfmotion::arm
