#include "selfmotion/arm/kinematics.hpp"

#include <cmath>

namespace selfmotion::arm {
namespace {

// Rodrigues: rotation by q about the unit axis a.
Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& a, double q) {
  const double c = std::cos(q), s = std::sin(q), t = 1.0 - c;
  Eigen::Matrix3d R;
  R << c + t * a.x() * a.x(), t * a.x() * a.y() - s * a.z(), t * a.x() * a.z() + s * a.y(),
      t * a.x() * a.y() + s * a.z(), c + t * a.y() * a.y(), t * a.y() * a.z() - s * a.x(),
      t * a.x() * a.z() - s * a.y(), t * a.y() * a.z() + s * a.x(), c + t * a.z() * a.z();
  return R;
}

// Acceleration of a point of a body at offset r from a point of acceleration a.
Eigen::Vector3d carry(const Eigen::Vector3d& a, const Eigen::Vector3d& w, const Eigen::Vector3d& wdot,
                      const Eigen::Vector3d& r) {
  return a + wdot.cross(r) + w.cross(w.cross(r));
}

}  // namespace

void forward_kinematics(const ArmModel& model, ArmData& data, const Vector7& q) noexcept {
  const std::vector<JointInfo>& joints = model.joints();
  const std::vector<BodyInertia>& bodies = model.bodies();
  for (int k = 1; k <= kDof; ++k) {
    const JointInfo& j = joints[k - 1];
    const Eigen::Isometry3d& X_BP = data.X_BL[k - 1];
    const Eigen::Matrix3d R_BJ = X_BP.linear() * j.X_PJ.linear();
    Eigen::Isometry3d& X_BL = data.X_BL[k];
    X_BL.linear().noalias() = R_BJ * axis_rotation(j.axis_J, q[k - 1]);
    X_BL.translation().noalias() = X_BP.linear() * j.X_PJ.translation() + X_BP.translation();
    data.z_B[k - 1].noalias() = R_BJ * j.axis_J;
    data.p_BC[k].noalias() = X_BL.linear() * bodies[k].p_LC + X_BL.translation();
  }
  data.p_BC[0] = bodies[0].p_LC;
  const FrameInfo& tip = model.tip();
  data.X_BT = data.X_BL[tip.body] * tip.X_LF;
}

void tip_jacobian(const ArmModel& model, ArmData& data) noexcept {
  const Eigen::Vector3d& p_BT = data.X_BT.translation();
  const int tip_body = model.tip().body;
  for (int i = 0; i < kDof; ++i) {
    if (i < tip_body) {
      data.J_BT.col(i).head<3>() = data.z_B[i].cross(p_BT - data.X_BL[i + 1].translation());
      data.J_BT.col(i).tail<3>() = data.z_B[i];
    } else {
      data.J_BT.col(i).setZero();
    }
  }
}

void point_jacobian(const ArmModel&, const ArmData& data, int body, const Eigen::Vector3d& p_BP,
                    Matrix3x7& J_pP) noexcept {
  for (int i = 0; i < kDof; ++i) {
    if (i < body)
      J_pP.col(i) = data.z_B[i].cross(p_BP - data.X_BL[i + 1].translation());
    else
      J_pP.col(i).setZero();
  }
}

void tip_bias_acceleration(const ArmModel& model, ArmData& data, const Vector7& q_dot) noexcept {
  // Body k's origin lies on joint k's axis, so it moves as a point of body k - 1.
  for (int k = 1; k <= kDof; ++k) {
    const Eigen::Vector3d r = data.X_BL[k].translation() - data.X_BL[k - 1].translation();
    data.a_BLo[k] = carry(data.a_BLo[k - 1], data.w_B[k - 1], data.wdot_B[k - 1], r);
    const Eigen::Vector3d w_joint = data.z_B[k - 1] * q_dot[k - 1];
    data.wdot_B[k] = data.wdot_B[k - 1] + data.w_B[k - 1].cross(w_joint);
    data.w_B[k] = data.w_B[k - 1] + w_joint;
  }
  const int b = model.tip().body;
  data.tip_bias.head<3>() = point_bias_acceleration(data, b, data.X_BT.translation());
  data.tip_bias.tail<3>() = data.wdot_B[b];
}

Eigen::Vector3d point_bias_acceleration(const ArmData& data, int body, const Eigen::Vector3d& p_BP) noexcept {
  return carry(data.a_BLo[body], data.w_B[body], data.wdot_B[body], p_BP - data.X_BL[body].translation());
}

}  // namespace selfmotion::arm
