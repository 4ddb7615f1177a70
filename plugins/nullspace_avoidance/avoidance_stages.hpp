// The stages of one nullspace_avoidance cycle (AVOIDANCE.md §4-5, docs/CONTROL_LAWS.md), each a
// plain function or a small struct with its state, so that each is tested on its own
// (tests/plugins/nullspace_avoidance/avoidance_stages_test.cpp). In the order update() runs them:
//
//   (a') ApproachRate     how fast d_min closes in: the lead taken off the distances in (a)
//   (a) repel             witnesses -> Q (eq. 20), the sum of f(d_i), and the leverage Q could have
//   (b) null_space_command Q -> f_N and psi_ddot from M_N x_ddot + D_N x_dot + K_N x = f_N (eq. 21),
//                         or its first-order form when M_N = 0
//   (d') bound_self_motion_acceleration   keeps the psi_ddot asked for within a share of the
//                         joints' acceleration limit along n_q
//   (c) DisturbanceObserver   subtracts the low-passed psi_ddot_measured - psi_ddot_commanded
//                         (after the bound: what friction takes away is given back, not cut off)
//   (d) bound_self_motion_speed   keeps psi_dot within what the joints allow along n_q
//   (e) hold_psi_limit    past the o-function's range: hold psi at its limit instead
//   (f) ModeMachine       emergency with hysteresis and the task-gain ramp; the fallback trigger
//
// Everything here is real-time safe: no allocation, no lock, no throw.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "avoidance_math.hpp"
#include "selfmotion/control/approach_rate.hpp"
#include "selfmotion/control/control_law.hpp"

namespace selfmotion::plugins {

// (a) Repulsion and Q --------------------------------------------------------------------------

struct RepulsionSum {
  double Q = 0.0;           // sum_i f(d_i) c_i . (u x (p_i - S)) [N m]
  double Q_possible = 0.0;  // sum_i f(d_i) |u x (p_i - S)|: the largest |Q| these forces could give
  double repulsion = 0.0;   // sum_i f(d_i) [N]
};

// Only the witnesses on the upper arm, the forearm and the arm plane count: self-motion moves no
// other arm point by u x (p - S).
inline bool self_motion_moves(control::ArmPart part) noexcept {
  return part == control::ArmPart::kUpperArm || part == control::ArmPart::kForearm ||
         part == control::ArmPart::kArmPlane;
}

// Whether a witness closer than `d` lies on a part self-motion cannot move.
inline bool unmovable_within(const control::WitnessPair* witnesses, int count, double d) noexcept {
  for (int i = 0; i < count; ++i)
    if (witnesses[i].distance < d && !self_motion_moves(witnesses[i].part)) return true;
  return false;
}

// `lead` [m] is taken off every witness distance before f(d), up to half of its distance to
// d_lim: the distance the nearest obstacle is expected to close in the lead time
// (ApproachRate); 0 is the paper's eq. 20.
inline RepulsionSum repel(const Repulsion& f, const control::WitnessPair* witnesses, int count,
                          const Eigen::Vector3d& u, const Eigen::Vector3d& p_S, double lead = 0.0) noexcept {
  RepulsionSum s;
  for (int i = 0; i < count; ++i) {
    const auto& w = witnesses[i];
    if (!self_motion_moves(w.part)) continue;
    // The lead takes at most half of what is left to d_lim: it never saturates f at f_max
    // before the distance itself is at d_lim, so the forces of two obstacles keep their order.
    const double f_i = f(w.distance - std::clamp(0.5 * (w.distance - f.d_lim), 0.0, lead));
    s.repulsion += f_i;
    double lever = 0.0;
    s.Q += witness_torque(f_i, w.p_B_arm, w.p_B_obstacle, u, p_S, &lever);
    s.Q_possible += f_i * lever;
  }
  return s;
}

// (a') Approach rate: control::ApproachRate (selfmotion/control/approach_rate.hpp), shared with
// the peer law so that both repel on the same potential.
using control::ApproachRate;

// (b) Null-space dynamics, eq. 21 --------------------------------------------------------------

struct NullSpaceDynamics {
  double M_N = 0.02;   // kg (0: first-order velocity loop of gain k_v)
  double D_N = 1.0;    // N s/m
  double K_N = 0.0;    // N/m
  double k_v = 1000.0; // 1/s, only for M_N = 0
};

struct NullSpaceCommand {
  double f_N = 0.0;       // Q / (rho0 o'(psi)) [N]
  double psi_ddot = 0.0;  // rad/s^2
};

// `o` at the (clamped) arm angle, `rho0` the elbow lever at activation; rho0 <= 0 (never
// activated) gives no force and no command.
inline NullSpaceCommand null_space_command(const NullSpaceDynamics& n, double Q, double rho0, const ODerivatives& o,
                                           double psi_dot) noexcept {
  NullSpaceCommand c;
  if (rho0 <= 0) return c;
  c.f_N = Q / (rho0 * o.d1);
  c.psi_ddot = n.M_N > 0 ? mass_damper_psi_ddot(c.f_N, n.M_N, n.D_N, n.K_N, rho0, o, psi_dot)
                         : damper_psi_ddot(c.f_N, n.D_N, n.K_N, n.k_v, rho0, o, psi_dot);
  return c;
}

// (c) Null-space disturbance observer ------------------------------------------------------------

// Estimates what accelerates psi apart from the command (unmodelled mass, friction):
// psi_ddot_measured - psi_ddot_commanded of the last cycle, low-passed with time constant
// time_constant_s, and subtracts it from this cycle's command. time_constant_s = 0: off.
struct DisturbanceObserver {
  double time_constant_s = 0.05;
  double estimate = 0.0;
  double last_command = 0.0, last_psi_dot = 0.0;
  bool have_last = false;

