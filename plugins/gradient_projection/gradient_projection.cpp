// gradient_projection: the peer of the paper's law, for comparison. The classic projection of a
// distance-potential gradient into the null space of the task, at the acceleration level
// (Maciejewski & Klein 1985; the repulsive vectors of Flacco et al. 2012). No arm angle: every
// witness pushes its own point of the arm through that point's position Jacobian, and the
// projector of the whole 6x7 task Jacobian decides what of it the task lets through.
//
// Per cycle, with the same inner loop and repulsion as nullspace_avoidance:
//   a*       = x_ddot_d + K_D (x_dot_d - J q_dot) + s (K_P e_x + K_I integral(e_x))   s: emergency ramp
//   q_ddot_0 = k_g sum_i J_p(p_i)^T f(d_i) n_i  -  D_q q_dot       n_i = (p_i - o_i) / |p_i - o_i|
//   q_ddot   = J# (a* - J_dot q_dot) + (I - J# J) q_ddot_0
//   tau      = M(q) q_ddot + C(q, q_dot) q_dot + g(q)
// J# the damped pseudo-inverse of the core (damping only below manipulability_min), f(d) the
// paper's repulsion with f_max below d_lim, k_g = gradient_gain, D_q = joint_damping. The
// defaults carry nullspace_avoidance's null-space impedance into joint space: along a self-motion
// that moves the elbow by rho0 per radian, M_N x_ddot + D_N x_dot = f becomes
// theta_ddot = f rho0 / (M_N rho0^2) - (D_N / M_N) theta_dot, so k_g = 1 / (M_N rho0^2) = 650
// (M_N = 0.02 kg, rho0 = 0.28 m, hit_arm's start pose) and D_q = D_N / M_N = 50 1/s.
//
// Parameters: K, d_safe, d_lim (repulsion), gradient_gain, joint_damping (null space),
// emergency_ramp_ms, resume_hysteresis (emergency), the inner loop's gains and damping (the names
// and defaults of ExtendedInverseDynamics). No ports (a control law).
//
// Emergency (d_min < d_lim): the task stiffness ramps to 0 within emergency_ramp_ms (K_D kept),
// the trajectory is asked to hold, the repulsion stays at f_max; resumed above d_lim +
// resume_hysteresis. When a witness below d_lim is one the null space cannot move (its distance
// rate per unit of null-space joint speed, |(I - J# J) J_p^T n|, below 1 mm/rad: the hand, under
// a full 6-D task), the stiffness stays: the tool is held where the trajectory stops it.
//
// Diagnostics: psi is the transported arm angle from start (reported, never used), repulsion the
// sum of f(d_i); Q, f_N and x_N belong to the arm-angle law and stay 0.
//
// Real time: update() and start() allocate nothing, lock nothing, throw nothing; every matrix is
// fixed-size and the workspace is built in configure().
#include <algorithm>
#include <cmath>

#include "gradient_projection.hpp"
#include "selfmotion/arm/arm_angle.hpp"
#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/control/approach_rate.hpp"
#include "selfmotion/control/extended_inverse_dynamics.hpp"

namespace selfmotion::plugins {

using control::ControlInput;
using control::ControlOutput;
using control::Mode;
using control::Vector6;
using control::Vector7;
namespace gp = gradient_projection;

// Indices of ControlOutput::diagnostics, in the manifest's order.
enum Diagnostic : std::size_t { kPsi };

class GradientProjection final : public control::ControlLaw {
 public:
  // Below this distance rate per unit null-space joint speed a witness counts as unmovable.
  static constexpr double kMinLeverage = 1e-3;  // m/rad

