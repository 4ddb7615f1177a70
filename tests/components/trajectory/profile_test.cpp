// The trajectory math against independent oracles: the polynomial's boundary conditions and
// finite differences, closed-form task time against quadrature, published velocity and
// acceleration against finite differences of the published position (through holds and resumes),
// angular velocity against log(R(t-h)^T R(t+h)) / 2h, Hermite interpolation against a cubic it
// must reproduce exactly, configuration errors by name, and a step that never allocates; the
// looping task against the polynomial written out pass by pass.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "support/malloc_counter.h"
#include "cartesian_path.hpp"
#include "joint_path_spline.hpp"
#include "rest_to_rest.hpp"
#include "trajectory_generator.hpp"

namespace {

using namespace selfmotion::trajectory;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

// The polynomial as written in the paper, expanded, for an independent evaluation.
double s_ref(double u) { return 35 * std::pow(u, 4) - 84 * std::pow(u, 5) + 70 * std::pow(u, 6) - 20 * std::pow(u, 7); }

TEST(Septic, BoundaryConditionsExact) {
  const Septic a = septic(0.0), b = septic(1.0);
  EXPECT_NEAR(a.s, 0.0, 1e-12);
  EXPECT_NEAR(a.ds, 0.0, 1e-12);
  EXPECT_NEAR(a.dds, 0.0, 1e-12);
  EXPECT_NEAR(a.ddds, 0.0, 1e-12);
  EXPECT_NEAR(b.s, 1.0, 1e-12);
  EXPECT_NEAR(b.ds, 0.0, 1e-12);
  EXPECT_NEAR(b.dds, 0.0, 1e-12);
  EXPECT_NEAR(b.ddds, 0.0, 1e-12);
  // Clamped outside [0, 1].
  EXPECT_EQ(septic(-0.5).s, 0.0);
  EXPECT_EQ(septic(1.5).s, 1.0);
  EXPECT_EQ(septic(1.5).ds, 0.0);
}

TEST(Septic, MatchesExpandedPolynomialAndFiniteDifferences) {
  const double h = 1e-4;
  for (double u = 0.01; u < 1.0; u += 0.0137) {
    const Septic p = septic(u);
    EXPECT_NEAR(p.s, s_ref(u), 1e-13);
    EXPECT_NEAR(p.ds, (s_ref(u + h) - s_ref(u - h)) / (2 * h), 1e-6);
    EXPECT_NEAR(p.dds, (septic(u + h).ds - septic(u - h).ds) / (2 * h), 1e-5);
    EXPECT_NEAR(p.ddds, (septic(u + h).dds - septic(u - h).dds) / (2 * h), 1e-4);
    EXPECT_NEAR(p.s + septic(1 - u).s, 1.0, 1e-13);  // s(u) + s(1-u) = 1
  }
  EXPECT_NEAR(septic(0.5).ds, 140.0 / 64.0, 1e-13);  // peak rate 35/16
}

TEST(Septic, IntegralMatchesSimpsonQuadrature) {
  for (double u : {0.1, 0.37, 0.5, 0.81, 1.0}) {
    const int n = 2000;
    double sum = s_ref(0) + s_ref(u);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * s_ref(u * i / n);
    EXPECT_NEAR(septic_integral(u), sum * u / (3 * n), 1e-12) << u;
  }
  EXPECT_NEAR(septic_integral(1.0), 0.5, 1e-15);
}

TEST(TimeScaling, RateIsTheDerivativeOfTaskTimeThroughRamps) {
  // Time only moves forward: sample on a fine grid, changing the target as time passes.
  TimeScaling ts(0.4);
  ts.reset(0.0, 1.0);
  const std::vector<std::pair<double, double>> targets = {{1.0, 0.0}, {2.0, 1.0}, {2.2, 0.0}};
  const double h = 1e-5;
  std::vector<TimeScaling::State> st;
  std::size_t next = 0;
  for (int k = 0; k * h <= 3.5; ++k) {
    if (next < targets.size() && k * h >= targets[next].first - 1e-12) {
      ts.set_target(k * h, targets[next].second);
      ++next;
    }
    st.push_back(ts.at(k * h));
  }
  for (std::size_t k = 1; k + 1 < st.size(); ++k) {
    // sigma_dot restarts from zero at a reversal mid-ramp (2.2 s), by design: a kink in sigma.
    if (std::abs(k * h - 2.2) < 2 * h) continue;
    EXPECT_NEAR(st[k].sigma, (st[k + 1].T - st[k - 1].T) / (2 * h), 1e-9) << k * h;
    EXPECT_NEAR(st[k].sigma_dot, (st[k + 1].sigma - st[k - 1].sigma) / (2 * h), 1e-7) << k * h;
    EXPECT_GE(st[k].sigma, 0.0);
    EXPECT_LE(st[k].sigma, 1.0);
  }
  auto at = [&](double t) { return st[static_cast<std::size_t>(std::lround(t / h))]; };
  EXPECT_NEAR(at(1.0).T, 1.0, 1e-12);
  EXPECT_NEAR(at(1.7).T, 1.2, 1e-12);  // stopping from full rate adds half a ramp of task time
  EXPECT_EQ(at(1.9).T, at(1.7).T);
  EXPECT_EQ(at(1.9).sigma, 0.0);
  EXPECT_GT(at(2.2).sigma, 0.0);       // resumed, then reversed before reaching 1
  EXPECT_LT(at(2.2).sigma, 1.0);
  EXPECT_EQ(at(3.5).sigma, 0.0);
}

CartesianPath paper_path() {
  CartesianPath p;
  EXPECT_EQ(p.build({0.2, 0, -0.5, 0, 0, -0.5}, {6.0}, {0, 1, 0, 0}, 2.0), "");
  return p;
}

TEST(CartesianPath, PaperExperimentEndsAndMidpoint) {
  const CartesianPath path = paper_path();
  CartesianSample s;
  for (double T : {0.0, 1.0, 2.0}) {
    path.evaluate(T, 1, 0, s);
    EXPECT_NEAR((s.p_B - Vector3d(0.2, 0, -0.5)).norm(), 0, 1e-12);
    EXPECT_NEAR(s.v_B.norm(), 0, 1e-12);
    EXPECT_NEAR(s.a_B.norm(), 0, 1e-12);
    EXPECT_EQ(s.progress, 0.0);
  }
  for (double T : {8.0, 9.0}) {
    path.evaluate(T, 1, 0, s);
    EXPECT_NEAR((s.p_B - Vector3d(0, 0, -0.5)).norm(), 0, 1e-12);
    EXPECT_NEAR(s.v_B.norm(), 0, 1e-12);
    EXPECT_NEAR(s.a_B.norm(), 0, 1e-12);
    EXPECT_EQ(s.progress, 1.0);
  }
  // Jerk at the ends: finite difference of the acceleration just inside them.
  const double h = 1e-8;
  CartesianSample a0, a1;
  path.evaluate(2.0, 1, 0, a0);
  path.evaluate(2.0 + h, 1, 0, a1);
  EXPECT_NEAR((a1.a_B - a0.a_B).norm() / h, 0, 1e-8);
  path.evaluate(8.0 - h, 1, 0, a0);
  path.evaluate(8.0, 1, 0, a1);
  EXPECT_NEAR((a1.a_B - a0.a_B).norm() / h, 0, 1e-8);
  path.evaluate(5.0, 1, 0, s);
  EXPECT_NEAR((s.p_B - Vector3d(0.1, 0, -0.5)).norm(), 0, 1e-12);
  EXPECT_NEAR(s.v_B.x(), -0.2 * (35.0 / 16.0) / 6.0, 1e-12);  // peak speed of the septic
  EXPECT_NEAR(s.a_B.norm(), 0, 1e-12);
  // Tool z along -z of the base.
  EXPECT_NEAR((s.quat_B * Vector3d::UnitZ() - Vector3d(0, 0, -1)).norm(), 0, 1e-12);
  EXPECT_NEAR(s.w_B.norm(), 0, 1e-15);
}

TEST(CartesianPath, ConfigurationErrorsNameTheParameter) {
  CartesianPath p;
  EXPECT_NE(p.build({0, 0, 0, 1, 1, 1, 2}, {1}, {1, 0, 0, 0}, 0).find("waypoints: expected x,y,z triples"),
            std::string::npos);
  EXPECT_NE(p.build({0, 0, 0}, {}, {1, 0, 0, 0}, 0).find("waypoints: expected at least 2 points"), std::string::npos);
  const std::string d = p.build({0, 0, 0, 1, 1, 1, 2, 2, 2}, {1}, {1, 0, 0, 0}, 0);
  EXPECT_NE(d.find("durations: expected one duration per segment (2 for 3 waypoints), got 1 value"),
            std::string::npos)
      << d;
  EXPECT_NE(p.build({0, 0, 0, 1, 1, 1}, {0.0}, {1, 0, 0, 0}, 0).find("durations: expected every duration > 0"),
            std::string::npos);
  EXPECT_NE(p.build({0, 0, 0, 1, 1, 1}, {1}, {1, 0, 0}, 0).find("orientation_wxyz: expected 4 values"),
            std::string::npos);
  EXPECT_NE(p.build({0, 0, 0, 1, 1, 1}, {1}, {0.5, 0, 0, 0}, 0).find("orientation_wxyz: expected a unit quaternion"),
            std::string::npos);
  EXPECT_NE(p.build({0, 0, 0, 1, 1, 1}, {1}, {1, 0, 0, 0}, -1).find("start_hold_s"), std::string::npos);
  TrajectoryGenerator g;
  EXPECT_NE(g.configure({{0, 0, 0, 1, 1, 1}, {1}, {1, 0, 0, 0}, 0, 0.0}).find("hold_ramp_s"), std::string::npos);
}

// A 1 kHz run of the generator: hold at 3.5 s, resume at 5.0 s (the paper's path, 0.5 s ramps).
struct Samples {
  std::vector<double> t;
  std::vector<CartesianSample> s;
  std::vector<Phase> phase;
};

Samples run_generator(TrajectoryGenerator& g, double dt, double t_end, const std::vector<std::pair<double, bool>>& holds) {
  Samples r;
  g.start(0.0);
  std::size_t next = 0;
  for (int k = 0; k * dt <= t_end + 1e-12; ++k) {
    const double t = k * dt;
    while (next < holds.size() && holds[next].first <= t + 1e-12) g.set_hold(kHoldRequest, holds[next++].second, t);
    CartesianSample s;
    Phase ph;
    g.update(t, s, ph);
    r.t.push_back(t);
    r.s.push_back(s);
    r.phase.push_back(ph);
  }
  return r;
}

// The largest error of the sampled velocity and acceleration against central differences of the
// sampled position and velocity (step h), over the interior samples.
std::pair<double, double> finite_difference_errors(const Samples& r, double h) {
  double max_v_err = 0, max_a_err = 0;
  for (std::size_t k = 1; k + 1 < r.t.size(); ++k) {
    const Vector3d v_fd = (r.s[k + 1].p_B - r.s[k - 1].p_B) / (2 * h);
    const Vector3d a_fd = (r.s[k + 1].v_B - r.s[k - 1].v_B) / (2 * h);
    max_v_err = std::max(max_v_err, (v_fd - r.s[k].v_B).norm());
    max_a_err = std::max(max_a_err, (a_fd - r.s[k].a_B).norm());
  }
  return {max_v_err, max_a_err};
}

TrajectoryConfig paper_config() { return {{0.2, 0, -0.5, 0, 0, -0.5}, {6.0}, {0, 1, 0, 0}, 2.0, 0.5}; }

TEST(TrajectoryGenerator, VelocityAndAccelerationAreDerivativesOfPositionThroughHoldAndResume) {
  TrajectoryGenerator g;
  ASSERT_EQ(g.configure(paper_config()), "");
  const double h = 1e-4;
  const Samples r = run_generator(g, h, 12.0, {{3.5, true}, {5.0, false}});
  const auto [max_v_err, max_a_err] = finite_difference_errors(r, h);
  // Central differences err by h^2/6 times the next derivative. While ramping, jerk is dominated
  // by p' sigma_ddot (0.073 x 30 = 2.2 m/s^3) and snap by p' sigma_dddot (~28 m/s^4):
  // 4e-9 m/s and 5e-8 m/s^2 at h = 0.1 ms.
  EXPECT_LT(max_v_err, 1e-8);
  EXPECT_LT(max_a_err, 1e-7);
  // The hold really stopped the reference, then it reached the goal and stayed.
  const std::size_t k_held = static_cast<std::size_t>(4.5 / h);  // index of t = 4.5 s
  EXPECT_EQ(r.phase[k_held], Phase::kHolding);
  EXPECT_NEAR(r.s[k_held].v_B.norm(), 0.0, 1e-15);
  EXPECT_NEAR((r.s[k_held].p_B - r.s[k_held - 4000].p_B).norm(), 0.0, 1e-15);
  EXPECT_EQ(r.phase[static_cast<std::size_t>(3.0 / h)], Phase::kMoving);
  EXPECT_EQ(r.phase[static_cast<std::size_t>(1.0 / h)], Phase::kHolding);  // start hold
  EXPECT_EQ(r.phase.back(), Phase::kDone);
  EXPECT_NEAR((r.s.back().p_B - Vector3d(0, 0, -0.5)).norm(), 0, 1e-12);
  // From 3.5 s to 5.5 s (ramp down, stand, ramp up) task time advances 2 x 0.25 s: 1.5 s lost.
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    if (r.phase[k] == Phase::kDone) {
      EXPECT_NEAR(r.t[k], 9.5, 2 * h);
      break;
    }
  }
}

