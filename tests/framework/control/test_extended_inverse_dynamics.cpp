// ExtendedInverseDynamics (framework/control) against independent oracles. The torque it commands
// is run forwards through KDL's dynamics (q_ddot = M^-1 (tau - C q_dot - g)); the tool's
// acceleration that q_ddot produces is taken by finite differences of KDL's forward kinematics
// along q(t) = q + q_dot t + q_ddot t^2 / 2, the arm angle's by finite differences of
// psi_dot = J_N(q(t)) q_dot(t). The damped pseudo-inverse is checked against its SVD form, the
// orientation error against rotations built by Rodrigues' formula.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>

#include "arm_cases.hpp"
#include "kdl_chain.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/control/extended_inverse_dynamics.hpp"
#include "selfmotion/runtime/manifest.hpp"

namespace selfmotion::control {
namespace {

using arm::testing::from_kdl;
using arm::testing::to_kdl;

// R = exp([phi]x) by Rodrigues' formula.
Eigen::Matrix3d rodrigues(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  if (theta == 0) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d a = phi / theta;
  Eigen::Matrix3d K;
  K << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return Eigen::Matrix3d::Identity() + std::sin(theta) * K + (1 - std::cos(theta)) * K * K;
}

Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

class ExtendedInverseDynamicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = std::make_unique<arm::ArmModel>(arm::ArmModel::from_urdf_file(arm::testing::kHitArmUrdf));
    chain_ = arm::testing::kdl_chain_from_urdf_file(arm::testing::kHitArmUrdf, model_->tip().name);
    ASSERT_EQ(chain_.getNrOfJoints(), 7u);
    // The paper's start pose (AVOIDANCE.md §7), moving, with a reference a little off the pose.
    in_.q << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
    in_.q *= M_PI / 180;
    in_.q_dot << 0.1, -0.2, 0.05, 0.1, 0.3, -0.1, 0.2;
    const Eigen::Isometry3d X = fk(in_.q);
    in_.has_reference = true;
    in_.p_ref_B = X.translation() + Eigen::Vector3d(0.001, -0.002, 0.0005);
    phi_ = Eigen::Vector3d(0.002, -0.002, 0.001);
    in_.R_ref_B = rodrigues(phi_) * X.rotation();
    in_.v_ref << 0.01, 0.0, -0.02, 0.01, 0.0, 0.0;
    in_.a_ref << 0.1, 0.0, -0.05, 0.0, 0.02, 0.0;
  }

  Parameters params(const std::map<std::string, ParamValue>& overrides) const {
    ManifestBuilder m("eid_test", PluginKind::kControlLaw, "the core's parameters");
    ExtendedInverseDynamics::declare_params(m);
    std::map<std::string, ParamValue> values;
    for (const auto& p : m.build().params) values[p.name] = *p.default_value;
    for (const auto& [k, v] : overrides) values[k] = v;
    return Parameters(values);
  }

