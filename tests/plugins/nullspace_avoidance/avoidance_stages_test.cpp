// Each stage of the nullspace_avoidance cycle (avoidance_stages.hpp) on its own, against an
// independent oracle: finite differences of a rotated geometry, closed-form step responses of the
// null-space mass-damper, the observer's geometric convergence, brute force for the speed bound.
#include <gtest/gtest.h>

#include <cmath>

#include "avoidance_stages.hpp"

namespace selfmotion::plugins {
namespace {

using control::ArmPart;
using control::Mode;
using control::WitnessPair;

// (a) -------------------------------------------------------------------------------------------

TEST(Repel, QIsTheRateOfEachDistanceUnderSelfMotionWeightedByItsForce) {
  // Oracle: rotate each arm point about the shoulder-wrist axis by +-h (what self-motion does to
  // it) and difference its distance to the obstacle point: Q = sum f(d_i) d(d_i)/dpsi.
  const Repulsion f;
  const Eigen::Vector3d S(0, 0, -0.1), u = Eigen::Vector3d(0.2, -0.3, -1).normalized();
  std::array<WitnessPair, 5> w;
  const ArmPart parts[5] = {ArmPart::kUpperArm, ArmPart::kForearm, ArmPart::kArmPlane, ArmPart::kWrist, ArmPart::kOther};
  const double distances[5] = {0.03, 0.045, 0.008, 0.02, 0.02};
  const Eigen::Vector3d dirs[5] = {{1, 0.2, 0}, {-0.3, 1, 0.1}, {0, 0.4, -1}, {1, 1, 0}, {0, 1, 1}};
  const Eigen::Vector3d points[5] = {{0.05, 0.1, -0.2}, {0.04, 0.2, -0.4}, {0.03, 0.12, -0.35}, {0, 0.1, -0.6}, {0, 0, -0.7}};
  for (int i = 0; i < 5; ++i) {
    w[i].p_B_arm = points[i];
    w[i].p_B_obstacle = points[i] - distances[i] * dirs[i].normalized();
    w[i].distance = distances[i];
    w[i].part = parts[i];
  }
  const RepulsionSum r = repel(f, w.data(), 5, u, S);
  double Q = 0, repulsion = 0, Q_possible = 0;
  const double h = 1e-6;
  for (int i = 0; i < 3; ++i) {  // the wrist and "other" are not moved by self-motion
    auto distance_at = [&](double dpsi) {
      return (S + Eigen::AngleAxisd(dpsi, u) * (w[i].p_B_arm - S) - w[i].p_B_obstacle).norm();
    };
    Q += f(distances[i]) * (distance_at(h) - distance_at(-h)) / (2 * h);
    repulsion += f(distances[i]);
    Q_possible += f(distances[i]) * (w[i].p_B_arm - S).cross(u).norm();
  }
  EXPECT_NEAR(r.Q, Q, 1e-6 * r.Q_possible);
  EXPECT_DOUBLE_EQ(r.repulsion, repulsion);
  EXPECT_NEAR(r.Q_possible, Q_possible, 1e-12);
  EXPECT_LE(std::abs(r.Q), r.Q_possible);
  EXPECT_EQ(repel(f, w.data(), 0, u, S).repulsion, 0.0);
}

TEST(Repel, ForceIsMinusTheGradientOfItsPotentialInsideTheBand) {
  // f(d) = K (1/d - 1/d_safe) = -dU/dd, U = K (ln(d_safe/d) + d/d_safe - 1): checked as
  // f' = -K/d^2 by central differences; f = f_max at d_lim, 0 at d_safe.
  const Repulsion f;
  for (double d : {0.012, 0.02, 0.035, 0.049}) {
    const double h = 1e-7;
    EXPECT_NEAR((f(d + h) - f(d - h)) / (2 * h), -f.K / (d * d), 1e-4 * f.K / (d * d));
  }
  EXPECT_DOUBLE_EQ(f(f.d_lim), f.f_max());
  EXPECT_NEAR(f.f_max(), f.K * (1 / f.d_lim - 1 / f.d_safe), 1e-9);
  EXPECT_EQ(f(f.d_safe), 0.0);
}

// (b) -------------------------------------------------------------------------------------------

// Integrates (psi, psi_dot) with RK4 under the stage's command for a constant force on x_N
// (Q = f_N rho0 o'(psi)), and returns x_N = rho0 o(psi) at t_end.
double integrate_null_space(const NullSpaceDynamics& n, OFunction fn, double f_N, double rho0, double t_end, double dt) {
  auto accel = [&](double psi, double psi_dot) {
    const ODerivatives o = o_function(fn, psi);
    return null_space_command(n, f_N * rho0 * o.d1, rho0, o, psi_dot).psi_ddot;
  };
  double psi = 0, psi_dot = 0;
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < steps; ++k) {
    const double k1p = psi_dot, k1v = accel(psi, psi_dot);
    const double k2p = psi_dot + dt / 2 * k1v, k2v = accel(psi + dt / 2 * k1p, psi_dot + dt / 2 * k1v);
    const double k3p = psi_dot + dt / 2 * k2v, k3v = accel(psi + dt / 2 * k2p, psi_dot + dt / 2 * k2v);
    const double k4p = psi_dot + dt * k3v, k4v = accel(psi + dt * k3p, psi_dot + dt * k3v);
    psi += dt / 6 * (k1p + 2 * k2p + 2 * k3p + k4p);
    psi_dot += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  return rho0 * o_function(fn, psi).o;
}

TEST(NullSpaceCommand, MassDamperStepResponseIsTheClosedFormForEveryOFunction) {
  // M x'' + D x' = f from rest: x(t) = f/D (t - M/D (1 - exp(-D t / M))). Through Euler's
  // o-function the stage must still make x_N (not psi) obey it.
  const double rho0 = 0.2, f = 0.5;
  const NullSpaceDynamics n{0.02, 1.0, 0.0, 1000.0};
  for (OFunction fn : {OFunction::kSimple, OFunction::kEuler, OFunction::kClassic}) {
    for (double t : {0.01, 0.05, 0.2}) {
      const double x = integrate_null_space(n, fn, f, rho0, t, 1e-5);
      const double expected = f / n.D_N * (t - n.M_N / n.D_N * (1 - std::exp(-n.D_N * t / n.M_N)));
      EXPECT_NEAR(x, expected, 1e-9) << static_cast<int>(fn) << " t " << t;
    }
  }
}

TEST(NullSpaceCommand, MassDamperSpringStepResponseIsTheClosedForm) {
  // K_N = 90 N/m, M = 0.02, D = 1: underdamped, x -> f/K with zeta = D / (2 sqrt(K M)).
  const double rho0 = 0.25, f = 20.0;
  const NullSpaceDynamics n{0.02, 1.0, 90.0, 1000.0};
  const double wn = std::sqrt(n.K_N / n.M_N), zeta = n.D_N / (2 * std::sqrt(n.K_N * n.M_N));
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  for (double t : {0.02, 0.06, 0.3}) {
    const double x = integrate_null_space(n, OFunction::kEuler, f, rho0, t, 1e-5);
    const double expected =
        f / n.K_N * (1 - std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t)));
    EXPECT_NEAR(x, expected, 1e-9 * f / n.K_N) << t;
  }
}

