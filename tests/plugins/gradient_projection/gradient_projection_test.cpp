// gradient_projection, the peer law, through the plugin loader and against oracles that are not
// the law: the inverse_dynamics plugin (the same inner loop, another implementation), KDL's
// forward dynamics and forward kinematics with finite differences (the tool's acceleration, the
// witness points' motion), closest points on the triangle S-E-W from the geometry library, the
// repulsion's values worked by hand, and the graph validator for bad parameters.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>

#include "arm_cases.hpp"
#include "gradient_projection.hpp"
#include "kdl_chain.hpp"
#include "selfmotion/arm/data.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/control/control_law.hpp"
#include "selfmotion/geometry/primitives.hpp"
#include "selfmotion/runtime/graph.hpp"
#include "selfmotion/runtime/plugin_loader.hpp"

namespace selfmotion::control {
namespace {

using arm::Vector6;
using arm::Vector7;
using arm::testing::from_kdl;
using arm::testing::to_kdl;

const std::string kPlugins = std::string(SELFMOTION_BINARY_DIR) + "/lib/selfmotion/plugins";

Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

class GradientProjectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    registry_ = std::make_unique<PluginRegistry>(std::vector<std::filesystem::path>{kPlugins});
    model_ = std::make_unique<arm::ArmModel>(arm::ArmModel::from_urdf_file(arm::testing::kHitArmUrdf));
    chain_ = arm::testing::kdl_chain_from_urdf_file(arm::testing::kHitArmUrdf, model_->tip().name);
    log_ = std::make_shared<spdlog::logger>("test");
    // The paper's start pose, moving, with the reference a little off the tool.
    in_.q << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;
    in_.q *= M_PI / 180;
    in_.q_dot << 0.1, -0.2, 0.05, 0.1, 0.3, -0.1, 0.2;
    const Eigen::Isometry3d X = fk(in_.q, "tool0");
    phi_ = Eigen::Vector3d(0.002, -0.002, 0.001);
    in_.has_reference = true;
    in_.p_ref_B = X.translation() + Eigen::Vector3d(0.001, -0.002, 0.0005);
    in_.R_ref_B = Eigen::AngleAxisd(phi_.norm(), phi_.normalized()) * X.rotation();
    in_.v_ref << 0.01, 0.0, -0.02, 0.01, 0.0, 0.0;
    in_.a_ref << 0.1, 0.0, -0.05, 0.0, 0.02, 0.0;
    // S, E, W from the model's S-R-S points, placed by KDL.
    const auto& srs = model_->srs();
    S_ = srs.p_BS;
    E_ = fk(in_.q, "link_3") * srs.p_LE;
    W_ = fk(in_.q, "link_4") * srs.p_LW;
  }

  PluginInstance<ControlLaw> make(const std::string& name, const std::map<std::string, ParamValue>& overrides) {
    auto law = registry_->create<ControlLaw>(name, PluginKind::kControlLaw);
    std::map<std::string, ParamValue> values;
    for (const auto& p : law.library().manifest().params) values[p.name] = *p.default_value;
    for (const auto& [k, v] : overrides) values[k] = v;
    const Status s = law->configure(*model_, Parameters(values), *log_);
    EXPECT_TRUE(s.ok()) << s.reason();
    return law;
  }
  Status configure(const std::map<std::string, ParamValue>& overrides) {
    auto law = registry_->create<ControlLaw>("gradient_projection", PluginKind::kControlLaw);
    std::map<std::string, ParamValue> values;
    for (const auto& p : law.library().manifest().params) values[p.name] = *p.default_value;
    for (const auto& [k, v] : overrides) values[k] = v;
    return law->configure(*model_, Parameters(values), *log_);
  }
  // One fresh law, started and updated once at `in`.
  ControlOutput once(const std::string& name, const std::map<std::string, ParamValue>& overrides,
                     const ControlInput& in) {
    auto law = make(name, overrides);
    law->start(in, Vector7::Zero());
    ControlOutput out;
    law->update(in, out);
    return out;
  }

