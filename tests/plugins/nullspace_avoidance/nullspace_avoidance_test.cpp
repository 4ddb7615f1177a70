// The paper's avoidance law, piece by piece against analytic cases and geometry, and the whole
// law through the plugin loader: decoupling, emergency ramp and resume.
#include <gtest/gtest.h>

#include "avoidance_math.hpp"
#include "selfmotion/arm/arm_angle.hpp"
#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/control/control_law.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"

namespace selfmotion::plugins {
namespace {

TEST(Repulsion, ContinuousAtDLimAndDSafe) {
  const Repulsion f;  // K = 6 N m, d_safe = 0.05 m, d_lim = 0.01 m
  EXPECT_DOUBLE_EQ(f.f_max(), 480.0);
  EXPECT_NEAR(f(0.01 + 1e-12), f(0.01 - 1e-12), 1e-6);
  EXPECT_NEAR(f(0.05 - 1e-12), 0.0, 1e-6);
  EXPECT_EQ(f(0.05), 0.0);
  EXPECT_EQ(f(0.2), 0.0);
  EXPECT_EQ(f(0.001), 480.0);
  // The paper's experiment: 42 mm gives the "23 N" it reports.
  EXPECT_NEAR(f(0.042), 22.857, 1e-3);
}

TEST(OFunction, NormalisedAndDerivativesMatchFiniteDifferences) {
  for (OFunction fn : {OFunction::kSimple, OFunction::kClassic, OFunction::kEuler}) {
    EXPECT_NEAR(o_function(fn, 0.0).o, 0.0, 1e-15);
    EXPECT_NEAR(o_function(fn, 0.0).d1, 1.0, 1e-15);
    for (double psi : {-1.0, -0.3, 0.2, 0.9}) {
      const double h = 1e-5;
      const auto o = o_function(fn, psi);
      EXPECT_NEAR(o.d1, (o_function(fn, psi + h).o - o_function(fn, psi - h).o) / (2 * h), 1e-8);
      EXPECT_NEAR(o.d2, (o_function(fn, psi + h).d1 - o_function(fn, psi - h).d1) / (2 * h), 1e-8);
    }
  }
}

TEST(WitnessTorque, SignPushesTheArmPointAwayFromTheObstacle) {
  // Rotating the arm point about the shoulder-wrist axis by the sign of Q must increase its
  // distance to the obstacle point: checked by rotating it, not by the formula.
  const Eigen::Vector3d S(0, 0, -0.1), u = Eigen::Vector3d(0.3, 0.2, -1).normalized();
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d p = S + 0.3 * Eigen::Vector3d::Random();
    const Eigen::Vector3d o = p + 0.03 * Eigen::Vector3d::Random();
    const double Q = witness_torque(10.0, p, o, u, S);
    if (std::abs(Q) < 1e-6) continue;
    const double dpsi = 1e-4 * (Q > 0 ? 1 : -1);
    const Eigen::Vector3d p_rot = S + Eigen::AngleAxisd(dpsi, u) * (p - S);
    EXPECT_GT((p_rot - o).norm(), (p - o).norm()) << k;
  }
}

TEST(MassDamper, PsiDdotRealisesTheNullSpaceDynamics) {
  // x_N = rho0 o(psi): check M x_ddot + D x_dot + K x = f from the chain rule, per o-function.
  const double rho0 = 0.2, M = 0.02, D = 1.0, K = 90.0, f = 23.0, psi = 0.4, psi_dot = 0.7;
  for (OFunction fn : {OFunction::kSimple, OFunction::kClassic, OFunction::kEuler}) {
    const auto o = o_function(fn, psi);
    const double psi_ddot = mass_damper_psi_ddot(f, M, D, K, rho0, o, psi_dot);
    const double x = rho0 * o.o, x_dot = rho0 * o.d1 * psi_dot;
    const double x_ddot = rho0 * (o.d1 * psi_ddot + o.d2 * psi_dot * psi_dot);
    EXPECT_NEAR(M * x_ddot + D * x_dot + K * x, f, 1e-9);
  }
  // f_N converts Q [N m] to a force on the arc: f_N x_N_dot = Q psi_dot (same power).
  const double Q = 4.2;
  const auto o = o_function(OFunction::kEuler, psi);
  const double f_N = Q / (rho0 * o.d1);
  EXPECT_NEAR(f_N * rho0 * o.d1 * psi_dot, Q * psi_dot, 1e-12);
}

// The law itself, through the loader.
class LawTest : public ::testing::Test {
 protected:
  void SetUp() override {
    registry_ = std::make_unique<PluginRegistry>(
        std::vector<std::filesystem::path>{std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins"});
    model_ = std::make_unique<arm::ArmModel>(
        arm::ArmModel::from_urdf_file(std::string(SELFMOTION_SOURCE_DIR) + "/configs/robots/hit_arm.urdf"));
    log_ = std::make_shared<spdlog::logger>("test");
  }
  PluginInstance<control::ControlLaw> make(std::map<std::string, ParamValue> overrides) {
    auto law = registry_->create<control::ControlLaw>("nullspace_avoidance", PluginKind::kControlLaw);
    std::map<std::string, ParamValue> values;
    for (const auto& p : law.library().manifest().params) values[p.name] = *p.default_value;
    for (auto& [k, v] : overrides) values[k] = v;
    EXPECT_TRUE(law->configure(*model_, Parameters(values), *log_).ok());
    return law;
  }
  control::ControlInput input(double d) {
    arm::Vector7 q;
    q << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
    q *= M_PI / 180;
    arm::ArmData data(*model_);
    arm::forward_kinematics(*model_, data, q);
    control::ControlInput in;
    in.q = q;
    in.q_dot << 0.1, -0.2, 0.05, 0.1, 0.3, -0.1, 0.2;
    in.has_reference = true;
    in.p_ref_B = data.X_BT.translation() + Eigen::Vector3d(0.001, 0, 0);
    in.R_ref_B = data.X_BT.rotation();
    in.a_ref << 0.1, 0.0, -0.05, 0, 0, 0;
    in.has_distance = true;
    in.witness_count = 1;
    const Eigen::Vector3d elbow(0.042, 0.220, -0.431);
    in.witnesses[0] = {elbow, elbow + Eigen::Vector3d(-0.5, 0.866, 0) * d, d, control::ArmPart::kForearm};
    in.d_min = d;
    return in;
  }
  std::unique_ptr<PluginRegistry> registry_;
  std::unique_ptr<arm::ArmModel> model_;
  std::shared_ptr<spdlog::logger> log_;
};

TEST_F(LawTest, ExactDecouplingRealisesPsiDdotAndTheTask) {
  // The paper's law exactly: no damping, no speed or acceleration bound, no observer, no lead.
  auto law = make({{"damping_max", 0.0}, {"max_joint_speed_ratio", 0.0}, {"observer_ms", 0.0},
                   {"max_joint_acceleration_ratio", 0.0}, {"approach_lead_ms", 0.0}});
  control::ControlInput in = input(0.03);
  law->start(in, arm::Vector7::Zero());
  control::ControlOutput out;
  law->update(in, out);
  // psi_ddot = J_N q_ddot + h_N and x_ddot = J q_ddot + J_dot q_dot, with the arm library.
  arm::ArmData d(*model_);
  arm::forward_kinematics(*model_, d, in.q);
  arm::tip_jacobian(*model_, d);
  arm::tip_bias_acceleration(*model_, d, in.q_dot);
  auto reference = arm::make_arm_angle_reference(*model_);
  arm::update_arm_angle(*model_, d, reference);
  arm::arm_angle_bias(*model_, d, reference, in.q_dot);
  const double psi_ddot = d.arm_angle.J_N.dot(out.q_ddot) + d.arm_angle.h_N;
  // The commanded psi_ddot for M_N = 0.02, D_N = 1, K_N = 0, simple o: (f_N - D x_dot)/(M rho0).
  const double rho = d.arm_angle.rho;
  const double psi_dot = d.arm_angle.J_N.dot(in.q_dot);
  const Repulsion f;
  const double Q = witness_torque(f(0.03), in.witnesses[0].p_B_arm, in.witnesses[0].p_B_obstacle, d.arm_angle.u_B,
                                  d.arm_angle.p_BS);
  const double expected = (Q / rho - 1.0 * rho * psi_dot) / (0.02 * rho);
  EXPECT_NEAR(psi_ddot, expected, 1e-9 * std::max(1.0, std::abs(expected)));
  const PluginManifest& manifest = law.library().manifest();
  EXPECT_NEAR(control::diagnostic(manifest, out, "Q"), Q, 1e-12);
  EXPECT_NEAR(control::diagnostic(manifest, out, "f_N"), Q / rho, 1e-12);
  EXPECT_NEAR(control::diagnostic(manifest, out, "psi"), d.arm_angle.psi, 1e-12);
  EXPECT_NEAR(control::diagnostic(manifest, out, "x_N"), rho * d.arm_angle.psi, 1e-12);  // simple o: x_N = rho0 psi
}

TEST_F(LawTest, EmergencyRampsTheTaskDownAndResumesWithHysteresis) {
  auto law = make({});
  control::ControlInput in = input(0.005);  // below d_lim = 0.01
  law->start(in, arm::Vector7::Zero());
  control::ControlOutput out;
  law->update(in, out);
  EXPECT_EQ(out.mode, control::Mode::kEmergency);
  EXPECT_TRUE(out.request_hold);
  EXPECT_NE(control::diagnostic(law.library().manifest(), out, "Q"), 0.0);  // still repelling, at f_max
  // Between d_lim and d_lim + hysteresis: still in emergency.
  in = input(0.012);
  law->update(in, out);
  EXPECT_EQ(out.mode, control::Mode::kEmergency);
  // Clear: avoiding (below d_safe), no hold; the torque comes back without a jump.
  in = input(0.02);
  control::ControlOutput previous;
  law->update(in, previous);
  EXPECT_EQ(previous.mode, control::Mode::kAvoiding);
  EXPECT_FALSE(previous.request_hold);
  double largest_step = 0;
  for (int k = 0; k < 60; ++k) {
    law->update(in, out);
    largest_step = std::max(largest_step, (out.tau - previous.tau).cwiseAbs().maxCoeff());
    previous = out;
  }
  // Full gain back after the 30 ms ramp: the torque settles to the no-emergency value.
  auto fresh = make({});
  fresh->start(in, arm::Vector7::Zero());
  control::ControlOutput reference;
  fresh->update(in, reference);
  EXPECT_NEAR((out.tau - reference.tau).norm(), 0.0, 1e-6);
  EXPECT_LT(largest_step, 0.1 * (reference.tau.cwiseAbs().maxCoeff() + 1.0));
}

TEST_F(LawTest, TheAccelerationBoundLeavesTheObserverItsCompensation) {
  // A plant that takes D of every commanded arm-angle acceleration away (Coulomb friction holding
  // joint 1, which carries most of the self-motion), under a push that keeps the command at the
  // acceleration bound. The arm is integrated here: q_ddot = the command - n_q D. The arm-angle
  // acceleration it gets (J_N q_ddot + h_N, the arm library's) must come to the bound itself, not
  // to the bound less D (the observer's correction cut off by the bound, the arm held still).
  auto law = make({{"max_joint_speed_ratio", 0.0}, {"approach_lead_ms", 0.0}, {"observer_ms", 10.0},
                   {"max_joint_acceleration_ratio", 1.5}, {"joint_acceleration_limit", 10.0}});
  control::ControlInput in = input(0.02);
  in.q_dot.setZero();
  in.has_reference = false;
  law->start(in, arm::Vector7::Zero());
  arm::ArmData d(*model_);
  auto reference = arm::make_arm_angle_reference(*model_);
  control::ControlOutput out;
  const double dt = 1e-3;
  // 60 cycles: six of the observer's time constants, while the pose changes little.
  double realised = 0.0, bound = 0.0, push = 0.0, D = 0.0;
  for (int k = 0; k < 60; ++k) {
    in.dt = dt;
    law->update(in, out);
    arm::forward_kinematics(*model_, d, in.q);
    arm::tip_jacobian(*model_, d);
    arm::update_arm_angle(*model_, d, reference);
    arm::arm_angle_bias(*model_, d, reference, in.q_dot);
    bound = 1.5 * 10.0 / d.arm_angle.n_q.cwiseAbs().maxCoeff();
    // The way the push turns the arm (the first command's sign); the plant takes D against it,
    // more than the bound: held back by the bound, the arm would turn the other way.
    if (k == 0) {
      push = std::copysign(1.0, d.arm_angle.J_N.dot(out.q_ddot) + d.arm_angle.h_N);
      D = 1.5 * bound;
    }
    const arm::Vector7 q_ddot = out.q_ddot - d.arm_angle.n_q * (push * D);
    realised = d.arm_angle.J_N.dot(q_ddot) + d.arm_angle.h_N;
    in.q += dt * in.q_dot + 0.5 * dt * dt * q_ddot;
    in.q_dot += dt * q_ddot;
  }
  // Seen: -17.1 rad/s^2 against a bound of 14.6 (the bound shrinks as the pose moves, the
  // observer lags it); with the bound cutting the correction off, +9.4: the arm turned back.
  ASSERT_GT(bound, 1.0);
  EXPECT_GT(push * realised, 0.0) << "D = " << D;
  EXPECT_NEAR(realised, push * bound, 0.25 * bound) << "D = " << D;
}

}  // namespace
}  // namespace selfmotion::plugins