  static PluginManifest manifest() {
    ManifestBuilder m("gradient_projection", PluginKind::kControlLaw,
                      "peer law: distance-potential gradient projected into the task's null space (no arm angle)");
    m.param_double("K", 6.0, 0.0, 1e4, "N m", "repulsion gain of f(d) = K (1/d - 1/d_safe), as nullspace_avoidance")
        .param_double("d_safe", 0.05, 1e-4, 10.0, "m", "distance below which the obstacle repels")
        .param_double("d_lim", 0.01, 1e-5, 10.0, "m",
                      "distance below which the repulsion is f_max (emergency); d_lim < d_safe (a manifest rule)")
        .param_double("gradient_gain", 650.0, 0.0, 1e4, "1/(kg m^2)",
                      "k_g: joint acceleration per N m of repulsion torque J_p^T f n (an inverse inertia; "
                      "650 = 1 / (M_N rho0^2), nullspace_avoidance's M_N = 0.02 kg at a 0.28 m elbow lever)")
        .param_double("joint_damping", 50.0, 0.0, 1e3, "1/s",
                      "D_q: null-space joint damping, q_ddot_0 -= D_q q_dot (50 = D_N / M_N of "
                      "nullspace_avoidance); must be > 0 when gradient_gain > 0 (a manifest rule)")
        .param_double("emergency_ramp_ms", 30.0, 1.0, 1000.0, "ms", "task stiffness ramps to zero / back within this")
        .param_double("resume_hysteresis", 0.005, 0.0, 1.0, "m", "leave emergency above d_lim + this")
        // The arm-angle law's bounds on self-motion and its approach lead, the same names and
        // defaults: both laws keep their null-space motion within the same joint limits and
        // repel on the same potential (selfmotion/control/approach_rate.hpp).
        .param_double("max_joint_speed_ratio", 0.5, 0.0, 1.0, "",
                      "share of each joint's velocity limit the null-space motion may use (0: unbounded)")
        .param_double("speed_limit_ms", 10.0, 1.0, 1000.0, "ms", "time constant of the null-space speed bound")
        .param_double("max_joint_acceleration_ratio", 0.0, 0.0, 10.0, "",
                      "share of joint_acceleration_limit the null-space motion may ask of each joint (0: unbounded)")
        .param_double("joint_acceleration_limit", 10.0, 1e-3, 1e4, "rad/s^2", "the joints' acceleration limit (URDF has none)")
        .param_double("approach_lead_ms", 0.0, 0.0, 1000.0, "ms",
                      "repel at the distance the nearest obstacle will have closed in this time (0: off)")
        .param_double("approach_lead_max", 0.05, 0.0, 1.0, "m", "the most that lead takes off a distance")
        .param_double("approach_range", 0.15, 0.0, 10.0, "m",
                      "the approach rate needs a whole window of distances below this")
        .param_double("approach_window_ms", 100.0, 2.0, 2000.0, "ms", "window of the approach rate");
    // The inner loop: the core's parameters (names, defaults, ranges), without the arm angle's.
    control::ExtendedInverseDynamics::declare_inner_loop_params(m);
    m.rule_less("d_lim", "d_safe", "d_lim < d_safe (the emergency distance inside the repulsion's reach)");
    ParamRule damped;
    damped.param = "joint_damping";
    damped.reads = {"gradient_gain"};
    damped.message = "joint_damping > 0 when gradient_gain > 0 (an undamped null space drifts)";
    damped.check = [](const Parameters& p, const PathResolver&) -> std::string {
      if (p.get_double("gradient_gain") == 0.0 || p.get_double("joint_damping") > 0.0) return {};
      return "got joint_damping = 0 with gradient_gain = " + std::to_string(p.get_double("gradient_gain"));
    };
    m.rule(std::move(damped));
    m.diagnostic("psi", "rad", "the arm angle (the law does not use it; it shows the self-motion it makes)");
    return m.build();
  }