TEST(TrajectoryGenerator, HoldAndResumeAreContinuousEvenWhenReversedMidRamp) {
  TrajectoryGenerator g;
  ASSERT_EQ(g.configure(paper_config()), "");
  const double h = 1e-3;
  // Hold at the peak speed, resume half-way through the hold ramp, hold again, resume.
  const Samples r = run_generator(g, h, 12.0, {{5.0, true}, {5.25, false}, {5.6, true}, {6.5, false}});
  // Peak speed 0.073 m/s, largest acceleration ~0.05 m/s^2 (the path) plus p' sigma_dot
  // (0.073 * 2.19 / 0.5 = 0.32 m/s^2) while ramping: per 1 ms sample the velocity changes by at
  // most ~0.4 mm/s, also across a reversal, where only sigma_dot (and so a) restarts.
  double max_dp = 0, max_dv = 0;
  for (std::size_t k = 1; k < r.t.size(); ++k) {
    max_dp = std::max(max_dp, (r.s[k].p_B - r.s[k - 1].p_B).norm());
    max_dv = std::max(max_dv, (r.s[k].v_B - r.s[k - 1].v_B).norm());
  }
  const double v_peak = 0.2 * (35.0 / 16.0) / 6.0;
  EXPECT_LE(max_dp, v_peak * h * (1 + 1e-9));
  EXPECT_LT(max_dv, 0.4e-3);
  EXPECT_GT(max_dv, 0.0);
  EXPECT_NEAR((r.s.back().p_B - Vector3d(0, 0, -0.5)).norm(), 0, 1e-12);
}