  // KDL: the frame of `link` at q.
  Eigen::Isometry3d fk(const Vector7& q, const std::string& link) const {
    KDL::ChainFkSolverPos_recursive solver(chain_);
    KDL::Frame F;
    EXPECT_GE(solver.JntToCart(to_kdl(q), F, arm::testing::kdl_segments_to(chain_, link)), 0);
    return from_kdl(F);
  }
  // KDL's forward dynamics: q_ddot = M^-1 (tau - C q_dot - g).
  Vector7 forward_dynamics(const Vector7& q, const Vector7& q_dot, const Vector7& tau) const {
    KDL::ChainDynParam dyn(chain_, KDL::Vector(0, 0, -9.81));
    KDL::JntSpaceInertiaMatrix M(7);
    KDL::JntArray C(7), g(7);
    EXPECT_GE(dyn.JntToMass(to_kdl(q), M), 0);
    EXPECT_GE(dyn.JntToCoriolis(to_kdl(q), to_kdl(q_dot), C), 0);
    EXPECT_GE(dyn.JntToGravity(to_kdl(q), g), 0);
    return M.data.ldlt().solve(tau - C.data - g.data);
  }
  // The tool's [v; w] and [a; alpha] by central differences of KDL's FK along q + q_dot t + q_ddot t^2/2.
  Vector6 tool_velocity(const Vector7& q, const Vector7& q_dot) const {
    const double h = 1e-6;
    const Eigen::Isometry3d Xp = fk(q + h * q_dot, "tool0"), Xm = fk(q - h * q_dot, "tool0");
    Vector6 v;
    v << (Xp.translation() - Xm.translation()) / (2 * h), log_so3(Xp.rotation() * Xm.rotation().transpose()) / (2 * h);
    return v;
  }
  Vector6 tool_acceleration(const Vector7& q, const Vector7& q_dot, const Vector7& q_ddot) const {
    const double h = 1e-4;
    auto at = [&](double t) { return fk(q + q_dot * t + 0.5 * q_ddot * t * t, "tool0"); };
    const Eigen::Isometry3d X0 = at(0), Xp = at(h), Xm = at(-h);
    Vector6 a;
    a << (Xp.translation() - 2 * X0.translation() + Xm.translation()) / (h * h),
        (log_so3(Xp.rotation() * X0.rotation().transpose()) + log_so3(Xm.rotation() * X0.rotation().transpose())) /
            (h * h);
    return a;
  }
  // a* = a_ref + K_D (v_ref - v) + s K_P e_x from the test's own pieces.
  Vector6 expected_task_acceleration(const ControlInput& in, double kp, double kd, double s) const {
    Vector6 e;
    e << in.p_ref_B - fk(in.q, "tool0").translation(), log_so3(in.R_ref_B * fk(in.q, "tool0").rotation().transpose());
    return in.a_ref + kd * (in.v_ref - tool_velocity(in.q, in.q_dot)) + s * kp * e;
  }

  // A witness at distance d on `part`: the arm point p, the obstacle d away along -n_out.
  void set_witness(ControlInput& in, const Eigen::Vector3d& p, const Eigen::Vector3d& n_out, double d, ArmPart part) {
    in.has_distance = true;
    in.witness_count = 1;
    in.witnesses[0] = {p, p - d * n_out.normalized(), d, part};
    in.d_min = d;
  }
  // A point on the forearm surface (radius 0.04) facing the panel normal, mid-way from E to W.
  Eigen::Vector3d forearm_outward() const {
    const Eigen::Vector3d axis = (W_ - E_).normalized(), panel(0.5, -0.866, 0);  // from the panel towards the arm
    return (panel - panel.dot(axis) * axis).normalized();
  }
  Eigen::Vector3d forearm_point() const { return 0.5 * (E_ + W_) + 0.04 * forearm_outward(); }

  static void expect_near(const Vector6& a, const Vector6& b, double tol, const char* what) {
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), tol) << what << "\n got      " << a.transpose() << "\n expected "
                                                  << b.transpose();
  }

  std::unique_ptr<PluginRegistry> registry_;
  std::unique_ptr<arm::ArmModel> model_;
  KDL::Chain chain_;
  std::shared_ptr<spdlog::logger> log_;
  ControlInput in_;
  Eigen::Vector3d phi_, S_, E_, W_;
};

// The law's equation as written: no damped pseudo-inverse, no bounds on the null-space motion
// (those have their own test, NullSpaceScale), no approach lead (static witnesses have none).
const std::map<std::string, ParamValue> kUndamped = {
    {"damping_max", 0.0}, {"max_joint_speed_ratio", 0.0}, {"max_joint_acceleration_ratio", 0.0}, {"approach_lead_ms", 0.0}};

