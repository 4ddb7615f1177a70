// The simulated arm's physics against the project's own dynamics, both ways: MuJoCo's free
// motion equals M^-1 (tau - C q_dot - g) of selfmotion::arm, and the arm library's gravity
// torques hold MuJoCo's arm still. MuJoCo compiles the URDF with its own parser, so a wrong
// reading of the URDF on either side shows up here.
#include <gtest/gtest.h>

#include <random>

#include "arm_plant.hpp"
#include "selfmotion/arm/dynamics.hpp"
#include "selfmotion/arm/kinematics.hpp"
#include "selfmotion/arm/srs.hpp"
#include "selfmotion/sim/robot_description.hpp"

namespace {

using namespace selfmotion;
using sim::Vector7;

const std::string kRoot = SELFMOTION_SOURCE_DIR;
const std::string kHitArm = kRoot + "/configs/robots/hit_arm.urdf";
const std::string kIiwa = kRoot + "/../shared/robots/iiwa14_no_collision.urdf";

Vector7 q0_experiment() {
  Vector7 q;
  q << 100.8, 34.0, -59.8, -125.7, -30.0, 104.8, -54.3;  // AVOIDANCE.md section 7, deg
  return q * M_PI / 180.0;
}

std::shared_ptr<const sim::SimModel> model_of(const std::string& urdf, sim::ModelOptions o = {},
                                              const std::string& scene = "") {
  const scene::Scene s = sim::load_scene_or_empty(scene);
  return sim::build_model(sim::load_robot(urdf, s, "none"), s, o);
}

// Free dynamics only: no contacts, limits, friction or locks.
void free_motion_only(sim::ArmPlant& plant) {
  plant.model()->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_LIMIT | mjDSBL_FRICTIONLOSS | mjDSBL_EQUALITY;
}

double tool_height_error(sim::ArmPlant& plant, const Eigen::Vector3d& start) {
  mj_kinematics(plant.model(), plant.data());
  const int tool = mj_name2id(plant.model(), mjOBJ_BODY, "tool0");
  const mjtNum* p = plant.data()->xpos + 3 * tool;
  return (Eigen::Vector3d(p[0], p[1], p[2]) - start).norm();
}

Eigen::Vector3d tool_position(sim::ArmPlant& plant) {
  mj_kinematics(plant.model(), plant.data());
  const int tool = mj_name2id(plant.model(), mjOBJ_BODY, "tool0");
  const mjtNum* p = plant.data()->xpos + 3 * tool;
  return {p[0], p[1], p[2]};
}

TEST(SimModel, HitArmCompilesWithItsSevenJointsAndMasses) {
  const auto m = model_of(kHitArm);
  const mjModel* mj = m->model();
  ASSERT_EQ(mj->njnt, 7);
  for (int j = 0; j < 7; ++j) EXPECT_EQ(m->joint_names()[j], "joint_" + std::to_string(j + 1));
  // link_6 is massless in the URDF: its joint moved into link_7, the MuJoCo body is gone.
  EXPECT_EQ(mj_name2id(mj, mjOBJ_BODY, "link_6"), -1);
  EXPECT_EQ(mj->body_jntnum[mj_name2id(mj, mjOBJ_BODY, "link_7")], 2);
  double mass = 0;
  for (int b = 0; b < mj->nbody; ++b) mass += mj->body_mass[b];
  EXPECT_NEAR(mass, 3.47 + 2.37 + 2.25 + 1.79 + 1.72 + 1.80, 1e-12);  // AVOIDANCE.md section 1
  EXPECT_EQ(m->capsules().size(), 6u);  // base-S, S-j3, j3-E, E-j5, j5-W, W-flange
  for (const auto& c : m->capsules()) EXPECT_DOUBLE_EQ(c.radius, 0.04);
}

// The robot's geometry file (configs/robots/hit_arm.geometry.yaml): each capsule lands in a link
// where it is rigid, and at any q its ends are where the arm library puts S, E, W and the tip.
TEST(SimModel, GeometryFileCapsulesFollowTheArm) {
  const auto robot = sim::load_robot(kHitArm, scene::Scene{}, "");
  ASSERT_FALSE(robot.geometry_path.empty());
  sim::ArmPlant plant(sim::build_model(robot, scene::Scene{}, {}));
  ASSERT_EQ(plant.sim_model().capsules().size(), 4u);  // base-S, S-E, E-W, W-tip
  const auto& model = *robot.arm;
  arm::ArmData data(model);
  const Vector7 q = q0_experiment();
  plant.reset(q);
  mj_kinematics(plant.model(), plant.data());
  arm::forward_kinematics(model, data, q);
  const auto& srs = model.srs();
  const Eigen::Vector3d S = data.X_BL[arm::kBodyOfS] * srs.p_LS, E = data.X_BL[arm::kBodyOfE] * srs.p_LE,
                        W = data.X_BL[arm::kBodyOfW] * srs.p_LW, T = data.X_BT.translation();
  const std::array<std::pair<Eigen::Vector3d, Eigen::Vector3d>, 4> expected{
      {{Eigen::Vector3d::Zero(), S}, {S, E}, {E, W}, {W, T}}};
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& c = plant.sim_model().capsules()[i];
    const mjtNum* p = plant.data()->geom_xpos + 3 * c.geom;
    const mjtNum* R = plant.data()->geom_xmat + 9 * c.geom;
    const Eigen::Vector3d centre(p[0], p[1], p[2]), axis(R[2], R[5], R[8]);
    const Eigen::Vector3d a = centre - c.half_length * axis, b = centre + c.half_length * axis;
    const auto& [from, to] = expected[i];
    EXPECT_LT(std::min((a - from).norm() + (b - to).norm(), (a - to).norm() + (b - from).norm()), 1e-9) << i;
    EXPECT_DOUBLE_EQ(c.radius, 0.04);
  }
}