Vector3d log_so3(const Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

TEST(TrajectoryGenerator, AngularVelocityAndAccelerationMatchTheRotation) {
  // Three waypoints with three orientations: 180 deg about x, then 60 deg more about a tilted
  // axis, then 100 deg about z; a hold during the second segment.
  const Quaterniond q0(0, 1, 0, 0);
  const Quaterniond q1 = q0 * Quaterniond(Eigen::AngleAxisd(M_PI / 3, Vector3d(1, 2, 3).normalized()));
  const Quaterniond q2 = q1 * Quaterniond(Eigen::AngleAxisd(1.745, Vector3d::UnitZ()));
  TrajectoryConfig c{{0.2, 0, -0.5, 0, 0, -0.5, 0, 0.1, -0.4},
                     {2.0, 1.5},
                     {q0.w(), q0.x(), q0.y(), q0.z(), q1.w(), q1.x(), q1.y(), q1.z(), -q2.w(), -q2.x(), -q2.y(), -q2.z()},
                     0.5,
                     0.3};
  TrajectoryGenerator g;
  ASSERT_EQ(g.configure(c), "");
  const double h = 1e-4;
  const Samples r = run_generator(g, h, 5.0, {{2.9, true}, {3.3, false}});
  double max_w_err = 0, max_alpha_err = 0, max_w = 0;
  for (std::size_t k = 1; k + 1 < r.t.size(); ++k) {
    const Matrix3d Ra = r.s[k - 1].quat_B.toRotationMatrix(), Rb = r.s[k + 1].quat_B.toRotationMatrix();
    const Vector3d w_body = log_so3(Ra.transpose() * Rb);
    // Body-frame increment over [t-h, t+h], expressed in B at t.
    const Vector3d w_fd = r.s[k].quat_B * (w_body / (2 * h));
    const Vector3d alpha_fd = (r.s[k + 1].w_B - r.s[k - 1].w_B) / (2 * h);
    max_w_err = std::max(max_w_err, (w_fd - r.s[k].w_B).norm());
    max_alpha_err = std::max(max_alpha_err, (alpha_fd - r.s[k].alpha_B).norm());
    max_w = std::max(max_w, r.s[k].w_B.norm());
    EXPECT_NEAR(r.s[k].quat_B.norm(), 1.0, 1e-12);
    EXPECT_GT(r.s[k].quat_B.dot(r.s[k - 1].quat_B), 0.99);  // no sign flip
  }
  EXPECT_GT(max_w, 1.0);
  // h^2/6 times the angular jerk (theta' sigma_ddot = 2.5 x 83 rad/s^3 in the 0.3 s ramp) and snap.
  EXPECT_LT(max_w_err, 1e-6);
  EXPECT_LT(max_alpha_err, 2e-5);
  // Each waypoint's orientation is reached (up to the quaternion's sign).
  CartesianSample s;
  g.path().evaluate(2.5, 1, 0, s);
  EXPECT_NEAR(std::abs(s.quat_B.dot(q1)), 1.0, 1e-12);
  g.path().evaluate(4.0, 1, 0, s);
  EXPECT_NEAR(std::abs(s.quat_B.dot(q2)), 1.0, 1e-12);
  EXPECT_NEAR((s.p_B - Vector3d(0, 0.1, -0.4)).norm(), 0, 1e-12);
}

// Waypoints sampled from a cubic: Hermite interpolation must reproduce the cubic everywhere.
JointVector cubic(double t, int d) {
  JointVector c0, c1, c2, c3;
  c0 << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7;
  c1 << 1.0, 0.5, -0.5, 0.2, 0.0, -1.0, 0.3;
  c2 << -0.3, 0.2, 0.1, -0.1, 0.4, 0.0, -0.2;
  c3 << 0.05, -0.1, 0.02, 0.07, -0.03, 0.01, 0.0;
  if (d == 0) return c0 + c1 * t + c2 * t * t + c3 * t * t * t;
  if (d == 1) return c1 + 2 * c2 * t + 3 * c3 * t * t;
  return 2 * c2 + 6 * c3 * t;
}

TEST(JointPathSpline, ReproducesACubicAndPassesThroughEveryWaypoint) {
  const std::vector<double> times = {0.0, 0.3, 0.35, 1.0, 2.2};
  JointPathSpline spline;
  ASSERT_EQ(spline.load(static_cast<std::uint32_t>(times.size()),
                        [&](std::uint32_t i, JointWaypoint& w) {
                          w.time_from_start = times[i];
                          w.q = cubic(times[i], 0);
                          w.q_dot = cubic(times[i], 1);
                        }),
            PathError::kOk);
  JointSample s;
  for (double t : times) {
    spline.evaluate(t, s);
    if (t < times.back()) {
      EXPECT_NEAR((s.q - cubic(t, 0)).norm(), 0, 1e-12) << t;
      EXPECT_NEAR((s.q_dot - cubic(t, 1)).norm(), 0, 1e-12) << t;
    }
  }
  for (double t = 0.0; t < 2.2; t += 0.0173) {
    spline.evaluate(t, s);
    EXPECT_NEAR((s.q - cubic(t, 0)).norm(), 0, 1e-12) << t;
    EXPECT_NEAR((s.q_dot - cubic(t, 1)).norm(), 0, 1e-11) << t;
    EXPECT_NEAR((s.q_ddot - cubic(t, 2)).norm(), 0, 1e-9) << t;
    EXPECT_FALSE(s.done);
  }
  spline.evaluate(2.5, s);
  EXPECT_TRUE(s.done);
  EXPECT_NEAR((s.q - cubic(2.2, 0)).norm(), 0, 1e-12);
  EXPECT_EQ(s.q_dot.norm(), 0.0);
}

TEST(JointPathSpline, ArbitraryWaypointsAreInterpolatedExactlyAndC1) {
  // Random-looking waypoints (not from one polynomial): exact at the knots, q_dot continuous.
  JointPathSpline spline;
  const int n = 6;
  auto wp = [](std::uint32_t i, JointWaypoint& w) {
    w.time_from_start = 0.2 + 0.4 * i + 0.05 * (i % 2);
    for (int j = 0; j < 7; ++j) {
      w.q[j] = std::sin(1.3 * i + j);
      w.q_dot[j] = i == 0 || i == n - 1 ? 0.0 : std::cos(0.7 * i - j);
    }
  };
  ASSERT_EQ(spline.load(n, wp), PathError::kOk);
  JointSample s, before, after;
  for (std::uint32_t i = 0; i < n; ++i) {
    JointWaypoint w;
    wp(i, w);
    spline.evaluate(w.time_from_start, s);
    EXPECT_NEAR((s.q - w.q).norm(), 0, 1e-12) << i;
    if (i + 1 < n) {
      EXPECT_NEAR((s.q_dot - w.q_dot).norm(), 0, 1e-12) << i;
    }
    if (i > 0 && i + 1 < n) {
      spline.evaluate(w.time_from_start - 1e-9, before);
      spline.evaluate(w.time_from_start + 1e-9, after);
      EXPECT_NEAR((after.q_dot - before.q_dot).norm(), 0, 1e-6) << i;
    }
  }
  spline.evaluate(0.0, s);  // before the first waypoint's time: waits there
  EXPECT_NEAR((s.q - spline.waypoint(0).q).norm(), 0, 0);
}

TEST(JointPathSpline, RefusesBadPathsAndKeepsThePreviousOne) {
  JointPathSpline spline;
  auto good = [](std::uint32_t i, JointWaypoint& w) { w.time_from_start = i; w.q.setConstant(i); };
  ASSERT_EQ(spline.load(3, good), PathError::kOk);
  EXPECT_EQ(spline.load(1, good), PathError::kTooFew);
  EXPECT_EQ(spline.load(kMaxPathWaypoints + 1, good), PathError::kTooMany);
  EXPECT_EQ(spline.load(3, [](std::uint32_t i, JointWaypoint& w) { w.time_from_start = i == 2 ? 0.5 : i; }),
            PathError::kNotIncreasing);
  EXPECT_EQ(spline.load(2, [](std::uint32_t i, JointWaypoint& w) { w.time_from_start = i - 1.0; }),
            PathError::kNegativeTime);
  EXPECT_EQ(spline.load(2, [](std::uint32_t i, JointWaypoint& w) { w.time_from_start = i; w.q[3] = NAN; }),
            PathError::kNotFinite);
  EXPECT_EQ(spline.size(), 3u);
  EXPECT_EQ(spline.end_time(), 2.0);
}

TEST(TrajectoryGenerator, JointPathHoldsTheTaskAndResumesItWhenDone) {
  TrajectoryGenerator g;
  ASSERT_EQ(g.configure(paper_config()), "");
  g.start(0.0);
  CartesianSample s;
  Phase ph;
  g.update(3.0, s, ph);
  ASSERT_EQ(g.start_joint_path(3.0, 2,
                               [](std::uint32_t i, JointWaypoint& w) {
                                 w.time_from_start = 1.0 * i;
                                 w.q.setConstant(0.5 * i);
                               }),
            PathError::kOk);
  g.update(3.5, s, ph);
  EXPECT_EQ(ph, Phase::kHolding);
  JointSample j;
  ASSERT_TRUE(g.joint_reference(3.5, j));
  EXPECT_FALSE(j.done);
  EXPECT_NEAR(j.q[0], 0.25, 1e-12);  // Hermite with zero end velocities: symmetric at mid-time
  g.update(4.0, s, ph);
  EXPECT_FALSE(g.joint_path_active());
  EXPECT_TRUE(g.joint_reference(4.0, j));
  EXPECT_TRUE(j.done);
  EXPECT_NEAR(j.q[6], 0.5, 1e-15);
  g.update(5.0, s, ph);  // resume ramp over: moving again
  EXPECT_EQ(ph, Phase::kMoving);
  EXPECT_NEAR(g.scaling(5.0).sigma, 1.0, 1e-15);
}

TEST(TrajectoryGenerator, UpdateAndJointReferenceNeverAllocate) {
  TrajectoryGenerator g;
  TrajectoryConfig c = paper_config();
  c.waypoints = {0.2, 0, -0.5, 0, 0, -0.5, 0, 0.1, -0.4};
  c.durations = {3.0, 3.0};
  c.orientation_wxyz = {0, 1, 0, 0, 0, 0, 1, 0, 0.5, 0.5, 0.5, 0.5};
  ASSERT_EQ(g.configure(c), "");
  CartesianSample s;
  JointSample j;
  Phase ph;
  malloc_counter_start();
  g.start(0.0);
  for (int k = 0; k < 15000; ++k) {
    const double t = k * 1e-3;
    if (k == 3000) g.set_hold(kHoldStatus, true, t);
    if (k == 4000) g.set_hold(kHoldStatus, false, t);
    if (k == 5000) {
      (void)g.start_joint_path(t, 3, [](std::uint32_t i, JointWaypoint& w) { w.time_from_start = 0.5 * i; });
    }
    g.update(t, s, ph);
    (void)g.joint_reference(t, j);
  }
  EXPECT_EQ(malloc_counter_stop(), 0);
  EXPECT_EQ(ph, Phase::kDone);
}

// The paper's task looping: hold 2 s, forth 6 s, rest 1 s, back 6 s, rest 1 s, again (14 s a loop).
TrajectoryConfig loop_config() {
  TrajectoryConfig c = paper_config();
  c.loop = true;
  c.loop_hold_s = 1.0;
  return c;
}

// The oracle: x of the tool point at time t, written out pass by pass from the paper's polynomial.
double loop_x_ref(double t, bool& moving) {
  moving = false;
  if (t < 2.0) return 0.2;
  const double in = t - 2.0 - 14.0 * std::floor((t - 2.0) / 14.0);
  if (in < 6.0) {
    moving = true;
    return 0.2 - 0.2 * s_ref(in / 6.0);
  }
  if (in < 7.0) return 0.0;
  if (in < 13.0) {
    moving = true;
    return 0.2 * s_ref((in - 7.0) / 6.0);
  }
  return 0.2;
}

TEST(TrajectoryGenerator, LoopRunsBackAndForthForeverRestToRest) {
  TrajectoryGenerator g;
  ASSERT_EQ(g.configure(loop_config()), "");
  const double h = 1e-3, t_end = 2.0 + 3 * 14.0 + 5.0;
  const Samples r = run_generator(g, h, t_end, {});
  double max_p_err = 0;
  int wraps = 0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    bool moving = false;
    const double x = loop_x_ref(r.t[k], moving);
    max_p_err = std::max(max_p_err, (r.s[k].p_B - Vector3d(x, 0, -0.5)).norm());
    // Moving strictly inside a pass, holding at its rests; never done.
    const double in = std::fmod(r.t[k] - 2.0 + 14.0, 14.0);
    const bool edge = std::abs(in) < 2 * h || std::abs(in - 6) < 2 * h || std::abs(in - 7) < 2 * h ||
                      std::abs(in - 13) < 2 * h || std::abs(in - 14) < 2 * h;
    if (!edge) {
      EXPECT_EQ(r.phase[k], moving ? Phase::kMoving : Phase::kHolding) << "t = " << r.t[k];
    }
    EXPECT_NE(r.phase[k], Phase::kDone);
    EXPECT_NEAR(r.s[k].quat_B.angularDistance(Quaterniond(0, 1, 0, 0)), 0.0, 1e-12);
    if (k > 0 && r.s[k].progress < r.s[k - 1].progress - 0.5) ++wraps;
  }
  EXPECT_LT(max_p_err, 1e-12);
  const auto [max_v_err, max_a_err] = finite_difference_errors(r, h);
  // Central differences at h = 1 ms: jerk of the 6 s pass is below 0.05 m/s^3, snap below 0.1
  // m/s^4, so both errors stay under 1e-7; a turnaround or a wrap that jumped would show as
  // a velocity or acceleration step of order 0.1.
  EXPECT_LT(max_v_err, 1e-7);
  EXPECT_LT(max_a_err, 1e-7);
  EXPECT_EQ(wraps, 3);
  EXPECT_EQ(g.loops(1.0), 0u);
  EXPECT_EQ(g.loops(2.0 + 14.0 - 0.01), 0u);
  EXPECT_EQ(g.loops(2.0 + 14.0 + 0.01), 1u);
  EXPECT_EQ(g.loops(t_end), 3u);
  // Progress is the fraction of the current loop: half way at the back pass's start.
  CartesianSample s;
  Phase ph;
  g.update(2.0 + 14.0 + 7.0, s, ph);
  EXPECT_NEAR(s.progress, 0.5, 1e-9);
}