  void reset() noexcept {
    estimate = 0.0;
    last_command = 0.0;
    have_last = false;
  }
  // The command corrected by the estimate (unchanged when off).
  double correct(double command, double psi_dot, double dt) noexcept {
    if (time_constant_s <= 0) return command;
    if (have_last) {
      const double measured = (psi_dot - last_psi_dot) / dt;
      estimate += std::min(1.0, dt / time_constant_s) * ((measured - last_command) - estimate);
    }
    return command - estimate;
  }
  // What was finally commanded this cycle (after every later stage) and the psi_dot it started from.
  void record(double command_sent, double psi_dot) noexcept {
    last_command = command_sent;
    last_psi_dot = psi_dot;
    have_last = true;
  }
};

// (d) Self-motion speed bound --------------------------------------------------------------------

// The fastest arm-angle rate at which the self-motion alone, q_dot = n_q psi_dot, keeps every joint
// within `ratio` of its velocity limit: ratio min_i v_i / |n_q,i| (1e9 where nothing binds).
inline double self_motion_speed_limit(const arm::Vector7& n_q, const arm::Vector7& joint_speed_limit, double ratio) noexcept {
  double psi_dot_max = 1e9;
  for (int i = 0; i < arm::kDof; ++i) {
    const double n = std::abs(n_q[i]);
    if (n > 1e-9 && joint_speed_limit[i] > 0) psi_dot_max = std::min(psi_dot_max, ratio * joint_speed_limit[i] / n);
  }
  return psi_dot_max;
}

// Clamps the command so psi_dot approaches +-psi_dot_max with time constant tau_s and never passes
// it; a command that keeps within that passes unchanged.
inline double bound_self_motion_speed(double command, double psi_dot, double psi_dot_max, double tau_s) noexcept {
  return std::clamp(command, (-psi_dot_max - psi_dot) / tau_s, (psi_dot_max - psi_dot) / tau_s);
}

// (d') Self-motion acceleration bound ----------------------------------------------------------

// The largest arm-angle acceleration whose self-motion alone, q_ddot = n_q psi_ddot, keeps every
// joint within `ratio` of the acceleration limit a_max: ratio a_max / max_i |n_q,i| (1e9 where
// nothing binds).
inline double self_motion_acceleration_limit(const arm::Vector7& n_q, double a_max, double ratio) noexcept {
  const double n = n_q.cwiseAbs().maxCoeff();
  return n > 1e-9 && a_max > 0 ? ratio * a_max / n : 1e9;
}

// Clamps a command that speeds the self-motion up to +-psi_ddot_max; one that slows it down
// passes, as does any command within. Braking is left free: between two obstacles (an elbow
// trapped in the arm plane, AVOIDANCE.md section 5) a bounded brake against the stiff barrier
// makes the elbow bounce from one to the other instead of coming to rest, and the stall that
// asks for the planner is never seen.
inline double bound_self_motion_acceleration(double command, double psi_dot, double psi_ddot_max) noexcept {
  if (command * psi_dot < 0.0) return command;
  return std::clamp(command, -psi_ddot_max, psi_ddot_max);
}

// (e) Psi limits ---------------------------------------------------------------------------------

// Past the o-function's range (|psi| > psi_limit) the command is replaced by a stiff hold at the
// limit (400 1/s^2, 40 1/s: critically damped at 20 rad/s); inside it passes unchanged.
inline double hold_psi_limit(double command, double psi, double psi_dot, double psi_limit) noexcept {
  if (std::abs(psi) <= psi_limit) return command;
  const double psi_c = std::clamp(psi, -psi_limit, psi_limit);
  return -400.0 * (psi - psi_c) - 40.0 * psi_dot;
}

// (f) Emergency and fallback ---------------------------------------------------------------------

// Emergency: entered when d_min < d_lim, left when d_min > d_lim + hysteresis; the task-gain scale
// ramps to 0 (and back to 1) by dt / ramp_s per cycle. Fallback: d_min < d_safe, |Q| below
// q_ratio Q_possible (self-motion has no leverage) and d_min not growing (by more than 10 um
// over its lowest since the condition began), continuously for window_s.
struct ModeMachine {
  double d_lim = 0.01, d_safe = 0.05, hysteresis = 0.005, ramp_s = 0.03;
  double window_s = 0.2, q_ratio = 0.05;