TEST(SimModel, MismatchScalesMassAndInertia) {
  sim::ModelOptions o;
  o.mass_scale = 1.05;
  o.inertia_scale = 1.10;
  const auto plain = model_of(kHitArm), scaled = model_of(kHitArm, o);
  for (int b = 1; b < plain->model()->nbody; ++b) {
    EXPECT_NEAR(scaled->model()->body_mass[b], 1.05 * plain->model()->body_mass[b], 1e-12);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(scaled->model()->body_inertia[3 * b + k], 1.10 * plain->model()->body_inertia[3 * b + k], 1e-12);
    }
  }
}

// M^-1 (tau - C q_dot - g) from the arm library against MuJoCo's qacc, random states.
void check_free_motion(const std::string& urdf, double armature, double damping) {
  sim::ModelOptions o;
  o.armature = armature;
  o.viscous_friction = damping;
  sim::ArmPlant plant(model_of(urdf, o));
  free_motion_only(plant);
  const auto model = arm::ArmModel::from_urdf_file(urdf);
  arm::ArmData data(model);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-2.5, 2.5), rate(-1.5, 1.5), torque(-10, 10);
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Vector7 q, q_dot, tau;
    for (int j = 0; j < 7; ++j) {
      q[j] = angle(rng);
      q_dot[j] = rate(rng);
      tau[j] = torque(rng);
    }
    plant.reset(q, q_dot);
    plant.forward(tau);
    arm::forward_kinematics(model, data, q);
    arm::mass_matrix(model, data);
    arm::nonlinear_effects(model, data, q_dot);
    const arm::Matrix7 M = data.M + armature * arm::Matrix7::Identity();
    const Vector7 expected = M.ldlt().solve(tau - data.nle - damping * q_dot);
    const double err = (plant.qacc() - expected).cwiseAbs().maxCoeff() / std::max(1.0, expected.cwiseAbs().maxCoeff());
    worst = std::max(worst, err);
    ASSERT_LT(err, 1e-6) << "trial " << trial << "\nmujoco " << plant.qacc().transpose() << "\narm    "
                         << expected.transpose();
  }
  ::testing::Test::RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf("worst relative qacc error %.3g\n", worst);
}

TEST(FreeMotion, HitArmQaccMatchesArmLibrary) { check_free_motion(kHitArm, 0.0, 0.0); }
TEST(FreeMotion, IiwaQaccMatchesArmLibrary) { check_free_motion(kIiwa, 0.0, 0.0); }
// Armature and viscous friction enter as M + armature I and -damping q_dot.
TEST(FreeMotion, ArmatureAndDampingAreWhatTheParametersSay) { check_free_motion(kHitArm, 0.02, 0.5); }

