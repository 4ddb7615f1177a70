// nullspace_avoidance: the paper's law (AVOIDANCE.md §4-6). The tool follows its reference
// through the Cartesian inner loop while the elbow moves out of the way by self-motion: the
// distance witnesses push on the arm angle through a virtual potential field, and the null
// space answers as a mass-damper (-spring) in the elbow's arc length x_N = rho0 o(psi).
//
// Per cycle: Q = sum_i f(d_i) c_i . (u x (p_i - S)) over the witnesses on the upper arm, the
// forearm and the arm plane (self-motion moves nothing else in that way); f_N = Q / (rho0 o'(psi));
// psi_ddot_des from M_N x_N_ddot + D_N x_N_dot + K_N x_N = f_N (or its M_N = 0 form); then the
// shared extended inverse dynamics realises the task and psi_ddot_des (decoupling exact|paper).
//
// Self-motion speed: the paper's terminal elbow speed is f_N / D_N (1 m/s per newton at
// D_N = 1), far above what the joints can do when a stiffness or a sliding contact keeps a net
// force on x_N. The arm-angle rate is therefore bounded so that the self-motion alone uses at
// most max_joint_speed_ratio of every joint's velocity limit (psi_dot_max = ratio min_i
// v_i / |n_q,i|), approached with time constant speed_limit_ms. A deviation from the paper;
// it changes transients only, never where the null space comes to rest.
//
// Null-space disturbance observer (a deviation from the paper, off with observer_ms = 0):
// what the model does not know (5 % more mass, friction) accelerates the arm angle apart from
// the command, psi_ddot_measured - psi_ddot_commanded; low-passed over observer_ms and
// subtracted from the command, it makes the null space behave as the mass-damper it is asked to
// be, so that the (M_N, D_N) sets no longer drift apart by delta M_N / D_N.
//
// Emergency (d_min < d_lim): the task gains ramp to zero within emergency_ramp_ms, the
// trajectory is asked to hold, the repulsion stays at f_max; once d_min > d_lim + hysteresis
// the gains ramp back. When the part that is too close is one self-motion cannot move (wrist,
// hand, tool), the gains stay: the tool is held stiffly where the trajectory stops it. "Fallback requested": d_min < d_safe while self-motion cannot help
// (|Q| small against the repulsion it could have) and d_min not growing, for fallback_window_ms.
//
// update() is the sequence of these stages, each a function or small struct in
// avoidance_stages.hpp with its own test (docs/CONTROL_LAWS.md, "One cycle, stage by stage").
#include <algorithm>
#include <cmath>

#include "avoidance_math.hpp"
#include "avoidance_stages.hpp"
#include "selfmotion/control/extended_inverse_dynamics.hpp"