// (1) No witness: the task part is the inverse_dynamics plugin's. At rest on the start pose its
// arm-angle command is 0 and eq. 24 (decoupling: paper) is J# (a* - J_dot q_dot): the torques agree.
TEST_F(GradientProjectionTest, WithoutWitnessTheTorqueIsTheInverseDynamicsLawsAtRest) {
  ControlInput in = in_;
  in.q_dot.setZero();
  const ControlOutput gp = once("gradient_projection", {}, in);
  const ControlOutput id = once("inverse_dynamics", {{"decoupling", std::string("paper")}}, in);
  EXPECT_LT((gp.tau - id.tau).cwiseAbs().maxCoeff(), 1e-9 * (1 + id.tau.cwiseAbs().maxCoeff()))
      << gp.tau.transpose() << "\n" << id.tau.transpose();
  EXPECT_EQ(gp.mode, Mode::kNormal);
  EXPECT_NEAR(gp.ee_position_error, id.ee_position_error, 1e-15);
}

// (1) Moving, the two laws treat the null space differently (joint damping vs the held arm angle),
// but both torques, run through KDL's dynamics, give the tool the same acceleration.
TEST_F(GradientProjectionTest, WithoutWitnessTheToolAccelerationIsTheInverseDynamicsLawsWhileMoving) {
  const ControlOutput gp = once("gradient_projection", kUndamped, in_);
  const ControlOutput id = once("inverse_dynamics", kUndamped, in_);
  const Vector6 a_gp = tool_acceleration(in_.q, in_.q_dot, forward_dynamics(in_.q, in_.q_dot, gp.tau));
  const Vector6 a_id = tool_acceleration(in_.q, in_.q_dot, forward_dynamics(in_.q, in_.q_dot, id.tau));
  expect_near(a_gp, a_id, 1e-5 * (1 + a_id.norm()), "tool acceleration");
  EXPECT_GT((gp.tau - id.tau).norm(), 1e-3);  // the null spaces do differ
}

// (2) With a witness pushing, the commanded torque through KDL's dynamics gives the tool exactly
// the inner loop's a*: the null-space term does not reach the task.
TEST_F(GradientProjectionTest, TheNullSpaceTermDoesNotChangeTheToolsAcceleration) {
  ControlInput in = in_;
  set_witness(in, forearm_point(), forearm_outward(), 0.02, ArmPart::kForearm);
  for (double gain : {1.0, 50.0}) {
    const ControlOutput out = once("gradient_projection", {{"damping_max", 0.0}, {"gradient_gain", gain}}, in);
    ASSERT_EQ(out.mode, Mode::kAvoiding);
    const Vector7 q_ddot = forward_dynamics(in.q, in.q_dot, out.tau);
    EXPECT_LT((q_ddot - out.q_ddot).cwiseAbs().maxCoeff(), 1e-8);  // tau = M q_ddot + C q_dot + g
    const Vector6 a_star = expected_task_acceleration(in, 2500, 100, 1.0);
    expect_near(tool_acceleration(in.q, in.q_dot, q_ddot), a_star, 1e-5 * (1 + a_star.norm()), "task");
    // ...while the witness does change the joint acceleration.
    const ControlOutput free = once("gradient_projection", {{"damping_max", 0.0}, {"gradient_gain", gain}}, in_);
    EXPECT_GT((out.q_ddot - free.q_ddot).norm(), 0.1 * gain);
  }
}

// (3) The null-space part of the command, Delta = k_g f (I - J# J) J_p^T n, moves the witness point
// away from the obstacle: the distance's rate along Delta by central differences of KDL's FK is
// positive and, P being an orthogonal projector, equals |Delta|^2 / (k_g f); the tool does not move.
class WitnessMotion : public GradientProjectionTest {
 protected:
  // distance(q): the oracle's distance from the obstacle to the moving arm point or plane.
  void check(const ControlInput& with, const std::function<double(const Vector7&)>& distance) {
    ControlInput rest = with, none = with;
    rest.q_dot.setZero();
    none.q_dot.setZero();
    none.witness_count = 0;
    none.has_distance = false;
    const double gain = 2.0;
    std::map<std::string, ParamValue> p = kUndamped;
    p["gradient_gain"] = gain;
    const ControlOutput a = once("gradient_projection", p, rest), b = once("gradient_projection", p, none);
    const Vector7 delta = a.q_ddot - b.q_ddot;
    ASSERT_GT(delta.norm(), 1e-3);
    const double h = 1e-6 / delta.norm();
    const double rate = (distance(rest.q + h * delta) - distance(rest.q - h * delta)) / (2 * h);
    const double f = 6.0 * (1 / rest.d_min - 1 / 0.05);
    EXPECT_GT(rate, 0.0);
    EXPECT_NEAR(rate, delta.squaredNorm() / (gain * f), 1e-6 * delta.squaredNorm() / (gain * f));
    EXPECT_NEAR(a.repulsion, f, 1e-9);
    const Vector6 v_tool = tool_velocity(rest.q, delta);
    EXPECT_LT(v_tool.norm(), 1e-7 * delta.norm()) << v_tool.transpose();
  }
};