TEST(NullSpaceCommand, WithoutMassTheVelocityLoopIsFirstOrderDamping) {
  const double rho0 = 0.2, f = 2.0, D = 1.0, K = 20.0, k_v = 1000.0;
  const NullSpaceDynamics n{0.0, D, K, k_v};
  // On the first-order solution, D x_dot = f - K x, the loop asks for no acceleration of x_N.
  for (OFunction fn : {OFunction::kSimple, OFunction::kEuler}) {
    const double psi = 0.3;
    const ODerivatives o = o_function(fn, psi);
    const double x = rho0 * o.o, x_dot = (f - K * x) / D, psi_dot = x_dot / (rho0 * o.d1);
    const double psi_ddot = null_space_command(n, f * rho0 * o.d1, rho0, o, psi_dot).psi_ddot;
    EXPECT_NEAR(rho0 * (o.d1 * psi_ddot + o.d2 * psi_dot * psi_dot), 0.0, 1e-9);
    // It is the mass-damper of mass D/k_v (AVOIDANCE.md §4), at any state.
    const NullSpaceDynamics as_mass{D / k_v, D, K, 0.0};
    for (double pd : {-0.4, 0.0, 0.9}) {
      EXPECT_NEAR(null_space_command(n, 3.0, rho0, o, pd).psi_ddot, null_space_command(as_mass, 3.0, rho0, o, pd).psi_ddot,
                  1e-9 * (1 + std::abs(null_space_command(as_mass, 3.0, rho0, o, pd).psi_ddot)));
    }
  }
  // Step response: the exact solution of (D/k_v) x'' + D x' + K x = f (two real poles), and within
  // 3 % of the paper's first-order D x' + K x = f.
  const double m = D / k_v, disc = std::sqrt(D * D - 4 * m * K);
  const double s1 = (-D + disc) / (2 * m), s2 = (-D - disc) / (2 * m);
  for (double t : {0.01, 0.05, 0.2}) {
    const double x = integrate_null_space(n, OFunction::kEuler, f, rho0, t, 1e-5);
    const double exact = f / K * (1 + (s2 * std::exp(s1 * t) - s1 * std::exp(s2 * t)) / (s1 - s2));
    EXPECT_NEAR(x, exact, 1e-9 * f / K) << t;
    EXPECT_NEAR(x, f / K * (1 - std::exp(-K * t / D)), 0.03 * f / K) << t;
  }
}