TEST(FreeMotion, MassMatrixMatchesArmLibrary) {
  sim::ArmPlant plant(model_of(kHitArm));
  const auto model = arm::ArmModel::from_urdf_file(kHitArm);
  arm::ArmData data(model);
  const Vector7 q = q0_experiment();
  plant.reset(q);
  plant.forward(Vector7::Zero());
  std::array<mjtNum, 49> full{};
  mj_fullM(plant.model(), full.data(), plant.data()->qM);
  arm::forward_kinematics(model, data, q);
  arm::mass_matrix(model, data);
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 7; ++c) EXPECT_NEAR(full[7 * r + c], data.M(r, c), 1e-10) << r << "," << c;
  }
}

// With the arm library's gravity torques every step and no mismatch, the arm stays put.
TEST(GravityCompensation, HoldsTheArmStillFor5Seconds) {
  sim::ArmPlant plant(model_of(kHitArm));
  const auto model = arm::ArmModel::from_urdf_file(kHitArm);
  arm::ArmData data(model);
  plant.reset(q0_experiment());
  const Eigen::Vector3d start = tool_position(plant);
  double drift = 0;
  for (int k = 0; k < 5000; ++k) {
    arm::forward_kinematics(model, data, plant.q());
    arm::gravity_torques(model, data);
    plant.step(data.g);
    if (k % 100 == 99) drift = std::max(drift, tool_height_error(plant, start));
  }
  RecordProperty("tip_drift_m", std::to_string(drift));
  std::printf("tip drift over 5 s: %.3g m\n", drift);
  EXPECT_LT(drift, 1e-4);
  EXPECT_NEAR(plant.time(), 5.0, 1e-9);
}

// The same torques against a plant with 5% more mass cannot hold it: the mismatch is real.
TEST(GravityCompensation, MismatchedPlantSags) {
  sim::ModelOptions o;
  o.mass_scale = 1.05;
  o.inertia_scale = 1.05;
  sim::ArmPlant plant(model_of(kHitArm, o));
  const auto model = arm::ArmModel::from_urdf_file(kHitArm);
  arm::ArmData data(model);
  plant.reset(q0_experiment());
  const Eigen::Vector3d start = tool_position(plant);
  for (int k = 0; k < 500; ++k) {
    arm::forward_kinematics(model, data, plant.q());
    arm::gravity_torques(model, data);
    plant.step(data.g);
  }
  EXPECT_GT(tool_height_error(plant, start), 1e-3);
}

// Coulomb friction of 0.3 N m holds a joint whose residual torque stays below it.
TEST(Friction, CoulombFrictionHoldsBelowItsLevel) {
  sim::ModelOptions o;
  o.coulomb_friction = 0.3;
  o.gravity = false;
  sim::ArmPlant plant(model_of(kHitArm, o));
  plant.reset(q0_experiment());
  Vector7 tau = Vector7::Zero();
  tau[6] = 0.2;
  for (int k = 0; k < 1000; ++k) plant.step(tau);
  EXPECT_LT(std::abs(plant.q()[6] - q0_experiment()[6]), 2e-3);
  tau[6] = 0.6;
  for (int k = 0; k < 200; ++k) plant.step(tau);
  EXPECT_GT(std::abs(plant.q()[6] - q0_experiment()[6]), 0.05);
}

TEST(Locks, ALockedArmStaysUnderGravity) {
  sim::ArmPlant plant(model_of(kHitArm));
  plant.reset(q0_experiment());
  for (int j = 0; j < 7; ++j) plant.lock(j, q0_experiment()[j], 0.002);
  for (int k = 0; k < 2000; ++k) plant.step(Vector7::Zero());
  EXPECT_LT((plant.q() - q0_experiment()).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT(plant.q_dot().cwiseAbs().maxCoeff(), 1e-4);
  // The lock carries the gravity load of joint 2.
  const auto model = arm::ArmModel::from_urdf_file(kHitArm);
  arm::ArmData data(model);
  arm::forward_kinematics(model, data, plant.q());
  arm::gravity_torques(model, data);
  EXPECT_NEAR(plant.lock_torque(1), data.g[1], 0.02 * std::abs(data.g[1]) + 1e-3);
}

}  // namespace