  Eigen::Isometry3d fk(const arm::Vector7& q) const {
    KDL::ChainFkSolverPos_recursive solver(chain_);
    KDL::Frame F;
    EXPECT_GE(solver.JntToCart(to_kdl(q), F), 0);
    return from_kdl(F);
  }
  // KDL's forward dynamics: q_ddot = M^-1 (tau - C q_dot - g).
  arm::Vector7 forward_dynamics(const arm::Vector7& q, const arm::Vector7& q_dot, const arm::Vector7& tau) const {
    KDL::ChainDynParam dyn(chain_, KDL::Vector(0, 0, -9.81));
    KDL::JntSpaceInertiaMatrix M(7);
    KDL::JntArray C(7), g(7);
    EXPECT_GE(dyn.JntToMass(to_kdl(q), M), 0);
    EXPECT_GE(dyn.JntToCoriolis(to_kdl(q), to_kdl(q_dot), C), 0);
    EXPECT_GE(dyn.JntToGravity(to_kdl(q), g), 0);
    return M.data.ldlt().solve(tau - C.data - g.data);
  }
  // The tool's [v; w] at q moving with q_dot, by central differences of FK.
  arm::Vector6 tool_velocity(const arm::Vector7& q, const arm::Vector7& q_dot) const {
    const double h = 1e-6;
    const Eigen::Isometry3d Xp = fk(q + h * q_dot), Xm = fk(q - h * q_dot);
    arm::Vector6 v;
    v.head<3>() = (Xp.translation() - Xm.translation()) / (2 * h);
    v.tail<3>() = log_so3(Xp.rotation() * Xm.rotation().transpose()) / (2 * h);
    return v;
  }
  // The tool's [a; alpha] along q(t) = q + q_dot t + q_ddot t^2/2: second differences of the position
  // and of phi(t) = log(R(t) R(0)^T), whose second derivative at 0 is the angular acceleration.
  arm::Vector6 tool_acceleration(const arm::Vector7& q, const arm::Vector7& q_dot, const arm::Vector7& q_ddot) const {
    const double h = 1e-4;
    auto at = [&](double t) { return fk(q + q_dot * t + 0.5 * q_ddot * t * t); };
    const Eigen::Isometry3d X0 = at(0), Xp = at(h), Xm = at(-h);
    arm::Vector6 a;
    a.head<3>() = (Xp.translation() - 2 * X0.translation() + Xm.translation()) / (h * h);
    a.tail<3>() = (log_so3(Xp.rotation() * X0.rotation().transpose()) + log_so3(Xm.rotation() * X0.rotation().transpose())) /
                  (h * h);
    return a;
  }
  // The arm angle's acceleration along the same path: d/dt (J_N(q(t)) q_dot(t)) by central differences.
  double psi_acceleration(const arm::Vector7& q, const arm::Vector7& q_dot, const arm::Vector7& q_ddot) const {
    auto psi_dot_at = [&](double t) {
      arm::ArmData d(*model_);
      auto reference = arm::make_arm_angle_reference(*model_);
      arm::forward_kinematics(*model_, d, q + q_dot * t + 0.5 * q_ddot * t * t);
      arm::tip_jacobian(*model_, d);
      arm::update_arm_angle(*model_, d, reference);
      return d.arm_angle.J_N.dot(q_dot + q_ddot * t);
    };
    const double h = 1e-6;
    return (psi_dot_at(h) - psi_dot_at(-h)) / (2 * h);
  }
  // a* = a_ref + K_D (v_ref - v) + K_P e_x with the test's own e_x = [p_ref - p; phi].
  arm::Vector6 expected_task_acceleration(double kp, double kd, double kp_scale) const {
    const arm::Vector6 v = tool_velocity(in_.q, in_.q_dot);
    arm::Vector6 e;
    e.head<3>() = in_.p_ref_B - fk(in_.q).translation();
    e.tail<3>() = phi_;
    return in_.a_ref + kd * (in_.v_ref - v) + kp_scale * kp * e;
  }

  // One cycle of the core: configure, start, prepare, finish.
  ControlOutput run(const std::map<std::string, ParamValue>& overrides, double psi_ddot_des, double scale) {
    ExtendedInverseDynamics core;
    EXPECT_TRUE(core.configure(*model_, params(overrides)).ok());
    core.start(in_);
    core.prepare(in_);
    ControlOutput out;
    core.finish(in_, psi_ddot_des, scale, out);
    return out;
  }

  static void expect_near(const arm::Vector6& a, const arm::Vector6& b, double tol, const char* what) {
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), tol) << what << "\n got      " << a.transpose() << "\n expected "
                                                  << b.transpose();
  }

  std::unique_ptr<arm::ArmModel> model_;
  KDL::Chain chain_;
  ControlInput in_;
  Eigen::Vector3d phi_;
};

TEST_F(ExtendedInverseDynamicsTest, ExactDecouplingRealisesTheTaskAndTheArmAngleCommand) {
  const double psi_ddot_des = 2.5;
  const ControlOutput out = run({{"damping_max", 0.0}}, psi_ddot_des, 1.0);
  ASSERT_EQ(out.mode, Mode::kNormal);
  // tau through KDL's dynamics gives back the commanded q_ddot...
  const arm::Vector7 q_ddot = forward_dynamics(in_.q, in_.q_dot, out.tau);
  EXPECT_LT((q_ddot - out.q_ddot).cwiseAbs().maxCoeff(), 1e-8);
  // ...whose tool acceleration is the inner loop's a* and whose arm-angle acceleration is the command.
  const arm::Vector6 a_star = expected_task_acceleration(2500, 100, 1.0);
  expect_near(tool_acceleration(in_.q, in_.q_dot, q_ddot), a_star, 1e-5 * (1 + a_star.norm()), "task");
  EXPECT_NEAR(psi_acceleration(in_.q, in_.q_dot, q_ddot), psi_ddot_des, 1e-5);
  // The pose errors it reports are the ones the test put in.
  EXPECT_NEAR(out.ee_position_error, Eigen::Vector3d(0.001, -0.002, 0.0005).norm(), 1e-12);
  EXPECT_NEAR(out.ee_orientation_error, phi_.norm(), 1e-12);
}