TEST(NullSpaceCommand, NoArmPlaneAtActivationGivesNoForceAndNoCommand) {
  const NullSpaceCommand c = null_space_command({}, 5.0, 0.0, o_function(OFunction::kSimple, 0.1), 0.3);
  EXPECT_EQ(c.f_N, 0.0);
  EXPECT_EQ(c.psi_ddot, 0.0);
  // f_N converts Q [N m] to the force on the arc x_N: the same power, f_N x_N_dot = Q psi_dot.
  const ODerivatives o = o_function(OFunction::kClassic, 0.7);
  const double rho0 = 0.22, Q = 4.2, psi_dot = 0.35;
  EXPECT_NEAR(null_space_command({}, Q, rho0, o, psi_dot).f_N * rho0 * o.d1 * psi_dot, Q * psi_dot, 1e-12);
}

// (c) -------------------------------------------------------------------------------------------

TEST(DisturbanceObserver, ConvergesToAConstantDisturbanceAtItsDesignedRate) {
  // The plant adds a constant d to every commanded psi_ddot. The estimate after k updates is the
  // first-order low-pass's geometric answer d (1 - (1 - dt/T)^k), about d (1 - exp(-t/T)); the
  // corrected command cancels d as it converges.
  const double dt = 1e-3, T = 0.05, d = 3.7, desired = -1.2;
  DisturbanceObserver obs;
  obs.time_constant_s = T;
  obs.reset();
  double psi_dot = 0.1;
  for (int k = 0; k <= 400; ++k) {
    const double cmd = obs.correct(desired, psi_dot, dt);
    const double expected = d * (1 - std::pow(1 - dt / T, k));  // k updates so far (none at k = 0)
    ASSERT_NEAR(obs.estimate, expected, 1e-9) << k;
    ASSERT_NEAR(cmd, desired - expected, 1e-9);
    if (k == 50) {
      EXPECT_NEAR(obs.estimate / d, 1 - std::exp(-1.0), 0.01);
    }
    obs.record(cmd, psi_dot);
    psi_dot += (cmd + d) * dt;  // the plant
  }
  // After 8 time constants the net acceleration is the desired one to 0.1 % of d.
  EXPECT_NEAR(obs.correct(desired, psi_dot, dt) + d, desired, 1e-3 * d);
}

TEST(DisturbanceObserver, OffPassesTheCommandAndAStepLongerThanTIsOneFullUpdate) {
  DisturbanceObserver off;
  off.time_constant_s = 0.0;
  off.record(1.0, 0.0);
  EXPECT_EQ(off.correct(2.5, 10.0, 1e-3), 2.5);
  DisturbanceObserver slow_loop;
  slow_loop.time_constant_s = 1e-3;
  slow_loop.record(1.0, 0.0);
  // dt = 10 T: the gain is capped at 1, the estimate is the whole last discrepancy, 0.03/0.01 - 1 = 2.
  EXPECT_NEAR(slow_loop.correct(0.0, 0.03, 0.01), -2.0, 1e-12);
}

