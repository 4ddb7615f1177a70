// ArmData: the preallocated workspace of the 7-joint path, built once from an ArmModel.
//
// The kinematics, dynamics and arm-angle functions write their results here and allocate
// nothing. One ArmData per thread; it is only valid with the model it was built from.
#pragma once

#include <array>

#include "selfmotion/arm/model.hpp"
#include "selfmotion/arm/types.hpp"

namespace selfmotion::arm {

// Bits of ArmAngleData::status. Where one is set the quantity it guards is not computed.
enum ArmAngleFlag : unsigned {
  kArmAngleOk = 0,
  kElbowStretched = 1u << 0,     // rho below min_rho: no arm plane; psi held, J_N and n_q zero
  kWristAtShoulder = 1u << 1,    // |w| below min_w: no shoulder-wrist axis; as above
  kSelfMotionBlind = 1u << 2,    // |J_N k| below min_jn_k: self-motion does not move psi; n_q zero
  kReferenceParallel = 1u << 3,  // fixed reference along u: psi undefined; psi held, J_N zero
  kTaskSingular = 1u << 4,       // J lost rank (manipulability below min): k is not unique
  kNotActivated = 1u << 5,       // the transported reference could not be activated yet
};

struct ArmAngleData {
  Eigen::Vector3d p_BS = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_BE = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_BW = Eigen::Vector3d::Zero();
  Eigen::Vector3d u_B = Eigen::Vector3d::UnitZ();       // unit shoulder-wrist axis
  Eigen::Vector3d e_perp_B = Eigen::Vector3d::Zero();   // elbow lever, perpendicular to u
  Eigen::Vector3d n_B = Eigen::Vector3d::Zero();        // unit normal of the arm plane S-E-W
  Eigen::Vector3d v_ref_B = Eigen::Vector3d::Zero();    // the reference psi is measured from
  double rho = 0.0;             // |e_perp| [m]
  double w_norm = 0.0;          // |W - S| [m]
  double psi = 0.0;             // arm angle [rad]
  double jn_k = 0.0;            // J_N k [rad per unit null-space motion]
  double manipulability = 0.0;  // sqrt(det(J J^T))
  double h_N = 0.0;             // J_N_dot q_dot [rad/s^2], written by arm_angle_bias
  RowVector7 J_N = RowVector7::Zero();
  Vector7 k = Vector7::Zero();    // unit vector spanning ker J (sign arbitrary)
  Vector7 n_q = Vector7::Zero();  // k / (J_N k): J n_q = 0, J_N n_q = 1
  Matrix3x7 J_pE = Matrix3x7::Zero();
  Matrix3x7 J_pW = Matrix3x7::Zero();
  unsigned status = kNotActivated;  // ArmAngleFlag bits
};

struct ArmData {
  // Throws ModelError unless the model has 7 joints.
  explicit ArmData(const ArmModel& model);

  // forward_kinematics
  std::array<Eigen::Isometry3d, kDof + 1> X_BL;  // body frames in B; X_BL[0] = identity
  std::array<Eigen::Vector3d, kDof> z_B;         // unit joint axes in B
  std::array<Eigen::Vector3d, kDof + 1> p_BC;    // body centres of mass in B
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();

  // tip_jacobian: [v_T; w] = J_BT q_dot, v_T the tip point's velocity, w the angular velocity
  Matrix6x7 J_BT = Matrix6x7::Zero();

  // tip_bias_acceleration: J_dot q_dot, and per body what point_bias_acceleration needs
  Vector6 tip_bias = Vector6::Zero();
  std::array<Eigen::Vector3d, kDof + 1> w_B;       // body angular velocities
  std::array<Eigen::Vector3d, kDof + 1> wdot_B;    // their rates at q_ddot = 0
  std::array<Eigen::Vector3d, kDof + 1> a_BLo;     // body-origin accelerations at q_ddot = 0

  // dynamics
  Matrix7 M = Matrix7::Zero();    // mass_matrix
  Vector7 nle = Vector7::Zero();  // nonlinear_effects: C(q, q_dot) q_dot + g(q)
  Vector7 g = Vector7::Zero();    // gravity_torques
  Vector7 tau = Vector7::Zero();  // inverse_dynamics: M q_ddot + C q_dot + g
  std::array<Eigen::Matrix3d, kDof + 1> I_BC;  // body inertias about their C, axes of B

  ArmAngleData arm_angle;
};

}  // namespace selfmotion::arm
