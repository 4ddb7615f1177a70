// The arm angle (AVOIDANCE.md §2-3) against finite differences, the null-space identities, the
// paper's start pose (§7), and continuity where the wrist passes under the shoulder.
#include <memory>

#include <gtest/gtest.h>

#include "arm_cases.hpp"
#include "selfmotion/arm/arm_angle.hpp"
#include "selfmotion/arm/kinematics.hpp"

namespace selfmotion::arm {
namespace {

using namespace testing;

Vector7 degrees(std::initializer_list<double> d) {
  Vector7 q;
  int i = 0;
  for (double x : d) q[i++] = x * M_PI / 180.0;
  return q;
}

// One model, one workspace, one reference: what a controller holds.
struct ArmAngleRig {
  explicit ArmAngleRig(ArmModel m, ArmAngleReferenceKind kind = ArmAngleReferenceKind::kTransported)
      : model(std::move(m)), data(model), ref(make_arm_angle_reference(model, ArmAngleOptions{kind})) {}

  const ArmAngleData& update(const Vector7& q) {
    forward_kinematics(model, data, q);
    tip_jacobian(model, data);
    update_arm_angle(model, data, ref);
    return data.arm_angle;
  }

  ArmModel model;
  ArmData data;
  ArmAngleReference ref;
};

ArmAngleRig hit_arm(ArmAngleReferenceKind kind = ArmAngleReferenceKind::kTransported) {
  return ArmAngleRig(ArmModel::from_urdf_file(kHitArmUrdf), kind);
}

// Section 7's start pose, and its end pose: tool at (0, 0, -0.5) pointing down, so the wrist
// sits 0.26 m right under the shoulder (joints 3 and 5 at zero keep the arm in one plane).
const Vector7 kStartPose = degrees({100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3});

Vector7 end_pose() {
  const double d_se = 0.40, d_ew = 0.28, w = 0.26;
  const double q4 = -std::acos((w * w - d_se * d_se - d_ew * d_ew) / (2 * d_se * d_ew));
  const double q2 = std::atan2(-d_ew * std::sin(q4), d_se + d_ew * std::cos(q4));
  Vector7 q;
  q << 1.0, q2, 0.0, q4, 0.0, -(q2 + q4), 0.3;
  return q;
}

TEST(ArmAngle, HitArmStartPoseOfThePaperTask) {
  ArmAngleRig rig = hit_arm();
  const ArmAngleData& a = rig.update(kStartPose);
  EXPECT_LT((a.p_BE - Eigen::Vector3d(0.042, 0.220, -0.431)).norm(), 2e-3) << a.p_BE.transpose();
  EXPECT_LT((rig.data.X_BT.translation() - Eigen::Vector3d(0.2, 0.0, -0.5)).norm(), 2e-3)
      << rig.data.X_BT.translation().transpose();
  EXPECT_GT(rig.data.X_BT.linear().col(2).dot(-Eigen::Vector3d::UnitZ()), std::cos(2.0 * M_PI / 180.0));
}

TEST(ArmAngle, HitArmEndPoseHasTheWristUnderTheShoulder) {
  ArmAngleRig rig = hit_arm();
  const ArmAngleData& a = rig.update(end_pose());
  EXPECT_LT((rig.data.X_BT.translation() - Eigen::Vector3d(0.0, 0.0, -0.5)).norm(), 1e-12);
  EXPECT_LT((rig.data.X_BT.linear().col(2) + Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_LT(a.u_B.cross(Eigen::Vector3d::UnitZ()).norm(), 1e-12);
}

TEST(ArmAngle, ActivationStartsAtZeroInTheCurrentArmPlane) {
  ArmAngleRig rig = hit_arm();
  forward_kinematics(rig.model, rig.data, kStartPose);
  ASSERT_TRUE(activate_arm_angle(rig.model, rig.data, rig.ref));
  const ArmAngleData& a = rig.update(kStartPose);
  EXPECT_EQ(a.status, kArmAngleOk);
  EXPECT_NEAR(a.psi, 0.0, 1e-15);
  EXPECT_LT((rig.ref.v_B - a.e_perp_B / a.rho).norm(), 1e-15);
}

TEST(ArmAngle, StretchedArmIsFlaggedNotDividedBy) {
  ArmAngleRig rig = hit_arm();
  const ArmAngleData& a = rig.update(Vector7::Zero());
  EXPECT_TRUE(a.status & kElbowStretched);
  EXPECT_TRUE(a.status & kNotActivated);
  EXPECT_TRUE(a.J_N.isZero(0.0));
  EXPECT_TRUE(a.n_q.isZero(0.0));
  EXPECT_TRUE(std::isfinite(a.psi));
  EXPECT_EQ(rig.update(kStartPose).status, kArmAngleOk);  // activates once there is a plane
}

class ArmAngleOnArms : public ::testing::TestWithParam<ArmCase> {
 protected:
  ArmAngleRig rig(ArmAngleReferenceKind kind = ArmAngleReferenceKind::kTransported) const {
    return ArmAngleRig(load(GetParam()), kind);
  }
  // A generic bent pose and a smooth path around it.
  Vector7 pose(double t) const {
    const Vector7 mid = GetParam().name == "hit_arm" ? kStartPose : degrees({20, 45, -25, -70, 30, 50, 10});
    Vector7 amp, omega, phase;
    amp << 0.3, 0.2, 0.3, 0.25, 0.3, 0.3, 0.3;
    omega << 1.3, 2.1, 1.7, 2.9, 2.3, 1.1, 3.1;
    phase << 0.1, 0.7, 1.3, 0.4, 2.0, 0.9, 0.2;
    return mid + amp.cwiseProduct((omega * t + phase).array().sin().matrix());
  }
  Vector7 pose_rate(double t) const {
    const double h = 1e-6;
    return (pose(t + h) - pose(t - h)) / (2 * h);
  }
};

TEST_P(ArmAngleOnArms, NullVectorSpansKerJAndHasUnitArmAngleRate) {
  ArmAngleRig r = rig();
  std::mt19937 rng(3);
  int checked = 0;
  for (int s = 0; s < 1000; ++s) {
    r.ref.active = false;
    const ArmAngleData& a = r.update(random_q(r.model, rng));
    if (a.status != kArmAngleOk) continue;
    ++checked;
    ASSERT_LT((r.data.J_BT * a.n_q).cwiseAbs().maxCoeff(), 1e-9) << a.n_q.transpose();
    ASSERT_NEAR(a.J_N.dot(a.n_q), 1.0, 1e-9);
    ASSERT_NEAR(a.k.norm(), 1.0, 1e-12);
  }
  EXPECT_GT(checked, 900);
}

// Transported psi sampled along a path at 10 kHz; its central difference is J_N q_dot.
TEST_P(ArmAngleOnArms, TransportedPsiRateIsJNAlongAPath) {
  ArmAngleRig r = rig();
  const double dt = 1e-4;
  std::vector<double> psi;
  std::vector<double> rate;
  for (int i = 0; i <= 10000; ++i) {
    const double t = i * dt;
    const ArmAngleData& a = r.update(pose(t));
    ASSERT_EQ(a.status, kArmAngleOk) << "t = " << t;
    psi.push_back(a.psi);
    rate.push_back(a.J_N.dot(pose_rate(t)));
  }
  double worst = 0.0, turned = 0.0;
  for (std::size_t i = 1; i + 1 < psi.size(); ++i) {
    turned = std::max(turned, std::abs(psi[i]));
    const double fd = std::remainder(psi[i + 1] - psi[i - 1], 2 * M_PI) / (2 * dt);
    worst = std::max(worst, std::abs(fd - rate[i]));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(turned, 0.05);  // the path did turn the arm plane
}

// The fixed reference's psi is a function of q: its gradient is the fixed J_N.
TEST_P(ArmAngleOnArms, FixedPsiGradientIsItsJN) {
  ArmAngleRig r = rig(ArmAngleReferenceKind::kFixed);
  std::mt19937 rng(5);
  const double h = 1e-6;
  int checked = 0;
  for (int s = 0; s < 200; ++s) {
    const Vector7 q = random_q(r.model, rng), dir = random_velocity(rng, 1.0);
    const ArmAngleData a = r.update(q);
    const double u_f = std::abs(a.u_B.dot(r.ref.options.fixed_B));
    if (a.status != kArmAngleOk || u_f > 0.99 || a.rho < 0.02) continue;
    const double plus = r.update(q + h * dir).psi, minus = r.update(q - h * dir).psi;
    ++checked;
    ASSERT_NEAR(a.J_N.dot(dir), std::remainder(plus - minus, 2 * M_PI) / (2 * h), 1e-6);
  }
  EXPECT_GT(checked, 150);
}

TEST_P(ArmAngleOnArms, FixedAndTransportedRatesDiffer) {
  ArmAngleRig transported = rig(), fixed = rig(ArmAngleReferenceKind::kFixed);
  const RowVector7 J_t = transported.update(pose(0.0)).J_N, J_f = fixed.update(pose(0.0)).J_N;
  EXPECT_GT((J_t - J_f).norm(), 0.1 * J_t.norm());
}

// h_N = J_N_dot q_dot: J_N depends on q alone for both references.
TEST_P(ArmAngleOnArms, ArmAngleBiasByFiniteDifferences) {
  for (ArmAngleReferenceKind kind : {ArmAngleReferenceKind::kTransported, ArmAngleReferenceKind::kFixed}) {
    ArmAngleRig r = rig(kind);
    const double h = 1e-6;
    for (int i = 0; i < 50; ++i) {
      const Vector7 q = pose(0.1 * i), q_dot = pose_rate(0.1 * i) * 3.0;
      const RowVector7 plus = r.update(q + h * q_dot).J_N, minus = r.update(q - h * q_dot).J_N;
      r.update(q);
      tip_bias_acceleration(r.model, r.data, q_dot);
      arm_angle_bias(r.model, r.data, r.ref, q_dot);
      ASSERT_EQ(r.data.arm_angle.status, kArmAngleOk);
      ASSERT_NEAR(r.data.arm_angle.h_N, (plus - minus).dot(q_dot) / (2 * h), 1e-6) << "sample " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, ArmAngleOnArms, ::testing::ValuesIn(arm_cases()), CaseName());

// Along a straight joint path through the end pose, where u is the joint-1 axis: the transported
// psi keeps integrating J_N q_dot; the fixed one is flagged there and jumps by pi across it.
TEST(ArmAngle, TransportedPsiIsContinuousWhereTheFixedOneBreaks) {
  ArmAngleRig transported = hit_arm(), fixed = hit_arm(ArmAngleReferenceKind::kFixed);
  Vector7 dir;
  dir << 0.3, -0.2, 0.25, 0.1, -0.3, 0.2, 0.15;
  const double dt = 1e-4;
  const int n = 500;
  double last_psi = 0.0, last_rate = 0.0;
  double psi_before = 0.0, psi_after = 0.0;
  for (int i = -n; i <= n; ++i) {
    const Vector7 q = end_pose() + i * dt * dir;
    const ArmAngleData& t = transported.update(q);
    ASSERT_EQ(t.status, kArmAngleOk) << "step " << i;
    const double rate = t.J_N.dot(dir);
    if (i > -n) {
      ASSERT_NEAR(t.psi - last_psi, 0.5 * (rate + last_rate) * dt, 1e-8) << "step " << i;
    }
    last_psi = t.psi;
    last_rate = rate;

    const ArmAngleData& f = fixed.update(q);
    if (i == 0) {
      EXPECT_TRUE(f.status & kReferenceParallel);
      EXPECT_TRUE(f.J_N.isZero(0.0));
    } else {
      ASSERT_EQ(f.status, kArmAngleOk) << "step " << i;
    }
    if (i == -1) psi_before = f.psi;
    if (i == 1) psi_after = f.psi;
  }
  EXPECT_GT(std::abs(std::remainder(psi_after - psi_before, 2 * M_PI)), 3.0);
}

}  // namespace
}  // namespace selfmotion::arm