TEST_F(WitnessMotion, ForearmWitnessMovesAway) {
  ControlInput in = in_;
  const Eigen::Vector3d p = forearm_point(), o = p - 0.03 * forearm_outward();
  set_witness(in, p, forearm_outward(), 0.03, ArmPart::kForearm);
  const Eigen::Vector3d p_L = fk(in.q, "link_4").inverse() * p;  // the point, fixed in the forearm
  check(in, [&](const Vector7& q) { return (fk(q, "link_4") * p_L - o).norm(); });
}

TEST_F(WitnessMotion, UpperArmWitnessMovesAway) {
  ControlInput in = in_;
  const Eigen::Vector3d axis = (E_ - S_).normalized(), out = axis.unitOrthogonal().cross(axis).normalized();
  const Eigen::Vector3d p = S_ + 0.7 * (E_ - S_) + 0.04 * out, o = p - 0.025 * out;
  set_witness(in, p, out, 0.025, ArmPart::kUpperArm);
  const Eigen::Vector3d p_L = fk(in.q, "link_3").inverse() * p;
  check(in, [&](const Vector7& q) { return (fk(q, "link_3") * p_L - o).norm(); });
}

TEST_F(WitnessMotion, ArmPlaneWitnessMovesTheTriangleAway) {
  // An obstacle over the inside of S-E-W: the oracle is the distance to the triangle whose corners
  // KDL places, through the geometry library's closest point.
  ControlInput in = in_;
  const Eigen::Vector3d normal = (E_ - S_).cross(W_ - S_).normalized();
  const Eigen::Vector3d c = 0.2 * S_ + 0.4 * E_ + 0.4 * W_;
  const Eigen::Vector3d p = c + 0.04 * normal, o = c + (0.04 + 0.02) * normal;
  set_witness(in, p, -normal, 0.02, ArmPart::kArmPlane);
  const auto& srs = model_->srs();
  check(in, [&](const Vector7& q) {
    const geometry::Triangle t{srs.p_BS, fk(q, "link_3") * srs.p_LE, fk(q, "link_4") * srs.p_LW};
    return geometry::triangle_point(t, o).distance - 0.04;
  });
}

TEST_F(GradientProjectionTest, AWristWitnessIsCountedButTheSixDofTaskLeavesItNoNullSpace) {
  // The hand is fixed by the tool's pose: the projection of its push vanishes.
  ControlInput in = in_, none = in_;
  in.q_dot.setZero();
  none.q_dot.setZero();
  const Eigen::Vector3d T = fk(in.q, "tool0").translation();
  const Eigen::Vector3d axis = (T - W_).normalized(), out = axis.unitOrthogonal();
  set_witness(in, 0.5 * (W_ + T) + 0.04 * out, out, 0.02, ArmPart::kWrist);
  const ControlOutput a = once("gradient_projection", kUndamped, in), b = once("gradient_projection", kUndamped, none);
  EXPECT_NEAR(a.repulsion, 6.0 * (1 / 0.02 - 1 / 0.05), 1e-9);
  EXPECT_LT((a.q_ddot - b.q_ddot).norm(), 1e-8);
}