namespace selfmotion::plugins {

using control::ArmPart;
using control::ControlInput;
using control::ControlOutput;
using control::Mode;
using control::Vector7;

// Indices of ControlOutput::diagnostics, in the manifest's order.
enum Diagnostic : std::size_t { kPsi, kXN, kFN, kQ };

class NullspaceAvoidance final : public control::ControlLaw {
 public:
  static PluginManifest manifest() {
    ManifestBuilder m("nullspace_avoidance", PluginKind::kControlLaw,
                      "null-space obstacle avoidance by self-motion (arm angle, potential field, mass-damper)");
    m.param_double("K", 6.0, 0.0, 1e4, "N m", "repulsion gain of f(d) = K (1/d - 1/d_safe) (eq. 19 corrected)")
        .param_double("d_safe", 0.05, 1e-4, 10.0, "m", "distance below which the obstacle repels")
        .param_double("d_lim", 0.01, 1e-5, 10.0, "m",
                      "distance below which the repulsion is f_max (emergency); d_lim < d_safe (a manifest rule: "
                      "validate refuses it at the parameter)")
        .param_double("M_N", 0.02, 0.0, 1e3, "kg",
                      "null-space mass on x_N = rho0 o(psi) (0: first-order velocity loop of gain k_v)")
        .param_double("D_N", 1.0, 1e-6, 1e5, "N s/m", "null-space damping on x_N")
        .param_double("K_N", 0.0, 0.0, 1e6, "N/m", "null-space stiffness back to psi = 0 (0: the paper's eq. 21)")
        .param_double("k_v", 1000.0, 1.0, 1e5, "1/s",
                      "velocity-loop gain when M_N = 0 (stable for k_v dt < ~1; refused above k_v dt = 1.5)")
        .param_string("o_function", std::string("simple"), {"simple", "classic", "euler"},
                      "null-space coordinate from the arm angle (Table 1): psi, sin psi, 2 sin(psi/2)")
        .param_double("emergency_ramp_ms", 30.0, 1.0, 1000.0, "ms",
                      "below d_lim the task gains ramp to zero within this (not when the part too close is one "
                      "self-motion cannot move), back above d_lim + resume_hysteresis")
        .param_double("resume_hysteresis", 0.005, 0.0, 1.0, "m", "leave emergency above d_lim + this")
        .param_double("fallback_window_ms", 200.0, 1.0, 1e5, "ms",
                      "\"fallback requested\" when self-motion has had no leverage and d has not grown for this long")
        .param_double("fallback_q_ratio", 0.05, 0.0, 1.0, "", "self-motion is stuck when |Q| is below this share of sum f |dp/dpsi|")
        .param_double("max_joint_speed_ratio", 0.5, 0.0, 1.0, "",
                      "share of each joint's velocity limit the self-motion may use (0: unbounded, the paper's law)")
        .param_double("speed_limit_ms", 10.0, 1.0, 1000.0, "ms", "time constant of the self-motion speed bound")
        .param_double("approach_lead_ms", 0.0, 0.0, 1000.0, "ms",
                      "repel at the distance the nearest obstacle will have closed in this time (0: off, the paper's law)")
        .param_double("approach_lead_max", 0.05, 0.0, 1.0, "m", "the most that lead takes off a distance")
        .param_double("approach_range", 0.15, 0.0, 10.0, "m",
                      "the approach rate needs a whole window of distances below this (an obstacle coming into view is no approach)")
        .param_double("approach_window_ms", 100.0, 2.0, 2000.0, "ms",
                      "window of the approach rate (at least one camera frame: the map's distance moves in steps)")
        .param_double("max_joint_acceleration_ratio", 0.0, 0.0, 10.0, "",
                      "share of joint_acceleration_limit the self-motion may ask of each joint (0: unbounded, the paper's law)")
        .param_double("joint_acceleration_limit", 10.0, 1e-3, 1e4, "rad/s^2",
                      "the joints' acceleration limit (URDF has none), for max_joint_acceleration_ratio")
        .param_double("observer_ms", 50.0, 0.0, 1e4, "ms",
                      "null-space disturbance observer time constant (0: off, the paper's law; "
                      "docs/CONTROL_LAWS.md, deviations)");
    m.rule_less("d_lim", "d_safe", "d_lim < d_safe (the emergency distance inside the repulsion's reach)");
    control::ExtendedInverseDynamics::declare_params(m);
    m.diagnostic("psi", "rad", "the arm angle")
        .diagnostic("x_N", "m", "the null-space coordinate rho0 o(psi) (eq. 21)")
        .diagnostic("f_N", "N", "the repulsion's force on x_N, Q / (rho0 o'(psi))")
        .diagnostic("Q", "N m", "the generalised repulsion on the arm angle (AVOIDANCE.md)");
    return m.build();
  }

  Status configure(const arm::ArmModel& model, const Parameters& p, spdlog::logger&) override {
    if (Status s = check_param_rules(manifest(), p); !s) return s;
    if (Status s = core_.configure(model, p); !s) return s;
    rep_.K = p.get_double("K");
    rep_.d_safe = p.get_double("d_safe");
    rep_.d_lim = p.get_double("d_lim");
    null_space_.M_N = p.get_double("M_N");
    null_space_.D_N = p.get_double("D_N");
    null_space_.K_N = p.get_double("K_N");
    null_space_.k_v = p.get_double("k_v");
    if (null_space_.M_N == 0.0 && null_space_.k_v * 1e-3 > 1.5) {
      return Status::Invalid("parameter 'k_v': with M_N = 0 the loop is unstable at 1 kHz for k_v dt above about 1, got k_v = " +
                           std::to_string(null_space_.k_v));
    }
    parse_o_function(p.get_string("o_function"), o_);
    psi_limit_ = o_function_limit(o_);
    modes_.d_lim = rep_.d_lim;
    modes_.d_safe = rep_.d_safe;
    modes_.ramp_s = p.get_double("emergency_ramp_ms") * 1e-3;
    modes_.hysteresis = p.get_double("resume_hysteresis");
    modes_.window_s = p.get_double("fallback_window_ms") * 1e-3;
    modes_.q_ratio = p.get_double("fallback_q_ratio");
    observer_.time_constant_s = p.get_double("observer_ms") * 1e-3;
    speed_ratio_ = p.get_double("max_joint_speed_ratio");
    speed_tau_s_ = p.get_double("speed_limit_ms") * 1e-3;
    accel_ratio_ = p.get_double("max_joint_acceleration_ratio");
    approach_.lead_s = p.get_double("approach_lead_ms") * 1e-3;
    approach_.lead_max = p.get_double("approach_lead_max");
    approach_.range = p.get_double("approach_range");
    approach_window_s_ = p.get_double("approach_window_ms") * 1e-3;
    accel_limit_ = p.get_double("joint_acceleration_limit");
    for (int i = 0; i < arm::kDof; ++i) joint_speed_limit_[i] = model.joints()[static_cast<std::size_t>(i)].velocity;
    return Status::Ok();
  }