  bool emergency = false;
  bool close = false;      // d_min < d_safe this cycle
  double gain_scale = 1.0;
  double stuck_s = 0.0, stuck_d = 1e9;

  void reset() noexcept {
    emergency = false;
    close = false;
    gain_scale = 1.0;
    stuck_s = 0.0;
    stuck_d = 1e9;
  }
  // `yield`: the task gains may ramp down in an emergency. False when an arm part that
  // self-motion cannot move (wrist, hand, tool) is the one too close: nothing would push it
  // away, and with its stiffness gone the tool would drift into the obstacle, so the task is
  // held stiffly where the trajectory stops it.
  void step(double d_min, double Q, double Q_possible, double dt, bool yield = true) noexcept {
    if (!emergency && d_min < d_lim) emergency = true;
    if (emergency && d_min > d_lim + hysteresis) emergency = false;
    const double ramp_step = dt / ramp_s;
    gain_scale = emergency && yield ? std::max(0.0, gain_scale - ramp_step) : std::min(1.0, gain_scale + ramp_step);

    close = d_min < d_safe;
    const bool no_leverage = Q_possible > 0 && std::abs(Q) < q_ratio * Q_possible;
    if (close && no_leverage && d_min <= stuck_d + 1e-5) {
      stuck_s += dt;
    } else {
      stuck_s = 0.0;
      stuck_d = d_min;
    }
    stuck_d = std::min(stuck_d, d_min);
  }
  bool fallback_requested() const noexcept { return stuck_s >= window_s; }
  // The mode to report, given the one the inverse-dynamics core reported (kNormal or kDegenerate).
  control::Mode mode(control::Mode core_mode) const noexcept {
    if (emergency) return control::Mode::kEmergency;
    if (core_mode == control::Mode::kDegenerate) return core_mode;
    if (fallback_requested()) return control::Mode::kFallbackRequested;
    if (close) return control::Mode::kAvoiding;
    return core_mode;
  }
};

}  // namespace selfmotion::plugins