TEST(TrajectoryGenerator, LoopThroughThreeWaypointsRetracesTheOrientationsAndHolds) {
  TrajectoryGenerator g;
  TrajectoryConfig c = paper_config();
  c.waypoints = {0.2, 0, -0.5, 0, 0, -0.5, 0, 0.1, -0.4};
  c.durations = {3.0, 2.0};
  c.orientation_wxyz = {0, 1, 0, 0, 0, 0, 1, 0, 0.5, 0.5, 0.5, 0.5};
  c.loop = true;
  c.loop_hold_s = 0.0;  // turn straight round: forth 5 s, back 5 s
  ASSERT_EQ(g.configure(c), "");
  g.start(0.0);
  CartesianSample f, b;
  Phase ph;
  // The back pass at time u is the forth pass at its mirror time, pose and speed (reversed).
  for (double u = 0.0; u <= 5.0; u += 0.25) {
    g.update(2.0 + 10.0 + u, f, ph);
    g.update(2.0 + 10.0 + 10.0 - u, b, ph);
    EXPECT_LT((f.p_B - b.p_B).norm(), 1e-12) << u;
    EXPECT_LT(f.quat_B.angularDistance(b.quat_B), 1e-9) << u;
    EXPECT_LT((f.v_B + b.v_B).norm(), 1e-12) << u;
    EXPECT_LT((f.w_B + b.w_B).norm(), 1e-9) << u;
  }
  g.update(2.0 + 10.0 + 5.0, f, ph);
  EXPECT_LT((f.p_B - Vector3d(0, 0.1, -0.4)).norm(), 1e-12);
  EXPECT_LT(f.quat_B.angularDistance(Quaterniond(0.5, 0.5, 0.5, 0.5)), 1e-9);
  // A hold during a loop is time scaling as ever: the reference stops, then goes on.
  g.set_hold(kHoldRequest, true, 30.0);
  g.update(31.0, f, ph);
  g.update(32.0, b, ph);
  EXPECT_EQ(ph, Phase::kHolding);
  EXPECT_LT((f.p_B - b.p_B).norm(), 1e-15);
  EXPECT_LT(b.v_B.norm(), 1e-15);
  g.set_hold(kHoldRequest, false, 32.0);
  g.update(33.0, b, ph);
  EXPECT_EQ(ph, Phase::kMoving);
}