// (d) -------------------------------------------------------------------------------------------

TEST(SpeedBound, LimitIsTheLargestRateEveryJointAllowsByBruteForce) {
  arm::Vector7 n_q, v;
  n_q << 0.9, -2.4, 0.1, 0.0, 1.3, -0.5, 3.1;
  v << 2, 2, 2, 2, 2.5, 3, 3;
  const double ratio = 0.5;
  const double limit = self_motion_speed_limit(n_q, v, ratio);
  // Oracle: scan the rate upwards until some joint of n_q s passes ratio v_i.
  double s = 0;
  while (((n_q * (s + 1e-6)).cwiseAbs().array() <= ratio * v.array()).all()) s += 1e-6;
  EXPECT_NEAR(limit, s, 2e-6);
  EXPECT_NEAR(((n_q * limit).cwiseAbs().array() / (ratio * v.array())).maxCoeff(), 1.0, 1e-12);
  EXPECT_EQ(self_motion_speed_limit(arm::Vector7::Zero(), v, ratio), 1e9);
}

TEST(SpeedBound, ClampsExactlyAtTheLimitAndPassesBelowIt) {
  const double max = 0.8, tau = 0.01, dt = 1e-3;
  // At the limit no further acceleration outwards, any inwards; below it a modest command passes.
  EXPECT_EQ(bound_self_motion_speed(50.0, max, max, tau), 0.0);
  EXPECT_EQ(bound_self_motion_speed(-50.0, max, max, tau), -50.0);
  EXPECT_EQ(bound_self_motion_speed(-50.0, -max, max, tau), 0.0);
  EXPECT_EQ(bound_self_motion_speed(3.0, 0.2, max, tau), 3.0);
  // A huge push from rest: psi_dot approaches the limit as 1 - (1 - dt/tau)^k and never passes it.
  for (double sign : {1.0, -1.0}) {
    double psi_dot = 0;
    for (int k = 1; k <= 200; ++k) {
      psi_dot += bound_self_motion_speed(sign * 1e6, psi_dot, max, tau) * dt;
      ASSERT_LE(std::abs(psi_dot), max);
      ASSERT_NEAR(std::abs(psi_dot), max * (1 - std::pow(1 - dt / tau, k)), 1e-12);
    }
  }
}

// (d') ------------------------------------------------------------------------------------------

TEST(AccelerationBound, LimitIsTheLargestAccelerationEveryJointAllowsByBruteForce) {
  arm::Vector7 n_q;
  n_q << 0.9, -2.4, 0.1, 0.0, 1.3, -0.5, 3.1;
  const double a_max = 10.0, ratio = 1.5;
  const double limit = self_motion_acceleration_limit(n_q, a_max, ratio);
  // Oracle: scan upwards until some joint of n_q a passes ratio a_max.
  double a = 0;
  while (((n_q * (a + 1e-5)).cwiseAbs().array() <= ratio * a_max).all()) a += 1e-5;
  EXPECT_NEAR(limit, a, 2e-5);
  EXPECT_EQ(self_motion_acceleration_limit(arm::Vector7::Zero(), a_max, ratio), 1e9);
  // Speeding up (or from rest) is clamped; slowing down passes; a command within passes.
  EXPECT_EQ(bound_self_motion_acceleration(1e6, 0.0, limit), limit);
  EXPECT_EQ(bound_self_motion_acceleration(-1e6, 0.0, limit), -limit);
  EXPECT_EQ(bound_self_motion_acceleration(1e6, 0.2, limit), limit);
  EXPECT_EQ(bound_self_motion_acceleration(-1e6, -0.2, limit), -limit);
  EXPECT_EQ(bound_self_motion_acceleration(-1e6, 0.2, limit), -1e6);
  EXPECT_EQ(bound_self_motion_acceleration(1e6, -0.2, limit), 1e6);
  EXPECT_EQ(bound_self_motion_acceleration(0.3 * limit, 0.2, limit), 0.3 * limit);
}

// (a') ------------------------------------------------------------------------------------------

// The nearest distance as the controller sees it from a camera's map: d(t) held between frames.
double framed(double d0, double v, double t, double frame_s) { return d0 + v * frame_s * std::floor(t / frame_s); }

