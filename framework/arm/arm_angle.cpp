#include "selfmotion/arm/arm_angle.hpp"

#include <cmath>

#include <Eigen/QR>

#include "selfmotion/arm/kinematics.hpp"

namespace selfmotion::arm {
namespace {

constexpr unsigned kNoArmPlane = kElbowStretched | kWristAtShoulder;
constexpr unsigned kNoPsi = kNoArmPlane | kReferenceParallel | kNotActivated;

// S, E, W and the arm plane at the current configuration; flags where the plane is undefined.
void arm_plane(const ArmModel& model, ArmData& data, const ArmAngleOptions& options) {
  const SrsReport& srs = model.srs();
  ArmAngleData& a = data.arm_angle;
  a.p_BS = data.X_BL[kBodyOfS] * srs.p_LS;
  a.p_BE = data.X_BL[kBodyOfE] * srs.p_LE;
  a.p_BW = data.X_BL[kBodyOfW] * srs.p_LW;
  const Eigen::Vector3d e = a.p_BE - a.p_BS, w = a.p_BW - a.p_BS;
  a.w_norm = w.norm();
  if (a.w_norm < options.min_w) {
    a.status |= kWristAtShoulder;
    return;
  }
  a.u_B = w / a.w_norm;
  a.e_perp_B = e - e.dot(a.u_B) * a.u_B;
  a.rho = a.e_perp_B.norm();
  if (a.rho < options.min_rho) {
    a.status |= kElbowStretched;
    return;
  }
  a.n_B = a.u_B.cross(a.e_perp_B) / a.rho;
}

// Minimal rotation taking u0 to u1, applied to v: cos v + c x v + (c.v)/(1 + cos) c, c = u0 x u1.
void transport(ArmAngleReference& ref, const Eigen::Vector3d& u1) {
  const Eigen::Vector3d c = ref.u_B.cross(u1);
  const double cos = ref.u_B.dot(u1);
  if (1.0 + cos > 1e-12) ref.v_B = cos * ref.v_B + c.cross(ref.v_B) + (c.dot(ref.v_B) / (1.0 + cos)) * c;
  ref.v_B -= ref.v_B.dot(u1) * u1;  // re-orthonormalise: rounding must not pile up over cycles
  ref.v_B.normalize();
  ref.u_B = u1;
}

// k spans ker J: the last column of Q in J^T = Q R; prod |R_ii| is sqrt(det(J J^T)).
void null_vector(ArmData& data) {
  const Eigen::HouseholderQR<Eigen::Matrix<double, kDof, 6>> qr(data.J_BT.transpose());
  data.arm_angle.k.noalias() = qr.householderQ() * Vector7::Unit(kDof - 1);
  data.arm_angle.manipulability = qr.matrixQR().diagonal().cwiseAbs().prod();
}

}  // namespace

ArmAngleReference make_arm_angle_reference(const ArmModel& model, ArmAngleOptions options) {
  require_srs(model);
  const auto positive = [&](double x, const char* name) {
    if (!(x > 0.0))
      throw ModelError("arm '" + model.name() + "': arm angle option " + name + ": expected > 0, got " +
                       std::to_string(x));
  };
  positive(options.min_rho, "min_rho");
  positive(options.min_w, "min_w");
  positive(options.min_jn_k, "min_jn_k");
  positive(options.min_manipulability, "min_manipulability");
  positive(options.min_f_perp, "min_f_perp");
  if (options.fixed_B.isZero(0.0)) options.fixed_B = model.joints()[0].X_PJ.linear() * model.joints()[0].axis_J;
  options.fixed_B.normalize();
  ArmAngleReference ref;
  ref.options = options;
  return ref;
}

bool activate_arm_angle(const ArmModel& model, ArmData& data, ArmAngleReference& ref) noexcept {
  data.arm_angle.status = kArmAngleOk;
  arm_plane(model, data, ref.options);
  if (data.arm_angle.status & kNoArmPlane) return false;
  ref.v_B = data.arm_angle.e_perp_B / data.arm_angle.rho;
  ref.u_B = data.arm_angle.u_B;
  ref.active = true;
  data.arm_angle.psi = 0.0;
  return true;
}

void update_arm_angle(const ArmModel& model, ArmData& data, ArmAngleReference& ref) noexcept {
  ArmAngleData& a = data.arm_angle;
  const ArmAngleOptions& o = ref.options;
  const bool fixed = o.kind == ArmAngleReferenceKind::kFixed;
  const bool inactive = !fixed && !ref.active && !activate_arm_angle(model, data, ref);
  a.status = inactive ? kNotActivated : kArmAngleOk;
  arm_plane(model, data, o);
  point_jacobian(model, data, kBodyOfE, a.p_BE, a.J_pE);
  point_jacobian(model, data, kBodyOfW, a.p_BW, a.J_pW);
  null_vector(data);
  if (a.manipulability < o.min_manipulability) a.status |= kTaskSingular;

  Eigen::Vector3d f_perp = Eigen::Vector3d::Zero();
  if (!fixed && ref.active && !(a.status & kWristAtShoulder)) transport(ref, a.u_B);
  if (fixed && !(a.status & kWristAtShoulder)) {
    f_perp = o.fixed_B - o.fixed_B.dot(a.u_B) * a.u_B;
    if (f_perp.norm() < o.min_f_perp) a.status |= kReferenceParallel;
  }
  if (a.status & kNoPsi) {
    a.J_N.setZero();
    a.n_q.setZero();
    a.jn_k = 0.0;
    return;
  }
  a.v_ref_B = fixed ? Eigen::Vector3d(f_perp.normalized()) : ref.v_B;
  a.psi = std::atan2(a.u_B.dot(a.v_ref_B.cross(a.e_perp_B)), a.v_ref_B.dot(a.e_perp_B));

  const Eigen::Vector3d e = a.p_BE - a.p_BS;
  const double s = e.dot(a.u_B) / a.w_norm;
  a.J_N.noalias() = a.n_B.transpose() * (a.J_pE - s * a.J_pW) / a.rho;
  // The fixed reference turns about u as u moves; the transported one by construction does not.
  if (fixed)
    a.J_N.noalias() += (o.fixed_B.dot(a.u_B) / (f_perp.norm() * a.w_norm)) *
                       (a.u_B.cross(a.v_ref_B)).transpose() * a.J_pW;

  a.jn_k = a.J_N.dot(a.k);
  if (a.jn_k < 0.0) {  // a sign for k that makes a unit self-motion a positive psi rate
    a.k = -a.k;
    a.jn_k = -a.jn_k;
  }
  if (a.jn_k < o.min_jn_k) {
    a.status |= kSelfMotionBlind;
    a.n_q.setZero();
  } else {
    a.n_q = a.k / a.jn_k;
  }
}

void arm_angle_bias(const ArmModel&, ArmData& data, const ArmAngleReference& ref, const Vector7& q_dot) noexcept {
  ArmAngleData& a = data.arm_angle;
  a.h_N = 0.0;
  if (a.status & kNoPsi) return;
  // d/dt of psi_dot = (n/rho) . (e_dot - s w_dot) at q_ddot = 0, s = (e.u)/|w|.
  const Eigen::Vector3d e = a.p_BE - a.p_BS;
  const Eigen::Vector3d& u = a.u_B;
  const Eigen::Vector3d e_dot = a.J_pE * q_dot, w_dot = a.J_pW * q_dot;
  const Eigen::Vector3d e_ddot = point_bias_acceleration(data, kBodyOfE, a.p_BE) -
                                 point_bias_acceleration(data, kBodyOfS, a.p_BS);
  const Eigen::Vector3d w_ddot = point_bias_acceleration(data, kBodyOfW, a.p_BW) -
                                 point_bias_acceleration(data, kBodyOfS, a.p_BS);
  const double wn = a.w_norm, rho = a.rho, s = e.dot(u) / wn;
  const Eigen::Vector3d u_dot = (w_dot - u.dot(w_dot) * u) / wn;
  const double s_dot = (e_dot.dot(u) + e.dot(u_dot)) / wn - s * u.dot(w_dot) / wn;
  const Eigen::Vector3d e_perp_dot = e_dot - (e_dot.dot(u) + e.dot(u_dot)) * u - e.dot(u) * u_dot;
  const Eigen::Vector3d e_hat = a.e_perp_B / rho;
  const double rho_dot = e_hat.dot(e_perp_dot);
  const Eigen::Vector3d n_dot = u_dot.cross(e_hat) + u.cross((e_perp_dot - rho_dot * e_hat) / rho);
  const Eigen::Vector3d lever = e_dot - s * w_dot;
  const Eigen::Vector3d lever_dot = e_ddot - s_dot * w_dot - s * w_ddot;
  a.h_N = (n_dot.dot(lever) + a.n_B.dot(lever_dot)) / rho - a.n_B.dot(lever) * rho_dot / (rho * rho);
  if (ref.options.kind != ArmAngleReferenceKind::kFixed) return;

  // d/dt of the fixed reference's extra rate c (u x v) . w_dot, c = (f.u)/(|f_perp| |w|).
  const Eigen::Vector3d& f = ref.options.fixed_B;
  const Eigen::Vector3d& v = a.v_ref_B;
  const double fp = (f - f.dot(u) * u).norm();
  const double c = f.dot(u) / (fp * wn);
  const Eigen::Vector3d f_perp_dot = -f.dot(u_dot) * u - f.dot(u) * u_dot;
  const double fp_dot = v.dot(f_perp_dot);
  const Eigen::Vector3d v_dot = (f_perp_dot - fp_dot * v) / fp;
  const double c_dot = f.dot(u_dot) / (fp * wn) - c * (fp_dot / fp + u.dot(w_dot) / wn);
  const Eigen::Vector3d m = u.cross(v), m_dot = u_dot.cross(v) + u.cross(v_dot);
  a.h_N += c_dot * m.dot(w_dot) + c * (m_dot.dot(w_dot) + m.dot(w_ddot));
}

}  // namespace selfmotion::arm