// (4) f(d): the repulsion the law reports against the values worked by hand (K = 6, d_safe = 0.05,
// d_lim = 0.01: f(0.042) = 22.857 N, f(0.03) = 80 N, f_max = 480 N), and the null-space
// acceleration in proportion to it, saturated below d_lim.
TEST_F(GradientProjectionTest, RepulsionIsThePapersAndSaturatesBelowDLim) {
  const struct {
    double d, f;
  } cases[] = {{0.2, 0.0}, {0.05, 0.0}, {0.042, 6.0 * (1 / 0.042 - 20.0)}, {0.03, 80.0}, {0.01, 480.0},
               {0.005, 480.0}, {0.001, 480.0}};
  ControlInput none = in_;
  none.q_dot.setZero();
  Vector7 unit = Vector7::Zero();  // Delta / f, the same at every d
  for (const auto& c : cases) {
    ControlInput in = none;
    set_witness(in, forearm_point(), forearm_outward(), c.d, ArmPart::kForearm);
    const ControlOutput out = once("gradient_projection", kUndamped, in);
    EXPECT_NEAR(out.repulsion, c.f, 1e-9) << "d = " << c.d;
    ControlInput free = in;  // the same d_min (so the same emergency ramp), no witness to push
    free.witness_count = 0;
    const Vector7 delta = out.q_ddot - once("gradient_projection", kUndamped, free).q_ddot;
    if (c.f == 0) {
      EXPECT_LT(delta.norm(), 1e-12) << "d = " << c.d;
      continue;
    }
    if (unit.isZero()) unit = delta / c.f;
    EXPECT_LT((delta - c.f * unit).norm(), 1e-9 * delta.norm()) << "d = " << c.d;
  }
  EXPECT_NEAR(cases[2].f, 22.857, 1e-3);  // the paper's "23 N" at 42 mm
}

// (4) Emergency: entered strictly below d_lim, kept up to d_lim + 5 mm, the task stiffness ramped
// over 30 ms (K_D kept) and back; the tool's acceleration from KDL's FK is a* with that scale.
TEST_F(GradientProjectionTest, EmergencyEntryExitHysteresisAndTheStiffnessRamp) {
  ControlInput in = in_;
  in.q_dot.setZero();
  in.v_ref.setZero();
  in.a_ref.setZero();
  // A small gradient gain keeps the null-space acceleration within what the tool's second
  // differences resolve; that it never reaches the tool is the test above.
  auto law = make("gradient_projection", {{"damping_max", 0.0}, {"gradient_gain", 1.0}, {"max_joint_speed_ratio", 0.0},
                                          {"max_joint_acceleration_ratio", 0.0}});
  law->start(in, Vector7::Zero());
  ControlOutput out;
  auto step = [&](double d) {
    set_witness(in, forearm_point(), forearm_outward(), d, ArmPart::kForearm);
    law->update(in, out);
  };
  auto scale_seen = [&]() {  // the stiffness scale the tool's acceleration shows: a = s K_P e_x
    const Vector6 a = tool_acceleration(in.q, in.q_dot, out.q_ddot);
    const Vector6 full = expected_task_acceleration(in, 2500, 100, 1.0);
    return a.dot(full) / full.squaredNorm();
  };
  step(0.0101);
  EXPECT_EQ(out.mode, Mode::kAvoiding);
  EXPECT_FALSE(out.request_hold);
  EXPECT_NEAR(scale_seen(), 1.0, 1e-5);
  for (int k = 1; k <= 15; ++k) step(0.0099);
  EXPECT_EQ(out.mode, Mode::kEmergency);
  EXPECT_TRUE(out.request_hold);
  EXPECT_NEAR(out.repulsion, 480.0, 1e-9);
  EXPECT_NEAR(scale_seen(), 0.5, 1e-5);  // 15 of the 30 ms
  for (int k = 16; k <= 40; ++k) step(k % 2 ? 0.012 : 0.0149);  // inside the hysteresis band
  EXPECT_EQ(out.mode, Mode::kEmergency);
  EXPECT_NEAR(scale_seen(), 0.0, 1e-5);
  step(0.0151);  // clear: avoiding, no hold, the stiffness coming back
  EXPECT_EQ(out.mode, Mode::kAvoiding);
  EXPECT_FALSE(out.request_hold);
  EXPECT_NEAR(scale_seen(), 1.0 / 30, 1e-5);
  for (int k = 0; k < 29; ++k) step(0.0151);
  EXPECT_NEAR(scale_seen(), 1.0, 1e-5);
}

TEST_F(GradientProjectionTest, AnEmergencyAtAPartTheNullSpaceCannotMoveKeepsTheStiffness) {
  ControlInput in = in_;
  in.q_dot.setZero();
  in.v_ref.setZero();
  in.a_ref.setZero();
  const Eigen::Vector3d T = fk(in.q, "tool0").translation();
  const Eigen::Vector3d out_dir = (T - W_).normalized().unitOrthogonal();
  set_witness(in, 0.5 * (W_ + T) + 0.04 * out_dir, out_dir, 0.005, ArmPart::kWrist);
  auto law = make("gradient_projection", kUndamped);
  law->start(in, Vector7::Zero());
  ControlOutput out;
  for (int k = 0; k < 40; ++k) law->update(in, out);
  EXPECT_EQ(out.mode, Mode::kEmergency);
  EXPECT_TRUE(out.request_hold);  // the trajectory holds...
  const Vector6 full = expected_task_acceleration(in, 2500, 100, 1.0);
  expect_near(tool_acceleration(in.q, in.q_dot, out.q_ddot), full, 1e-5 * (1 + full.norm()), "stiff hold");
}