TEST(ApproachRate, AClosingObstacleLeadsByItsSpeedTimesTheLeadTime) {
  const double dt = 1e-3;
  for (double frame : {1.0 / 30, 0.1}) {
    for (double v : {-0.05, -0.2}) {
      ApproachRate a;
      a.window = 120;  // longer than a 10 Hz frame
      a.lead_s = 0.3;
      a.lead_max = 0.05;
      double lead = 0;
      a.range = 1.0;
      for (int k = 0; k < 1000; ++k) lead = a.update(framed(0.3, v, k * dt, frame), dt, true);
      // The window sees whole frames only: within one frame's step over the window of the speed.
      EXPECT_NEAR(a.rate, v, std::abs(v) * frame / (119 * dt) + 1e-9) << "frame " << frame << " v " << v;
      EXPECT_NEAR(lead, std::min(0.05, 0.3 * -a.rate), 1e-12);
    }
  }
}

TEST(ApproachRate, RecedingRestingAbsentOrOffGiveNoLead) {
  const double dt = 1e-3;
  ApproachRate a;
  a.window = 50;
  a.range = 1.0;
  a.lead_s = 0.3;
  for (int k = 0; k < 500; ++k) EXPECT_EQ(a.update(0.1 + 0.1 * k * dt, dt, true), 0.0);  // receding
  EXPECT_NEAR(a.rate, 0.1, 1e-9);
  for (int k = 0; k < 500; ++k) a.update(0.04, dt, true);  // at rest
  EXPECT_NEAR(a.rate, 0.0, 1e-9);
  for (int k = 0; k < 200; ++k) a.update(0.2 - 0.2 * k * dt, dt, true);
  EXPECT_GT(a.update(0.16, dt, true), 0.0);
  EXPECT_EQ(a.update(0.15, dt, false), 0.0);  // no distance: the history starts again
  EXPECT_EQ(a.rate, 0.0);
  EXPECT_EQ(a.filled, 0);
  // An obstacle coming into view (nothing within range, then 70 mm) is no approach: the rate
  // waits for a whole window of distances in range.
  ApproachRate view;
  view.window = 50;
  view.lead_s = 0.3;
  for (int k = 0; k < 100; ++k) EXPECT_EQ(view.update(0.2, dt, true), 0.0);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(view.update(0.07, dt, true), 0.0);
  EXPECT_EQ(view.rate, 0.0);
  ApproachRate off;  // lead_s = 0: the paper's law
  for (int k = 0; k < 500; ++k) EXPECT_EQ(off.update(0.3 - 0.3 * k * dt, dt, true), 0.0);
}

TEST(Repel, ALeadActsAsTheDistanceThatMuchNearer) {
  const Repulsion f;
  const Eigen::Vector3d S(0, 0, -0.1), u = Eigen::Vector3d(0.2, -0.3, -1).normalized();
  std::array<WitnessPair, 1> w;
  w[0].p_B_arm = {0.05, 0.1, -0.2};
  w[0].distance = 0.06;
  w[0].p_B_obstacle = w[0].p_B_arm - 0.06 * Eigen::Vector3d(1, 0.2, 0).normalized();
  w[0].part = ArmPart::kUpperArm;
  EXPECT_EQ(repel(f, w.data(), 1, u, S).repulsion, 0.0);
  EXPECT_NEAR(repel(f, w.data(), 1, u, S, 0.02).repulsion, f(0.04), 1e-9);
  // At most half of what is left to d_lim: 60 mm with a lead of 55 mm acts as 35 mm, not f_max.
  EXPECT_NEAR(repel(f, w.data(), 1, u, S, 0.055).repulsion, f(0.035), 1e-9);
  w[0].distance = 0.008;  // below d_lim: f_max, with or without a lead
  EXPECT_DOUBLE_EQ(repel(f, w.data(), 1, u, S, 0.02).repulsion, f.f_max());
  w[0].distance = 0.06;
  // The direction is the witness's own: Q scales with the force.
  const double q1 = repel(f, w.data(), 1, u, S, 0.02).Q, q2 = repel(f, w.data(), 1, u, S, 0.03).Q;
  EXPECT_NEAR(q1 / q2, f(0.04) / f(0.035), 1e-9);  // 30 mm capped at 25 mm
}