TEST_F(ExtendedInverseDynamicsTest, PaperDecouplingKeepsTheTaskButLeaksItIntoTheArmAngle) {
  const double psi_ddot_des = 2.5;
  const ControlOutput out = run({{"damping_max", 0.0}, {"decoupling", std::string("paper")}}, psi_ddot_des, 1.0);
  const arm::Vector7 q_ddot = forward_dynamics(in_.q, in_.q_dot, out.tau);
  const arm::Vector6 a_star = expected_task_acceleration(2500, 100, 1.0);
  expect_near(tool_acceleration(in_.q, in_.q_dot, q_ddot), a_star, 1e-5 * (1 + a_star.norm()), "task");
  // Eq. 24 as printed: psi_ddot = command + J_N J+ (a* - J_dot q_dot). The leak, from the test's
  // own pieces: J by differences of FK, J_dot q_dot as the tool acceleration at q_ddot = 0, J+ from
  // an SVD.
  arm::Matrix6x7 J;
  for (int i = 0; i < 7; ++i) J.col(i) = tool_velocity(in_.q, arm::Vector7::Unit(i));
  const arm::Vector6 bias = tool_acceleration(in_.q, in_.q_dot, arm::Vector7::Zero());
  const Eigen::Matrix<double, 7, 6> J_pinv = J.completeOrthogonalDecomposition().pseudoInverse();
  const arm::Vector7 q_ddot_task = J_pinv * (a_star - bias);
  const double leak = psi_acceleration(in_.q, arm::Vector7::Zero(), q_ddot_task);  // J_N q_ddot_task
  EXPECT_GT(std::abs(leak), 0.01);  // not a vanishing effect at this pose
  EXPECT_NEAR(psi_acceleration(in_.q, in_.q_dot, q_ddot), psi_ddot_des + leak, 1e-4 * (1 + std::abs(leak)));
}

TEST_F(ExtendedInverseDynamicsTest, EmergencyRampScalesTheStiffnessAndKeepsTheDampingFull) {
  // task_gain_scale s: a* = a_ref + K_D (v_ref - v) + s K_P e_x. K_D stays at full strength so the
  // tool is damped while its stiffness fades (docs/CONTROL_LAWS.md).
  for (double s : {1.0, 0.5, 0.0}) {
    const ControlOutput out = run({{"damping_max", 0.0}}, 0.0, s);
    const arm::Vector7 q_ddot = forward_dynamics(in_.q, in_.q_dot, out.tau);
    const arm::Vector6 a_star = expected_task_acceleration(2500, 100, s);
    expect_near(tool_acceleration(in_.q, in_.q_dot, q_ddot), a_star, 1e-5 * (1 + a_star.norm()), "ramped task");
  }
  // At s = 0 with no reference motion the tool is only braked: a = -K_D v.
  in_.v_ref.setZero();
  in_.a_ref.setZero();
  const ControlOutput out = run({{"damping_max", 0.0}}, 0.0, 0.0);
  const arm::Vector7 q_ddot = forward_dynamics(in_.q, in_.q_dot, out.tau);
  const arm::Vector6 v = tool_velocity(in_.q, in_.q_dot);
  expect_near(tool_acceleration(in_.q, in_.q_dot, q_ddot), -100.0 * v, 1e-5 * (1 + 100 * v.norm()), "braking");
}

TEST_F(ExtendedInverseDynamicsTest, IntegralIsFrozenWhileTheGainsAreRampedDown) {
  // K_I = 1e5: two cycles at s = 0.5 then one at s = 1 must hold one cycle's integral, e dt.
  const std::map<std::string, ParamValue> p = {{"damping_max", 0.0}, {"ki_position", 1e5}, {"ki_orientation", 1e5},
                                               {"integral_limit", 1.0}};
  ExtendedInverseDynamics core;
  ASSERT_TRUE(core.configure(*model_, params(p)).ok());
  core.start(in_);
  ControlOutput out;
  for (double s : {0.5, 0.5, 1.0}) {
    core.prepare(in_);
    core.finish(in_, 0.0, s, out);
  }
  const arm::Vector7 q_ddot = forward_dynamics(in_.q, in_.q_dot, out.tau);
  arm::Vector6 e;
  e.head<3>() = in_.p_ref_B - fk(in_.q).translation();
  e.tail<3>() = phi_;
  const arm::Vector6 a_star = expected_task_acceleration(2500, 100, 1.0) + 1e5 * e * in_.dt;
  expect_near(tool_acceleration(in_.q, in_.q_dot, q_ddot), a_star, 1e-5 * (1 + a_star.norm()), "with integral");
}

