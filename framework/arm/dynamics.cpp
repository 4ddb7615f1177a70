// Dynamics in base-frame coordinates: every body's pose is already known from forward
// kinematics, so no quantity is carried from frame to frame.
#include "selfmotion/arm/dynamics.hpp"

namespace selfmotion::arm {
namespace {

void rotate_inertias(const ArmModel& model, ArmData& data) {
  for (int k = 1; k <= kDof; ++k) {
    const Eigen::Matrix3d& R = data.X_BL[k].linear();
    data.I_BC[k].noalias() = R * model.bodies()[k].I_C * R.transpose();
  }
}

// Recursive Newton-Euler (Craig's form, all vectors in B); gravity enters as a base acceleration.
void rnea(const ArmModel& model, ArmData& data, const Vector7& q_dot, const Vector7& q_ddot, Vector7& tau) {
  rotate_inertias(model, data);
  std::array<Eigen::Vector3d, kDof + 1> force, moment;  // Newton and Euler terms about C
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), wdot = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = -model.gravity_B();  // of the previous body's origin
  for (int k = 1; k <= kDof; ++k) {
    const Eigen::Vector3d& z = data.z_B[k - 1];
    const Eigen::Vector3d r = data.X_BL[k].translation() - data.X_BL[k - 1].translation();
    a += wdot.cross(r) + w.cross(w.cross(r));
    wdot += z * q_ddot[k - 1] + w.cross(z) * q_dot[k - 1];
    w += z * q_dot[k - 1];
    const Eigen::Vector3d c = data.p_BC[k] - data.X_BL[k].translation();
    const Eigen::Vector3d a_C = a + wdot.cross(c) + w.cross(w.cross(c));
    const Eigen::Matrix3d& I = data.I_BC[k];
    force[k] = model.bodies()[k].mass * a_C;
    moment[k] = I * wdot + w.cross(I * w);
  }
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();  // from body k + 1
  Eigen::Vector3d p_next = Eigen::Vector3d::Zero();
  for (int k = kDof; k >= 1; --k) {
    const Eigen::Vector3d& p = data.X_BL[k].translation();
    n = moment[k] + (data.p_BC[k] - p).cross(force[k]) + n + (p_next - p).cross(f);  // about p
    f += force[k];
    tau[k - 1] = data.z_B[k - 1].dot(n);
    p_next = p;
  }
}

}  // namespace

void mass_matrix(const ArmModel& model, ArmData& data) noexcept {
  rotate_inertias(model, data);
  // Composite bodies k..7 as spatial inertias about the base origin O: mass, first moment, I_O.
  double m = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_O = Eigen::Matrix3d::Zero();
  std::array<Eigen::Vector3d, kDof> v_O;  // velocity of O under a unit rate of each joint
  for (int i = 0; i < kDof; ++i) v_O[i] = data.X_BL[i + 1].translation().cross(data.z_B[i]);
  for (int j = kDof - 1; j >= 0; --j) {
    const BodyInertia& body = model.bodies()[j + 1];
    const Eigen::Vector3d& c = data.p_BC[j + 1];
    m += body.mass;
    h += body.mass * c;
    I_O += data.I_BC[j + 1] + body.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    // Spatial force about O of the composite moved by a unit acceleration of joint j.
    const Eigen::Vector3d& z = data.z_B[j];
    const Eigen::Vector3d n = I_O * z + h.cross(v_O[j]);
    const Eigen::Vector3d f = m * v_O[j] + z.cross(h);
    for (int i = 0; i <= j; ++i) {
      data.M(i, j) = data.z_B[i].dot(n) + v_O[i].dot(f);
      data.M(j, i) = data.M(i, j);
    }
  }
}

void inverse_dynamics(const ArmModel& model, ArmData& data, const Vector7& q_dot, const Vector7& q_ddot) noexcept {
  rnea(model, data, q_dot, q_ddot, data.tau);
}

void nonlinear_effects(const ArmModel& model, ArmData& data, const Vector7& q_dot) noexcept {
  rnea(model, data, q_dot, Vector7::Zero(), data.nle);
}

void gravity_torques(const ArmModel& model, ArmData& data) noexcept {
  // g_i = -z_i . sum_{k > i} (c_k - p_i) x m_k g, summed from the tip as mass and first moment.
  double m = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  for (int i = kDof - 1; i >= 0; --i) {
    const BodyInertia& body = model.bodies()[i + 1];
    m += body.mass;
    h += body.mass * data.p_BC[i + 1];
    data.g[i] = -data.z_B[i].dot((h - m * data.X_BL[i + 1].translation()).cross(model.gravity_B()));
  }
}

}  // namespace selfmotion::arm