  Status configure(const arm::ArmModel& model, const Parameters& p, spdlog::logger&) override {
    if (Status s = check_param_rules(manifest(), p); !s) return s;
    try {
      arm::require_srs(model);
      psi_reference_ = arm::make_arm_angle_reference(model);
    } catch (const arm::ModelError& e) {
      return Status::Invalid(e.what());
    }
    model_ = &model;
    data_ = std::make_unique<arm::ArmData>(model);
    rep_ = {p.get_double("K"), p.get_double("d_safe"), p.get_double("d_lim")};
    approach_.lead_s = p.get_double("approach_lead_ms") * 1e-3;
    approach_.lead_max = p.get_double("approach_lead_max");
    approach_.range = p.get_double("approach_range");
    approach_window_s_ = p.get_double("approach_window_ms") * 1e-3;
    gradient_gain_ = p.get_double("gradient_gain");
    joint_damping_ = p.get_double("joint_damping");
    speed_ratio_ = p.get_double("max_joint_speed_ratio");
    speed_tau_s_ = p.get_double("speed_limit_ms") * 1e-3;
    accel_ratio_ = p.get_double("max_joint_acceleration_ratio");
    accel_limit_ = p.get_double("joint_acceleration_limit");
    for (int i = 0; i < arm::kDof; ++i) joint_speed_limit_[i] = model.joints()[static_cast<std::size_t>(i)].velocity;
    ramp_.d_lim = rep_.d_lim;
    ramp_.ramp_s = p.get_double("emergency_ramp_ms") * 1e-3;
    ramp_.hysteresis = p.get_double("resume_hysteresis");
    kp_ << Eigen::Vector3d::Constant(p.get_double("kp_position")), Eigen::Vector3d::Constant(p.get_double("kp_orientation"));
    kd_ << Eigen::Vector3d::Constant(p.get_double("kd_position")), Eigen::Vector3d::Constant(p.get_double("kd_orientation"));
    ki_ << Eigen::Vector3d::Constant(p.get_double("ki_position")), Eigen::Vector3d::Constant(p.get_double("ki_orientation"));
    integral_limit_ = p.get_double("integral_limit");
    damping_max_ = p.get_double("damping_max");
    manipulability_min_ = p.get_double("manipulability_min");
    return Status::Ok();
  }

  void start(const ControlInput& in, const Vector7&) noexcept override {
    approach_.reset();
    approach_.window = std::clamp(static_cast<int>(std::lround(approach_window_s_ / std::max(in.dt, 1e-6))), 2,
                                  control::ApproachRate::kMaxWindow);
    integral_.setZero();
    ramp_.reset();
    psi_reference_.active = false;  // the next update measures psi from the arm plane it finds
  }