TEST(TrajectoryGenerator, LoopConfigurationErrorsNameTheParameter) {
  TrajectoryGenerator g;
  TrajectoryConfig c = loop_config();
  c.path_finishes_task = true;
  EXPECT_NE(g.configure(c).find("loop: expected joint_path_end: resume"), std::string::npos);
  c = loop_config();
  c.loop_hold_s = -1.0;
  EXPECT_NE(g.configure(c).find("loop_hold_s: expected a time >= 0 s"), std::string::npos);
  c = loop_config();
  c.durations = {1.0, 2.0};
  EXPECT_NE(g.configure(c).find("durations: expected one duration per segment"), std::string::npos);
  c = loop_config();
  c.loop_hold_s = -1.0;
  c.loop = false;  // ignored without loop
  EXPECT_EQ(g.configure(c), "");
}

TEST(TrajectoryGenerator, LoopNeverAllocates) {
  TrajectoryGenerator g;
  ASSERT_EQ(g.configure(loop_config()), "");
  CartesianSample s;
  Phase ph;
  std::uint64_t loops = 0;
  malloc_counter_start();
  g.start(0.0);
  for (int k = 0; k < 60000; ++k) {
    g.update(k * 1e-3, s, ph);
    loops += g.loops(k * 1e-3);
  }
  EXPECT_EQ(malloc_counter_stop(), 0);
  EXPECT_GT(loops, 0u);
}

}  // namespace