// (e) -------------------------------------------------------------------------------------------

TEST(PsiLimit, InsideTheRangeTheCommandPassesBeyondItPsiIsPulledBack) {
  const double limit = 1.3;
  EXPECT_EQ(hold_psi_limit(7.0, 1.29, 0.5, limit), 7.0);
  EXPECT_EQ(hold_psi_limit(7.0, -1.3, 0.5, limit), 7.0);
  // Beyond either end, whatever the command: towards the range.
  EXPECT_LT(hold_psi_limit(1e3, 1.35, 0.0, limit), 0.0);
  EXPECT_GT(hold_psi_limit(-1e3, -1.35, 0.0, limit), 0.0);
  EXPECT_NEAR(hold_psi_limit(1e3, 1.35, 0.0, limit), -400.0 * 0.05, 1e-12);
  // Moving outwards past the limit: it stops and settles back on the limit, critically damped.
  double psi = limit + 1e-6, psi_dot = 0.5;
  const double dt = 1e-4;
  double farthest = psi;
  for (int k = 0; k < 5000; ++k) {
    psi_dot += hold_psi_limit(1e3, psi, psi_dot, limit) * dt;  // the incoming command would push on
    psi += psi_dot * dt;
    farthest = std::max(farthest, psi);
  }
  EXPECT_NEAR(psi, limit, 1e-3);
  // Critically damped at 20 rad/s from 0.5 rad/s: peak overshoot v0 / (e wn) = 9.2 mrad.
  EXPECT_NEAR(farthest - limit, 0.5 / (std::exp(1.0) * 20.0), 5e-4);
}

// (f) -------------------------------------------------------------------------------------------

ModeMachine machine() {
  ModeMachine m;  // d_lim 10 mm, d_safe 50 mm, hysteresis 5 mm, ramp 30 ms, window 200 ms, ratio 0.05
  m.reset();
  return m;
}

TEST(ModeMachine, EntersEmergencyBelowDLimAndRampsTheGainsLinearly) {
  ModeMachine m = machine();
  const double dt = 1e-3;
  m.step(0.01, 1.0, 2.0, dt);  // at d_lim exactly: not below
  EXPECT_FALSE(m.emergency);
  EXPECT_EQ(m.gain_scale, 1.0);
  EXPECT_EQ(m.mode(Mode::kNormal), Mode::kAvoiding);
  for (int k = 1; k <= 40; ++k) {
    m.step(0.009, 1.0, 2.0, dt);
    ASSERT_TRUE(m.emergency);
    ASSERT_NEAR(m.gain_scale, std::max(0.0, 1.0 - k * dt / 0.03), 1e-12) << k;
  }
  EXPECT_EQ(m.gain_scale, 0.0);
  EXPECT_EQ(m.mode(Mode::kNormal), Mode::kEmergency);
  EXPECT_EQ(m.mode(Mode::kDegenerate), Mode::kEmergency);
}

TEST(ModeMachine, ResumesOnlyAboveTheHysteresisAndRampsBack) {
  ModeMachine m = machine();
  const double dt = 1e-3;
  for (int k = 0; k < 40; ++k) m.step(0.005, 1.0, 2.0, dt);
  for (double d : {0.011, 0.0149, 0.01499}) {  // above d_lim, below d_lim + hysteresis: still emergency
    m.step(d, 1.0, 2.0, dt);
    EXPECT_TRUE(m.emergency) << d;
  }
  EXPECT_EQ(m.gain_scale, 0.0);
  for (int k = 1; k <= 40; ++k) {
    m.step(0.0151, 1.0, 2.0, dt);
    ASSERT_FALSE(m.emergency);
    ASSERT_NEAR(m.gain_scale, std::min(1.0, k * dt / 0.03), 1e-12) << k;
  }
  EXPECT_EQ(m.mode(Mode::kNormal), Mode::kAvoiding);
  m.step(0.06, 0.0, 0.0, dt);
  EXPECT_EQ(m.mode(Mode::kNormal), Mode::kNormal);
}