// (5) Bad parameters: refused with the parameter's name, by configure and by the graph validator.
TEST_F(GradientProjectionTest, BadParametersAreRefusedByName) {
  const Status d_lim = configure({{"d_lim", 0.06}});
  ASSERT_FALSE(d_lim.ok());
  EXPECT_NE(d_lim.reason().find("parameter 'd_lim'"), std::string::npos) << d_lim.reason();
  const Status damping = configure({{"joint_damping", 0.0}});
  ASSERT_FALSE(damping.ok());
  EXPECT_NE(damping.reason().find("parameter 'joint_damping'"), std::string::npos) << damping.reason();
  EXPECT_TRUE(configure({{"joint_damping", 0.0}, {"gradient_gain", 0.0}}).ok());  // no push, nothing to damp

  for (const auto& [param, value] : std::vector<std::pair<std::string, std::string>>{
           {"gradient_gain", "50000"}, {"joint_damping", "-1"}, {"d_lim", "0.2"}}) {
    const std::string file = "/tmp/selfmotion_gradient_projection_" + param + ".yaml";
    std::ofstream(file) << "nodes:\n  c:\n    plugin: controller\n    trigger: [joint_state]\n    params: {urdf: "
                        << arm::testing::kHitArmUrdf << ", law: gradient_projection}\n    laws:\n"
                        << "      gradient_projection: {" << param << ": " << value << "}\n";
    Diagnostics diag;
    GraphSpec g = load_graph_file(file, diag);
    validate_graph(g, *registry_, diag);
    EXPECT_NE(diag.str().find("law 'gradient_projection' parameter '" + param + "'"), std::string::npos)
        << diag.str();
  }
}

// The null-space bounds: brute force over the scale. The command s a_N keeps every joint within
// its speed and acceleration bound, and any larger s breaks one of them.
TEST(NullSpaceScale, IsTheLargestScaleWithinEveryJointsBounds) {
  namespace gp = selfmotion::plugins::gradient_projection;
  Vector7 v_max;
  v_max << 2, 2, 2, 2, 2.5, 3, 3;
  const double ratio = 0.5, tau = 0.01, a_max = 10, a_ratio = 1.5;
  auto within = [&](const Vector7& a, const Vector7& v, double s) {
    for (int i = 0; i < 7; ++i) {
      const double x = s * a[i];
      if (x != 0.0 && std::abs(x) > a_ratio * a_max + 1e-12) return false;
      if (x > 0 && v[i] + tau * x > ratio * v_max[i] + 1e-12) return false;
      if (x < 0 && v[i] + tau * x < -ratio * v_max[i] - 1e-12) return false;
    }
    return true;
  };
  std::uint64_t state = 12345;
  auto uniform = [&](double lo, double hi) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  int bound = 0;
  for (int k = 0; k < 500; ++k) {
    Vector7 a, v;
    for (int i = 0; i < 7; ++i) {
      a[i] = uniform(-40, 40);
      v[i] = uniform(-0.9, 0.9) * ratio * v_max[i];
    }
    const double s = gp::null_space_scale(a, v, v_max, ratio, tau, a_max, a_ratio);
    ASSERT_GE(s, 0.0);
    ASSERT_LE(s, 1.0);
    EXPECT_TRUE(within(a, v, s)) << k;
    if (s < 1.0) {
      EXPECT_FALSE(within(a, v, s + 1e-6)) << k;
      ++bound;
    }
  }
  EXPECT_GT(bound, 100);
  // A command within every bound passes whole; ratios of 0 bound nothing.
  Vector7 small = Vector7::Constant(0.5), rest = Vector7::Zero();
  EXPECT_EQ(gp::null_space_scale(small, rest, v_max, ratio, tau, a_max, a_ratio), 1.0);
  Vector7 huge = Vector7::Constant(1e6);
  EXPECT_EQ(gp::null_space_scale(huge, rest, v_max, 0.0, tau, a_max, 0.0), 1.0);
}

}  // namespace
}  // namespace selfmotion::control