  void start(const ControlInput& in, const Vector7&) noexcept override {
    core_.start(in);
    modes_.reset();
    approach_.reset();
    approach_.window = std::clamp(static_cast<int>(std::lround(approach_window_s_ / std::max(in.dt, 1e-6))), 2,
                                  ApproachRate::kMaxWindow);
    observer_.reset();
  }

  // One cycle as the sequence of its stages (avoidance_stages.hpp), each tested on its own.
  void update(const ControlInput& in, ControlOutput& out) noexcept override {
    core_.prepare(in);
    const auto& aa = core_.data().arm_angle;
    const double rho0 = core_.rho0();
    const double psi = core_.psi();
    const double psi_dot = core_.psi_dot();
    const double d_min = in.has_distance ? in.d_min : 1e9;

    // (a) The generalised repulsion on the arm angle, eq. 20 summed over the distinct obstacles.
    //     (a') on the distances the nearest obstacle is about to close to.
    const double lead = approach_.update(d_min, in.dt, in.has_distance);
    const RepulsionSum r = repel(rep_, in.witnesses.data(), in.witness_count, aa.u_B, aa.p_BS, lead);
    // (b) The null space as a mass-damper(-spring) in x_N = rho0 o(psi), eq. 21.
    const ODerivatives o = o_function(o_, std::clamp(psi, -psi_limit_, psi_limit_));
    const NullSpaceCommand n = null_space_command(null_space_, r.Q, rho0, o, psi_dot);
    // (d'), (c), (d), (e): the deviations from the paper that shape the command, then the
    //     o-function's range. The acceleration bound shapes the self-motion asked for; the observer
    //     then adds what the plant takes away (friction holding joint 1 still), which the bound
    //     must not cut off; the speed bound clamps the result.
    double psi_ddot_des = n.psi_ddot;
    if (accel_ratio_ > 0) {
      psi_ddot_des = bound_self_motion_acceleration(psi_ddot_des, psi_dot,
                                                    self_motion_acceleration_limit(aa.n_q, accel_limit_, accel_ratio_));
    }
    psi_ddot_des = observer_.correct(psi_ddot_des, psi_dot, in.dt);
    if (speed_ratio_ > 0) {
      const double psi_dot_max = self_motion_speed_limit(aa.n_q, joint_speed_limit_, speed_ratio_);
      psi_ddot_des = bound_self_motion_speed(psi_ddot_des, psi_dot, psi_dot_max, speed_tau_s_);
    }
    psi_ddot_des = hold_psi_limit(psi_ddot_des, psi, psi_dot, psi_limit_);
    // (f) Emergency (the task-gain ramp) and the fallback trigger.
    modes_.step(d_min, r.Q, r.Q_possible, in.dt,
                /*yield=*/!unmovable_within(in.witnesses.data(), in.witness_count, modes_.d_lim));

    core_.finish(in, psi_ddot_des, modes_.gain_scale, out);
    observer_.record(psi_ddot_des, psi_dot);

    out.mode = modes_.mode(out.mode);
    out.request_hold = modes_.emergency;
    out.repulsion = r.repulsion;
    out.d_min = d_min;
    out.diagnostics[kPsi] = psi;
    out.diagnostics[kXN] = rho0 * o.o;
    out.diagnostics[kFN] = n.f_N;
    out.diagnostics[kQ] = r.Q;
  }

 private:
  control::ExtendedInverseDynamics core_;
  Repulsion rep_;
  OFunction o_ = OFunction::kSimple;
  double psi_limit_ = 1e9;
  NullSpaceDynamics null_space_;
  DisturbanceObserver observer_;
  double speed_ratio_ = 0.5, speed_tau_s_ = 0.01;
  double accel_ratio_ = 0.0, accel_limit_ = 10.0;
  ApproachRate approach_;
  double approach_window_s_ = 0.1;
  Vector7 joint_speed_limit_ = Vector7::Zero();
  ModeMachine modes_;
};

}  // namespace selfmotion::plugins

SELFMOTION_CONTROL_LAW(selfmotion::plugins::NullspaceAvoidance);