// An emergency at a part self-motion cannot move keeps the task gains (the tool is held stiffly
// where the trajectory stops it); once a movable part is the one too close they ramp down.
TEST(ModeMachine, AnEmergencyAtAnUnmovablePartKeepsTheGains) {
  ModeMachine m = machine();
  const double dt = 1e-3;
  for (int k = 0; k < 40; ++k) {
    m.step(0.005, 0.0, 0.0, dt, /*yield=*/false);
    ASSERT_TRUE(m.emergency);
    ASSERT_EQ(m.gain_scale, 1.0) << k;
  }
  EXPECT_EQ(m.mode(Mode::kNormal), Mode::kEmergency);
  for (int k = 1; k <= 10; ++k) {
    m.step(0.005, 0.0, 0.0, dt, /*yield=*/true);
    ASSERT_NEAR(m.gain_scale, 1.0 - k * dt / 0.03, 1e-12) << k;
  }
  // Back to an unmovable part: the gains come back at the same rate.
  m.step(0.005, 0.0, 0.0, dt, /*yield=*/false);
  EXPECT_NEAR(m.gain_scale, 1.0 - 9 * dt / 0.03, 1e-12);
}

// The witnesses that decide it: only those closer than the distance, on the wrist, hand or tool.
TEST(UnmovableWithin, OnlyCloseWitnessesOnPartsSelfMotionCannotMove) {
  control::WitnessPair w[3]{};
  w[0].part = control::ArmPart::kForearm;
  w[0].distance = 0.002;
  w[1].part = control::ArmPart::kWrist;
  w[1].distance = 0.02;
  w[2].part = control::ArmPart::kUpperArm;
  w[2].distance = 0.001;
  EXPECT_FALSE(unmovable_within(w, 3, 0.01));
  EXPECT_TRUE(unmovable_within(w, 3, 0.03));
  w[1].distance = 0.009;
  EXPECT_TRUE(unmovable_within(w, 3, 0.01));
  EXPECT_FALSE(unmovable_within(w, 1, 0.01));
}

TEST(ModeMachine, FallbackAfterTheWindowOfCloseStuckAndNotReceding) {
  const double dt = 1e-3;
  ModeMachine m = machine();
  // Close (30 mm), |Q| = 1 % of what the forces could give, d slowly shrinking: stuck.
  for (int k = 1; k <= 198; ++k) {
    m.step(0.03 - 1e-6 * k, 0.01, 1.0, dt);
    ASSERT_EQ(m.mode(Mode::kNormal), Mode::kAvoiding) << k;
  }
  for (int k = 199; k <= 201; ++k) m.step(0.03 - 1e-6 * k, -0.01, 1.0, dt);
  EXPECT_TRUE(m.fallback_requested());
  EXPECT_EQ(m.mode(Mode::kNormal), Mode::kFallbackRequested);
  EXPECT_EQ(m.mode(Mode::kDegenerate), Mode::kDegenerate);  // degenerate says more
  // Receding by more than 10 um over the lowest distance resets the count.
  m.step(0.03 - 201e-6 + 2e-5, 0.01, 1.0, dt);
  EXPECT_FALSE(m.fallback_requested());
  EXPECT_EQ(m.stuck_s, 0.0);
}

TEST(ModeMachine, EachBrokenConditionRestartsTheFallbackWindow) {
  const double dt = 1e-3;
  struct Case {
    const char* name;
    double d, Q, Q_possible;
  } breaks[] = {{"far", 0.05, 0.01, 1.0}, {"leverage", 0.03, 0.05, 1.0}, {"no force", 0.03, 0.0, 0.0}};
  for (const auto& c : breaks) {
    ModeMachine m = machine();
    for (int k = 0; k < 150; ++k) m.step(0.03, 0.01, 1.0, dt);
    m.step(c.d, c.Q, c.Q_possible, dt);  // one cycle without the condition
    EXPECT_EQ(m.stuck_s, 0.0) << c.name;
    for (int k = 0; k < 150; ++k) m.step(0.03, 0.01, 1.0, dt);
    EXPECT_FALSE(m.fallback_requested()) << c.name;  // 150 + 150 cycles, but not in one window
    for (int k = 0; k < 60; ++k) m.step(0.03, 0.01, 1.0, dt);
    EXPECT_TRUE(m.fallback_requested()) << c.name;
  }
}

}  // namespace
}  // namespace selfmotion::plugins
