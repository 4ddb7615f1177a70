// The trajectory's pre-flight (task_check) against independent oracles: the T-independent peaks
// against a time-domain following of the published reference (the CartesianPath the component
// publishes, a pseudo-inverse of our own, finite differences of q in time); the shortest duration
// by running the check at it (passes) and just below it (refused); the refusals' messages.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <Eigen/QR>

#include "cartesian_path.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "task_check.hpp"

namespace {

using namespace selfmotion;
using namespace selfmotion::trajectory;

const std::string kUrdf = std::string(SELFMOTION_SOURCE_DIR) + "/configs/robots/hit_arm.urdf";
const std::vector<double> kDown = {0.0, 1.0, 0.0, 0.0};

arm::Vector7 experiment_q0() {
  const double deg[7] = {100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3};
  arm::Vector7 q;
  for (int i = 0; i < 7; ++i) q[i] = deg[i] * M_PI / 180.0;
  return q;
}

std::shared_ptr<const arm::ArmModel> model() {
  return std::make_shared<const arm::ArmModel>(arm::ArmModel::from_urdf_file(kUrdf));
}

CartesianPath path(const std::vector<double>& waypoints, const std::vector<double>& durations,
                   const std::vector<double>& orientations = kDown) {
  CartesianPath p;
  const std::string e = p.build(waypoints, durations, orientations, 0.0);
  EXPECT_EQ(e, "");
  return p;
}

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

TEST(TaskCheck, ThePapersTaskPassesFromTheExperimentsStart) {
  TaskCheck c(model());
  const CartesianPath p = path({0.2, 0.0, -0.5, 0.0, 0.0, -0.5}, {6.0});
  EXPECT_EQ(c.check_reach(p, 1), "");
  EXPECT_EQ(c.check_start(p, experiment_q0(), 0.01, 5 * M_PI / 180), "");
  EXPECT_EQ(c.check_feasibility(p, 1, experiment_q0(), 0.9, arm::Vector7::Constant(10.0)), "");
}

// Follows the published reference in time from q0 with resolved rates q_dot = J# [v; w]
// (J# = W^(1/2) (J W^(1/2))^+, W the squared velocity limits, by Eigen's complete orthogonal
// decomposition), midpoint steps of dt; peak joint velocity and acceleration by finite
// differences of q in time.
void follow_in_time(const arm::ArmModel& m, const CartesianPath& p, const arm::Vector7& q0, double dt,
                    arm::Vector7& v_peak, arm::Vector7& a_peak) {
  arm::ArmData d(m);
  arm::Vector7 sqrt_w;
  for (int i = 0; i < 7; ++i) sqrt_w[i] = m.joints()[static_cast<std::size_t>(i)].velocity;
  auto qdot = [&](const arm::Vector7& q, double t) {
    CartesianSample s;
    p.evaluate(t, 1.0, 0.0, s);
    arm::Vector6 x;
    x << s.v_B, s.w_B;
    arm::forward_kinematics(m, d, q);
    arm::tip_jacobian(m, d);
    const Eigen::Matrix<double, 6, 7> Js = d.J_BT * sqrt_w.asDiagonal();
    return arm::Vector7(sqrt_w.asDiagonal() * Js.completeOrthogonalDecomposition().solve(x));
  };
  const int n = static_cast<int>(std::round(p.end_time() / dt));
  std::vector<arm::Vector7> q(static_cast<std::size_t>(n) + 1);
  q[0] = q0;
  for (int k = 0; k < n; ++k) {
    const arm::Vector7 k1 = qdot(q[k], k * dt);
    q[k + 1] = q[k] + dt * qdot(q[k] + 0.5 * dt * k1, (k + 0.5) * dt);
  }
  v_peak.setZero();
  a_peak.setZero();
  for (int k = 1; k < n; ++k) {
    v_peak = v_peak.cwiseMax(((q[k + 1] - q[k - 1]) / (2 * dt)).cwiseAbs());
    a_peak = a_peak.cwiseMax(((q[k + 1] - 2 * q[k] + q[k - 1]) / (dt * dt)).cwiseAbs());
  }
}

TEST(TaskCheck, PeaksScaleAsOneOverTAndTSquaredAgainstATimeDomainFollowing) {
  TaskCheck c(model());
  // A move with a turn of the tool as well, at two durations.
  const std::vector<double> w = {0.2, 0.0, -0.5, 0.05, 0.08, -0.45};
  const std::vector<double> o = {0.0, 1.0, 0.0, 0.0, 0.0, 0.9659258, 0.2588190, 0.0};
  for (double T : {1.0, 2.5}) {
    const CartesianPath p = path(w, {T}, o);
    const SegmentPeaks pk = c.peaks(p.segments()[0], experiment_q0());
    ASSERT_TRUE(pk.finite);
    arm::Vector7 v, a;
    follow_in_time(c.model(), p, experiment_q0(), 2e-4, v, a);
    for (int j = 0; j < 7; ++j) {
      EXPECT_NEAR(pk.q_u[j] / T, v[j], 2e-3 * v.maxCoeff() + 1e-6) << "T " << T << " joint " << j + 1;
      EXPECT_NEAR(pk.q_uu[j] / (T * T), a[j], 5e-3 * a.maxCoeff() + 1e-5) << "T " << T << " joint " << j + 1;
    }
  }
}

TEST(TaskCheck, TheShortestDurationPassesAndJustBelowItIsRefused) {
  TaskCheck c(model());
  const arm::Vector7 a_max = arm::Vector7::Constant(10.0);
  for (double margin : {0.9, 0.5}) {
    // Two segments: the second starts where the first left the arm.
    const std::vector<double> w = {0.2, 0.0, -0.5, 0.0, 0.0, -0.5, 0.0, 0.1, -0.45};
    CartesianPath probe = path(w, {3.0, 3.0});
    const SegmentPeaks p0 = c.peaks(probe.segments()[0], experiment_q0());
    int j0 = -1;
    const double t0 = c.shortest_duration(p0, margin, a_max, &j0);
    const SegmentPeaks p1 = c.peaks(probe.segments()[1], p0.q_end);
    int j1 = -1;
    const double t1 = c.shortest_duration(p1, margin, a_max, &j1);
    ASSERT_GT(t0, 0.05);
    ASSERT_GT(t1, 0.05);
    // T_min by the rule: velocity scales 1/T, acceleration 1/T^2.
    double expect0 = 0;
    for (int j = 0; j < 7; ++j) {
      expect0 = std::max({expect0, p0.q_u[j] / (margin * c.velocity_limits()[j]), std::sqrt(p0.q_uu[j] / (margin * 10.0))});
    }
    EXPECT_DOUBLE_EQ(t0, expect0);

    EXPECT_EQ(c.check_feasibility(path(w, {t0 * (1 + 1e-9), t1 * (1 + 1e-9)}), 2, experiment_q0(), margin, a_max), "");
    const std::string e0 = c.check_feasibility(path(w, {t0 * (1 - 1e-4), t1 * 2}), 2, experiment_q0(), margin, a_max);
    EXPECT_EQ(e0.rfind("segment 0 (waypoint 0 -> 1, ", 0), 0u) << e0;
    EXPECT_NE(e0.find("is too fast for joint " + std::to_string(j0 + 1) + ":"), std::string::npos) << e0;
    char tail[64];
    std::snprintf(tail, sizeof tail, "the shortest duration that would do is %.4g s", t0);
    EXPECT_NE(e0.find(tail), std::string::npos) << e0;
    const std::string e1 = c.check_feasibility(path(w, {t0 * 2, t1 * (1 - 1e-4)}), 2, experiment_q0(), margin, a_max);
    // The second segment starts from where a slower first one ends: the same joint path (the
    // motion is a path in s, whatever the timing), so the same T_min.
    EXPECT_EQ(e1.rfind("segment 1 (waypoint 1 -> 2, ", 0), 0u) << e1;
    std::snprintf(tail, sizeof tail, "the shortest duration that would do is %.4g s", t1);
    EXPECT_NE(e1.find(tail), std::string::npos) << e1;
  }
}

TEST(TaskCheck, AMillisecondForTwentyCentimetresIsRefusedWithTheDurationThatWouldDo) {
  TaskCheck c(model());
  const std::string e =
      c.check_feasibility(path({0.2, 0.0, -0.5, 0.0, 0.0, -0.5}, {0.001}), 1, experiment_q0(), 0.9, arm::Vector7::Constant(10.0));
  std::printf("refusal: %s\n", e.c_str());
  EXPECT_EQ(e.rfind("segment 0 (waypoint 0 -> 1, 0.001 s) is too fast for joint ", 0), 0u) << e;
  EXPECT_NE(e.find("the shortest duration that would do is"), std::string::npos);
}

TEST(TaskCheck, AWaypointOutOfReachIsNamedWithHowFarItIsOut) {
  TaskCheck c(model());
  const std::string e = c.check_reach(path({0.2, 0.0, -0.5, 2.0, 0.0, -0.5}, {6.0}), 1);
  std::printf("refusal: %s\n", e.c_str());
  EXPECT_EQ(first_line(e).rfind("waypoint 1 at (2.000, 0.000, -0.500) m with orientation (w x y z) (0, 1, 0, 0) is out "
                                "of reach: its wrist centre ",
                                0),
            0u)
      << e;
  // The wrist is 0.115 m above the tool (tool pointing down), the shoulder at (0, 0, -0.1).
  const arm::SrsReach r = arm::make_srs_reach(c.model());
  const double sw = (Eigen::Vector3d(2.0, 0.0, -0.5) + Eigen::Matrix3d(Eigen::Quaterniond(0, 1, 0, 0)) * r.p_TW - r.p_BS).norm();
  char beyond[64];
  std::snprintf(beyond, sizeof beyond, "%.3f m beyond the arm's reach of %.3f m", sw - r.sw_max, r.sw_max);
  EXPECT_NE(e.find(beyond), std::string::npos) << e;
}

TEST(TaskCheck, ASegmentThroughTheShoulderIsRefusedWhereItLeavesTheReach) {
  TaskCheck c(model());
  // Both ends in reach, the straight line between them passes by the shoulder (too close).
  const arm::SrsReach r = arm::make_srs_reach(c.model());
  const Eigen::Vector3d off = Eigen::Matrix3d(Eigen::Quaterniond(0, 1, 0, 0)) * r.p_TW;
  const Eigen::Vector3d a = r.p_BS - off + Eigen::Vector3d(0.5 * (r.sw_min + r.sw_max), 0, 0);
  const Eigen::Vector3d b = r.p_BS - off - Eigen::Vector3d(0.5 * (r.sw_min + r.sw_max), 0, 0);
  if (r.sw_min < 1e-3) GTEST_SKIP() << "this arm folds onto its shoulder";
  const std::string e = c.check_reach(path({a.x(), a.y(), a.z(), b.x(), b.y(), b.z()}, {6.0}), 1);
  EXPECT_EQ(e.rfind("segment 0 (waypoint 0 -> 1) leaves the arm's reach ", 0), 0u) << e;
  EXPECT_NE(e.find("closer than the elbow's limits allow"), std::string::npos) << e;
}

TEST(TaskCheck, AStartAwayFromTheToolIsRefused) {
  TaskCheck c(model());
  arm::ArmData d(c.model());
  arm::forward_kinematics(c.model(), d, experiment_q0());
  const Eigen::Vector3d p = d.X_BT.translation() + Eigen::Vector3d(0.1, 0.0, 0.0);
  const std::string e = c.check_start(path({p.x(), p.y(), p.z(), 0.0, 0.0, -0.5}, {6.0}), experiment_q0(), 0.01, 0.1);
  std::printf("refusal: %s\n", e.c_str());
  EXPECT_EQ(e.rfind("the task starts 0.100 m from the measured tool position: waypoint 0 is (", 0), 0u) << e;
  // Within the tolerance: passes; a turned tool: refused by angle.
  EXPECT_EQ(c.check_start(path({p.x() - 0.095, p.y(), p.z(), 0.0, 0.0, -0.5}, {6.0}), experiment_q0(), 0.01, 0.1), "");
  const std::string o = c.check_start(path({p.x() - 0.1, p.y(), p.z(), 0.0, 0.0, -0.5}, {6.0},
                                           {0.0, 0.9659258, 0.2588190, 0.0}),
                                      experiment_q0(), 0.01, 5 * M_PI / 180);
  EXPECT_EQ(o.rfind("the task starts 30.0 deg from the measured tool orientation", 0), 0u) << o;
}

}  // namespace