  void update(const ControlInput& in, ControlOutput& out) noexcept override {
    auto& d = *data_;
    const auto& model = *model_;
    arm::forward_kinematics(model, d, in.q);
    arm::tip_jacobian(model, d);
    arm::tip_bias_acceleration(model, d, in.q_dot);
    arm::mass_matrix(model, d);
    arm::nonlinear_effects(model, d, in.q_dot);
    arm::update_arm_angle(model, d, psi_reference_);  // diagnostic only
    const arm::Matrix6x7& J = d.J_BT;

    // The damped pseudo-inverse, as the core computes it; (I - J# J) x is x - J# (J x).
    const double manipulability = std::sqrt(std::max(0.0, (J * J.transpose()).determinant()));
    Eigen::Matrix<double, 7, 6> J_pinv;
    control::damped_pseudo_inverse(J, manipulability, damping_max_, manipulability_min_, J_pinv);
    auto project = [&](const Vector7& x) -> Vector7 { return x - J_pinv * (J * x); };

    // Repulsion gradient: sum_i J_p(p_i)^T f(d_i - lead) n_i over every witness, whatever its
    // part; the lead is the approach rate's, as in the arm-angle law.
    const double lead = approach_.update(in.has_distance ? in.d_min : 1e9, in.dt, in.has_distance);
    const gp::ArmPoints points = gp::arm_points(model, d);
    Vector7 gradient = Vector7::Zero();
    double repulsion = 0.0;
    bool unmovable_close = false;
    for (int i = 0; i < std::min(in.witness_count, control::kMaxWitnesses); ++i) {
      const auto& w = in.witnesses[static_cast<std::size_t>(i)];
      // As the arm-angle law's repel(): at most half of what is left to d_lim.
      const double f = rep_(w.distance - std::clamp(0.5 * (w.distance - rep_.d_lim), 0.0, lead));
      const Eigen::Vector3d diff = w.p_B_arm - w.p_B_obstacle;
      const double norm = diff.norm();
      if (f == 0.0 || norm < 1e-12) continue;  // touching: no direction to push along
      arm::Matrix3x7 J_p;
      gp::witness_jacobian(model, d, w, points, J_p);
      const Vector7 push = J_p.transpose() * (diff / norm);  // d(d_i)/dq
      gradient += f * push;
      repulsion += f;
      if (w.distance < rep_.d_lim && project(push).norm() < kMinLeverage) unmovable_close = true;
    }
    const double d_min = in.has_distance ? in.d_min : 1e9;
    ramp_.step(d_min, in.dt, /*yield=*/!unmovable_close);
    const double s = ramp_.gain_scale;

    // Cartesian inner loop (the core's, AVOIDANCE.md §6): K_D stays full, stiffness ramps with s.
    const Eigen::Vector3d p = d.X_BT.translation();
    const Eigen::Matrix3d R = d.X_BT.rotation();
    Vector6 e_x;
    e_x.head<3>() = in.has_reference ? Eigen::Vector3d(in.p_ref_B - p) : Eigen::Vector3d::Zero();
    e_x.tail<3>() = in.has_reference ? control::orientation_error(in.R_ref_B, R) : Eigen::Vector3d::Zero();
    const Vector6 e_v = (in.has_reference ? in.v_ref : Vector6::Zero()) - J * in.q_dot;
    if (s >= 1.0 && ki_.maxCoeff() > 0) {
      integral_ = (integral_ + e_x * in.dt).cwiseMax(-integral_limit_).cwiseMin(integral_limit_);
    }
    Vector6 a_star = in.has_reference ? in.a_ref : Vector6::Zero();
    a_star += kd_.cwiseProduct(e_v) + s * (kp_.cwiseProduct(e_x) + ki_.cwiseProduct(integral_));

    // Task, then the projected gradient and damping.
    const Vector7 q_ddot_0 = gradient_gain_ * gradient - joint_damping_ * in.q_dot;
    // Within the joints' limits as the arm-angle law's self-motion is (null_space_scale).
    const Vector7 a_N = project(q_ddot_0);
    const double scale =
        gp::null_space_scale(a_N, project(in.q_dot), joint_speed_limit_, speed_ratio_, speed_tau_s_, accel_limit_, accel_ratio_);
    out.q_ddot = J_pinv * (a_star - d.tip_bias) + scale * a_N;
    out.tau.noalias() = d.M * out.q_ddot;
    out.tau += d.nle;

    out.mode = ramp_.emergency ? Mode::kEmergency : (d_min < rep_.d_safe ? Mode::kAvoiding : Mode::kNormal);
    out.request_hold = ramp_.emergency;
    out.diagnostics[kPsi] = d.arm_angle.psi;
    out.repulsion = repulsion;
    out.d_min = d_min;
    out.ee_position_error = e_x.head<3>().norm();
    out.ee_orientation_error = e_x.tail<3>().norm();
  }

 private:
  const arm::ArmModel* model_ = nullptr;
  std::unique_ptr<arm::ArmData> data_;
  arm::ArmAngleReference psi_reference_;
  gp::Repulsion rep_;
  control::ApproachRate approach_;
  double approach_window_s_ = 0.1;
  gp::EmergencyRamp ramp_;
  double gradient_gain_ = 650.0, joint_damping_ = 50.0;
  double speed_ratio_ = 0.5, speed_tau_s_ = 0.01, accel_ratio_ = 0.0, accel_limit_ = 10.0;
  Vector7 joint_speed_limit_ = Vector7::Zero();
  Vector6 kp_ = Vector6::Zero(), kd_ = Vector6::Zero(), ki_ = Vector6::Zero();
  double integral_limit_ = 0.01, damping_max_ = 0.05, manipulability_min_ = 0.005;
  Vector6 integral_ = Vector6::Zero();
};

}  // namespace selfmotion::plugins

SELFMOTION_CONTROL_LAW(selfmotion::plugins::GradientProjection);