TEST(OrientationError, IsTheRotationVectorTakingRToRd) {
  // R_d = exp([phi]x) R, so R_d R^T = exp([phi]x) and the error is phi, for small and large angles.
  std::mt19937 rng(3);
  std::normal_distribution<double> n;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const Eigen::Matrix3d R = rodrigues(Eigen::Vector3d(n(rng), n(rng), n(rng)));
    for (double angle : {1e-6, 1e-3, 0.1, 1.0, 3.0}) {
      const Eigen::Vector3d phi = angle * axis;
      ASSERT_LT((orientation_error(rodrigues(phi) * R, R) - phi).norm(), 1e-9 * std::max(1.0, angle)) << k << " " << angle;
    }
    ASSERT_LT(orientation_error(R, R).norm(), 1e-12);
  }
}

TEST(DampedPseudoInverse, MatchesItsSvdFormStaysBoundedAndContinuousAsASingularValueVanishes) {
  // J = U diag(sigma) V^T with the last singular value s -> 0. Oracle: J# = V diag(sigma / (sigma^2 +
  // lambda^2)) U^T, lambda^2 = lambda_max^2 (1 - (w / w_min)^2) below w_min, w = prod sigma.
  std::mt19937 rng(5);
  std::normal_distribution<double> n;
  Eigen::Matrix<double, 6, 6> A6;
  Eigen::Matrix<double, 7, 7> A7;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) A6(r, c) = n(rng);
  for (int r = 0; r < 7; ++r)
    for (int c = 0; c < 7; ++c) A7(r, c) = n(rng);
  const Eigen::Matrix<double, 6, 6> U = A6.householderQr().householderQ();
  const Eigen::Matrix<double, 7, 7> V = A7.householderQr().householderQ();
  const double lambda_max = 0.05, w_min = 0.005;
  arm::Vector6 sigma;
  sigma << 1.0, 0.8, 0.6, 0.5, 0.3, 0.0;
  auto J_of = [&](double s) {
    arm::Vector6 sg = sigma;
    sg[5] = s;
    return arm::Matrix6x7(U * sg.asDiagonal() * V.leftCols<6>().transpose());
  };
  auto oracle = [&](double s) {
    arm::Vector6 sg = sigma;
    sg[5] = s;
    const double w = sg.prod();
    const double lambda2 = w < w_min ? lambda_max * lambda_max * (1 - (w / w_min) * (w / w_min)) : 0.0;
    const arm::Vector6 inv = sg.array() / (sg.array().square() + lambda2);
    return Eigen::Matrix<double, 7, 6>(V.leftCols<6>() * inv.asDiagonal() * U.transpose());
  };
  auto damped = [&](double s) {
    const arm::Matrix6x7 J = J_of(s);
    const double w = sigma.head<5>().prod() * s;  // sqrt(det(J J^T))
    Eigen::Matrix<double, 7, 6> J_pinv;
    damped_pseudo_inverse(J, w, lambda_max, w_min, J_pinv);
    return J_pinv;
  };
  Eigen::Matrix<double, 7, 6> previous = damped(0.2);
  double largest_norm = 0, largest_step = 0;
  for (int k = 1; k <= 2000; ++k) {
    const double s = 0.2 * (1 - k / 2000.0);  // down to exactly 0
    const Eigen::Matrix<double, 7, 6> P = damped(s);
    ASSERT_LT((P - oracle(s)).norm(), 1e-8 * (1 + oracle(s).norm())) << s;
    largest_norm = std::max(largest_norm, P.jacobiSvd().singularValues()[0]);
    largest_step = std::max(largest_step, (P - previous).norm());
    previous = P;
  }
  // Undamped down to w = w_min (s = 0.069: |J#| = 1/s = 14.5); damped below, never more than that.
  EXPECT_LT(largest_norm, 0.072 / 0.005 + 1e-3);
  // Continuous: no jump between neighbouring s (the undamped inverse's 1/s would jump by far more).
  EXPECT_LT(largest_step, 0.2);
  // And the damped joint speed for a task along the vanishing direction goes to 0 with s, bounded by
  // s / lambda_max^2 near 0, instead of growing as 1/s.
  const arm::Vector6 along = U.col(5);
  for (double s : {1e-3, 1e-5, 1e-8}) EXPECT_LT((damped(s) * along).norm(), 1.01 * s / (lambda_max * lambda_max));
}

}  // namespace
}  // namespace selfmotion::control
